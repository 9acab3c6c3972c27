"""Bad input to the library's public calls ends in the package's own errors."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from cmtool import InvalidParameterError, OperatingCondition, example_bearing, get_bearing
from cmtool.bearing import fault_phase
from cmtool.synth import MeasurementChain, impulse_signal


@pytest.mark.parametrize("duration", [1e308, np.finfo(float).max])
def test_impulse_signal_refuses_a_duration_of_infinitely_many_samples(duration):
    # round(duration * fs) was round(inf): an OverflowError escaped
    with pytest.raises(InvalidParameterError, match="'duration'"):
        impulse_signal(example_bearing(), OperatingCondition.from_rpm(1000), "outer_race",
                       fs=20000.0, duration=duration)


def test_catalogue_is_read_only():
    # a dict shared by every caller: one service thread could drop or replace a bearing
    from cmtool import CATALOGUE, get_bearing

    with pytest.raises(TypeError):
        CATALOGUE["skf-6205"] = example_bearing  # type: ignore[index]
    with pytest.raises(AttributeError):
        CATALOGUE.pop("skf-6205")  # type: ignore[attr-defined]
    assert list(CATALOGUE) == ["nu1004", "skf-6205", "skf-6203", "mfpt"]
    assert get_bearing("SKF-6205").n_elements == 9


_COND = OperatingCondition.from_rpm(1000, 625, radial_load=300)


def test_zero_pressure_viscosity_is_the_dry_hertz_law():
    # the film of alpha = 0 is zero at every load: the node spacing divided by it raised
    # a ZeroDivisionError; its law is the dry one, bit for bit
    from cmtool.model import LocalizedDefect, ModelParameters, simulate

    defect = LocalizedDefect(location="outer_race", width=0.5e-3)
    runs = [simulate(example_bearing(), _COND, defect, duration=0.05, fs=20000, rng=1,
                     params=ModelParameters(**changes))
            for changes in ({"pressure_viscosity": 0.0}, {"lubricant_viscosity": None})]
    assert np.array_equal(runs[0].casing_acceleration, runs[1].casing_acceleration)


def test_a_film_of_no_finite_thickness_is_refused():
    # pressure_viscosity = 1e308: "cannot convert float NaN to integer" escaped
    from cmtool.model import ModelParameters, static_load_distribution

    with pytest.raises(InvalidParameterError, match="pressure_viscosity = 1e"):
        static_load_distribution(example_bearing(), _COND,
                                 params=ModelParameters(pressure_viscosity=1e308))


@pytest.mark.parametrize("changes", [{"inner_race_mass": 1e-308},
                                     {"outer_support_stiffness": 1e308}])
def test_a_static_solution_whose_stiffness_overflows_is_refused(changes):
    # numpy's LinAlgError "Eigenvalues did not converge" escaped, after an overflow warning
    from cmtool.model import ModelParameters, static_load_distribution

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match="overflows"):
            static_load_distribution(example_bearing(), _COND,
                                     params=ModelParameters(**changes))


def _chain():
    from cmtool.synth import MeasurementChain

    return MeasurementChain.random(1, 20000.0)


def test_chain_refuses_a_sample_rate_no_recording_may_have():
    # fs = 1e308 gave NaN filter coefficients, then an error about an internal 'level'
    x = np.random.default_rng(0).normal(size=2000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for call in (lambda: _chain().apply(x, 1e308, _COND, rng=1),
                     lambda: _chain().structure(x, 1e308),
                     lambda: _chain().interference(100, 1e308, _COND, 1.0, 1)):
            with pytest.raises(InvalidParameterError, match="fs = 1e\\+308 Hz is too high"):
                call()


def test_chain_refuses_a_source_whose_rms_overflows():
    # finite samples near 1e308: np.std overflowed and the error named 'level'
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match="'source'"):
            _chain().apply(np.full(100, 1e308), 20000.0, _COND, rng=1)


def test_chain_interference_refuses_more_samples_than_memory_holds():
    # n = 10**12: numpy's MemoryError (7 TiB) escaped
    with pytest.raises(InvalidParameterError, match="cannot hold n = 1000000000000"):
        _chain().interference(10**12, 20000.0, _COND, 1.0, 1)


@pytest.mark.parametrize("call", [
    lambda b, c: fault_phase(b, c, np.array(["bpfo", "bpfi"]), 1.0),
    lambda b, c: impulse_signal(b, c, np.array(["outer_race", "none"]), fs=20_000.0,
                                duration=0.1),
    lambda b, c: MeasurementChain(unit=np.array(["g", "m/s^2"])),
], ids=["fault_phase line", "impulse_signal fault", "chain unit"])
def test_an_array_where_one_option_goes_is_refused_by_name(call):
    # the option check compared the array element by element: numpy's bare ValueError
    # "The truth value of an array with more than one element is ambiguous"
    bearing = get_bearing("nu1004")
    condition = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    with pytest.raises(InvalidParameterError, match="Allowed values are"):
        call(bearing, condition)


def test_a_ragged_list_where_one_option_goes_is_refused_by_name():
    # np.ndim() of it raised numpy's own "inhomogeneous shape" ValueError (a TOML value can
    # be such a list)
    from cmtool.monitor import TrendConfig

    with pytest.raises(InvalidParameterError, match="Allowed values are"):
        TrendConfig(severity_states={"severe": [[1], [1, 2]]})

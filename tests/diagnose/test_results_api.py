"""The diagnosis as a library: its input checks, result objects and helpers, as documented."""

from __future__ import annotations

import dataclasses
import io
import math
import re

import numpy as np
import pytest

from cmtool import Channel, OperatingCondition, Recording, SpeedProfile, get_bearing
from cmtool.diagnose import DiagnosisConfig, diagnose
from cmtool.diagnose._inputs import channel_scale
from cmtool.exceptions import InvalidParameterError


@pytest.mark.parametrize(("at_edge", "skipped"), [(6, False), (7, False), (8, True)])
def test_a_channel_is_clipped_beyond_the_documented_count_on_its_extremes(at_edge, skipped):
    # docs/diagnosis.md, stage 3: more than max(4, 1e-4 n) + 2 samples on the extremes
    n = 51_200  # max(4, 5.12) + 2 = 7.12
    x = np.random.default_rng(0).uniform(-0.9, 0.9, n)
    x[:at_edge // 2] = 1.0
    x[at_edge // 2:at_edge] = -1.0
    problem = channel_scale(x, n, 1.0).problem
    assert (problem is not None and problem.startswith("clipped")) == skipped, problem


def test_the_summary_of_an_inconclusive_result_does_not_say_no_defect():
    from .conftest import recording

    short = recording("outer_race", duration=0.05)  # too few periods: inconclusive
    res = diagnose(short)
    assert res.fault == "inconclusive"
    assert "no defect" not in res.summary()
    assert "Severity: none (no fault decided;" in res.summary()
    assert "Severity: none (no defect;" in diagnose(recording("healthy")).summary()


@pytest.mark.parametrize("duration", [0.0, -1.0, math.nan, math.inf, True, "2"])
def test_a_bad_prediction_duration_is_an_error_not_a_missing_prediction(duration):
    from .conftest import recording

    res = diagnose(recording("outer_race"))
    assert res.is_faulty
    with pytest.raises(InvalidParameterError, match="'duration'"):
        res.prediction(duration=duration)


@pytest.mark.parametrize("duration", [1e-9, 7e-5])
def test_a_prediction_duration_shorter_than_two_samples_of_the_model_is_an_error(duration):
    # 1e-9 s gave None and a warning, where the docstring says a bad duration raises
    from .conftest import recording

    res = diagnose(recording("outer_race"))
    with pytest.raises(InvalidParameterError, match=r"^Invalid value for the 'duration' "
                       r"parameter\. Allowed values are durations of at least two samples of "
                       r"the model \(2 / 25600 Hz = 7\.81e-05 s\), but got "):
        res.prediction(duration=duration)
    assert res.prediction(duration=0.5) is not None  # a duration the model runs still predicts


def _moving_lines_recording(name):
    """Shaft harmonics moving by 83 %: inconclusive, the note quoting the channel's name."""
    rng = np.random.default_rng(5)
    fs, dur = 20_000.0, 10.0
    t = np.arange(int(fs * dur)) / fs
    phase = 20.0 * t + t * t
    x = sum(np.cos(2 * np.pi * h * phase + rng.uniform(0, 2 * np.pi)) / h
            for h in range(1, 11)) + rng.normal(0.0, 1.0, t.size)
    return Recording(data=x[None], fs=fs, channels=[Channel(name=name, unit="m/s^2")],
                     bearing=get_bearing("skf-6205"),
                     condition=OperatingCondition.from_rpm(1800))


@pytest.mark.parametrize("name", ["$\\frac{a}$ sensor", "DE $1 and $2", "x" * 300])
def test_the_reason_drawn_without_a_spectrum_is_text_bounded_inside_the_axes(name):
    pytest.importorskip("matplotlib")
    from cmtool.plotting import render_png

    res = diagnose(_moving_lines_recording(name))
    assert res.fault == "inconclusive" and res.spectrum is None
    assert repr(name) in res.notes[-1]
    drawn = []
    png = render_png(lambda ax: drawn.append(res.plot(ax)))  # a '$' pair raised in mathtext
    assert png.startswith(b"\x89PNG")
    (ax,) = drawn
    (text,) = [t for t in ax.texts if t.get_text().startswith("no spectrum")]
    assert text.get_parse_math() is False  # 'DE $1 and $2' was set as mathematics
    lines = text.get_text().splitlines()
    assert 1 < len(lines) <= 6 and max(map(len, lines)) <= 70  # one line beyond the figure
    assert "None" not in ax.get_title() and "no channel decided" in ax.get_title()


@pytest.mark.parametrize("duration", [0.0, -1.0, math.nan, math.inf, "3", True])
def test_the_speed_plot_refuses_a_duration_that_is_no_time_span(duration):
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from cmtool.plotting import plot_speed_profile

    speed = SpeedProfile(times=[0.0, 4.0], inner_race_hz=[28.0, 32.0], outer_race_hz=[0.0, 0.0])
    ax = Figure().subplots()
    with pytest.raises(InvalidParameterError, match="'duration'"):
        plot_speed_profile(speed, ax, duration=duration)
    assert not ax.lines  # nothing drawn
    with pytest.raises(TypeError, match="speed must be a SpeedProfile"):
        plot_speed_profile(None, ax)
    assert plot_speed_profile(speed, ax, duration=2.0).get_xlim()[1] == pytest.approx(2.1)


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("inner, outer, race", [
    (3e306, 0.0, "inner"), (0.0, -1e308, "outer"), (5e304, 1.0, "inner")])
def test_the_speed_plot_refuses_a_race_too_fast_to_draw_in_rpm(inner, outer, race):
    # 3e306 Hz is inf rpm: the line was left out without a word; 5e304 Hz (3e306 rpm)
    # is finite, and drew, but 1.4e306 Hz overflowed the axis' tick steps
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from cmtool.plotting import plot_speed_profile

    speed = SpeedProfile(times=[0.0, 1.0], inner_race_hz=[inner, 0.0],
                         outer_race_hz=[outer, 0.0])
    ax = Figure().subplots()
    with pytest.raises(InvalidParameterError, match=f"The {race} race turns at .* Hz, too "
                                                    "fast to plot in rpm"):
        plot_speed_profile(speed, ax)
    assert not ax.lines
    speed = SpeedProfile(times=[0.0, 1.0], inner_race_hz=[2.9e304, 0.0],
                         outer_race_hz=[-2.9e304, 0.0])
    lines = plot_speed_profile(speed, ax).lines[:2]  # just below the bound: both drawn
    assert [ln.get_label() for ln in lines] == ["inner race", "outer race"]
    assert all(np.isfinite(ln.get_ydata()).all() for ln in lines)
    ax.figure.savefig(io.BytesIO(), format="png")


def test_a_channel_that_starts_with_silence_is_read_for_its_signal_after_it():
    from .conftest import recording

    base = recording("outer_race", duration=8.0)
    x = np.asarray(base.data[0]).copy()
    x[:70_000] = 0.0  # 2.7 s of silence first: it was 'fewer than 8 distinct values'
    rec = Recording(data=x[None], fs=base.fs, channels=base.channels, bearing=base.bearing,
                    condition=base.condition)
    res = diagnose(rec)
    assert not res.channels["acc0"].startswith("skipped"), res.channels
    assert res.fault == "outer_race"
    # a channel of few values all through is still refused
    n = 200_000
    assert channel_scale(np.arange(n) % 5, n, 1.0).problem == "fewer than 8 distinct values"
    late = np.zeros(n)
    late[150_000:] = np.arange(50_000) % 9  # nine values, all after the first 64 Ki samples
    assert channel_scale(late, n, 1.0).problem != "fewer than 8 distinct values"


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("fmax", [0.0, -5.0, math.nan, math.inf, "100", True])
def test_the_spectrum_plot_refuses_an_upper_frequency_that_is_no_frequency(fmax):
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from cmtool import dsp
    from cmtool.plotting import plot_spectrum

    spectrum = dsp.envelope_spectrum(np.random.default_rng(0).standard_normal(4096), 1e4)
    ax = Figure().subplots()
    # 0 warned of a singular axis, -5 reversed it, NaN and inf raised in matplotlib
    with pytest.raises(InvalidParameterError, match="'fmax'"):
        plot_spectrum(spectrum, ax, fmax=fmax)
    assert plot_spectrum(spectrum, ax, fmax=100.0).get_xlim() == (0.0, 100.0)
    # a spectrum of one bin draws without a warning of identical limits
    plot_spectrum(dsp.amplitude_spectrum(np.ones(1), 1e4), Figure().subplots())


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("kwargs, name", [
    ({"grid": (0, 0)}, "grid"), ({"grid": (-1, 2)}, "grid"), ({"grid": 2}, "grid"),
    ({"figsize": (0, 0)}, "figsize"), ({"figsize": 5}, "figsize"), ({"dpi": 0}, "dpi"),
])
def test_render_png_refuses_a_grid_or_size_that_draws_nothing(kwargs, name):
    pytest.importorskip("matplotlib")
    from cmtool.plotting import render_png

    drawn = []
    # a grid of (0, 0) handed draw an empty list and gave an empty image; (0, 0) inches warned
    with pytest.raises(InvalidParameterError, match=f"'{name}'"):
        render_png(drawn.append, **kwargs)
    assert not drawn
    assert render_png(drawn.append, figsize=(2, 1), dpi=20, grid=(1, 2)).startswith(b"\x89PNG")
    assert len(drawn[0]) == 2


def test_a_recording_in_memory_is_read_whole_above_max_memory_samples():
    # docs/diagnosis.md, Limits: the segment-by-segment reading is for files only
    from .conftest import recording

    rec = recording("outer_race")
    small = DiagnosisConfig(max_memory_samples=1 << 12)
    assert rec.n_samples > small.max_memory_samples
    res = diagnose(rec, config=small)
    assert not any("read in segments" in n for n in res.notes)
    assert dataclasses.replace(res, config=DiagnosisConfig()) == diagnose(rec)


def test_the_spectrum_plot_of_an_empty_band_names_it():
    # a band beyond the spectrum raised numpy's "cannot reshape array of size 0"
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from cmtool import dsp
    from cmtool.plotting import plot_spectrum

    empty = dsp.amplitude_spectrum(np.random.default_rng(0).standard_normal(4096),
                                   1000.0).band(600.0, 700.0)
    with pytest.raises(InvalidParameterError, match="no frequency bin"):
        plot_spectrum(empty, Figure().subplots())
    with pytest.raises(InvalidParameterError, match="no frequency bin"):
        empty.plot(Figure().subplots())


def test_race_speeds_whose_fault_lines_overflow_are_refused_by_the_diagnosis():
    x = np.random.default_rng(0).standard_normal((1, 20_000))
    r = Recording(data=x, fs=10_000.0, channels=[Channel(name="a", unit="m/s^2")],
                  bearing=get_bearing("skf-6205"),
                  condition=OperatingCondition(inner_race_hz=1.7e308, outer_race_hz=0.0))
    with pytest.raises(InvalidParameterError, match="overflow float64"):
        diagnose(r)


@pytest.mark.parametrize("inner_hz", [1e307, 3e307])
def test_the_plot_of_a_result_at_race_speeds_near_the_largest_float_draws(inner_hz):
    # the 5th harmonic of such a race (with the plot's 4 % margin) is inf: set_xlim raised
    # matplotlib's "Axis limits cannot be NaN or Inf"
    import io

    import matplotlib.pyplot as plt

    x = np.random.default_rng(0).standard_normal((1, 20_000))
    r = Recording(data=x, fs=10_000.0, channels=[Channel(name="a", unit="m/s^2")],
                  bearing=get_bearing("skf-6205"),
                  condition=OperatingCondition(inner_race_hz=inner_hz, outer_race_hz=0.0))
    res = diagnose(r)
    assert res.fault == "inconclusive"
    ax = res.plot()
    try:
        assert all(np.isfinite(ax.get_xlim()))
        ax.figure.savefig(io.BytesIO(), format="png")
    finally:
        plt.close(ax.figure)


@pytest.mark.parametrize(("kwargs", "message"), [
    # failed in the allocation (MemoryError: std::bad_alloc), after the figure was made
    ({"figsize": (1e4, 1e4)}, r"1e\+06 x 1e\+06 pixels, which needs .* of memory"),
    # matplotlib's own ValueError at the end ("Image size ... is too large")
    ({"dpi": 1e6}, r"1e\+07 x 5e\+06 pixels; matplotlib draws fewer than 2\*\*23"),
])
def test_render_png_refuses_an_image_too_large_before_drawing(kwargs, message):
    from cmtool.plotting import render_png

    drawn = []
    with pytest.raises(InvalidParameterError, match=message):
        render_png(drawn.append, **kwargs)
    assert not drawn


def test_render_png_refuses_a_draw_that_is_not_callable():
    from cmtool.plotting import render_png

    with pytest.raises(TypeError, match="draw must be a callable draw\\(ax\\), got int"):
        render_png(5)


@pytest.mark.parametrize("quantity", [["sr"], {"sr": 1}])
def test_plot_trend_refuses_an_unhashable_quantity_by_name(quantity):
    # the lookup of the quantity raised TypeError: unhashable type: 'list'
    from cmtool.plotting import plot_trend

    with pytest.raises(InvalidParameterError, match="'quantity' parameter"):
        plot_trend(None, quantity=quantity)


def test_render_png_refuses_an_image_too_large_to_hold_before_drawing(monkeypatch):
    # the canvas, 4 bytes a pixel, is checked against the memory before drawing: a
    # 40 x 30 in image at 100 dpi (48 MB) is refused on a machine of 64 MiB, and an
    # infinite one anywhere
    pytest.importorskip("matplotlib")
    from cmtool import _validation
    from cmtool.plotting import render_png

    monkeypatch.setattr(_validation, "physical_memory", lambda: 64 * 2**20)
    drawn = []
    with pytest.raises(InvalidParameterError, match=r"4e\+03 x 3e\+03 pixels, which needs "
                                                    r"0\.0447 GiB of memory, more than"):
        render_png(drawn.append, figsize=(40, 30), dpi=100)
    with pytest.raises(InvalidParameterError, match="inf x 100 pixels"):  # inf bytes
        render_png(drawn.append, figsize=(1e308, 1), dpi=100)
    assert not drawn
    assert render_png(drawn.append, figsize=(10, 5), dpi=100).startswith(b"\x89PNG")


def _line(**kw):
    from cmtool.diagnose import LineMatch

    return LineMatch(**{"label": "1x", "expected_hz": 100.0, "found_hz": 100.5,
                        "snr_db": 12.0, "p_value": 0.001, **kw})


def _evidence(**kw):
    from cmtool.diagnose import FaultEvidence

    return FaultEvidence(**{"fault": "outer_race", "expected_hz": 100.0, "scale": 1.005,
                            "channel": "x", "band_hz": (1000.0, 3000.0),
                            "harmonics": (_line(),), "sidebands": (), "log10_p": 8.0,
                            "sideband_log10_p": 0.0, "modulation_confirmed": None,
                            "strength_db": 12.0, "kurtosis": 1.5, **kw})


def _severity(**kw):
    from cmtool.diagnose import SeverityEstimate, SeverityLevel

    return SeverityEstimate(**{"level": SeverityLevel.INCIPIENT, "defect_width_mm": 0.2,
                               "width_uncertainty_mm": 0.05, "resolvable_mm": 0.1, "sr": 0.3,
                               "index": 12.0, "method": "duration", **kw})


def test_results_built_by_hand_with_their_documented_values_are_taken():
    import json

    ev = _evidence(sidebands=[_line(label="1x-1fm", snr_db=math.nan, p_value=math.nan)])
    assert ev.sidebands[0].label == "1x-1fm"
    assert json.loads(json.dumps(ev.to_dict()))["harmonics"][0]["order"] == 1.005
    assert _severity(defect_width_mm=None, width_uncertainty_mm=None, resolvable_mm=None,
                     index=None, sr=math.nan, method="relative").to_dict()["sr"] is None


@pytest.mark.parametrize(("build", "kw", "name"), [
    (_evidence, {"expected_hz": 0.0}, "expected_hz"),  # was a ZeroDivisionError in to_dict
    (_evidence, {"expected_hz": math.nan}, "expected_hz"),
    (_evidence, {"scale": -1.0}, "scale"),
    (_evidence, {"fault": "cage"}, "fault"),
    (_evidence, {"channel": 0}, "channel"),
    (_evidence, {"band_hz": (3000.0, 1000.0)}, "band_hz"),
    (_evidence, {"band_hz": [1000.0, 3000.0]}, "band_hz"),
    (_evidence, {"band_hz": (0, 10**400)}, "band_hz"),  # a bare OverflowError
    (_evidence, {"harmonics": ({"label": "1x"},)}, "harmonics"),
    (_evidence, {"sidebands": "1x"}, "sidebands"),
    (_evidence, {"log10_p": "8"}, "log10_p"),
    (_evidence, {"modulation_confirmed": 1}, "modulation_confirmed"),
    (_evidence, {"domain": "order"}, "domain"),
    (_line, {"expected_hz": math.inf}, "expected_hz"),
    (_line, {"found_hz": None}, "found_hz"),
    (_line, {"snr_db": "12"}, "snr_db"),
    (_line, {"snr_db": 10**400}, "snr_db"),  # an int beyond float: a bare OverflowError
    (_evidence, {"kurtosis": -10**400}, "kurtosis"),
    (_severity, {"sr": 10**400}, "sr"),
    (_line, {"p_value": 1.5}, "p_value"),
    (_line, {"label": None}, "label"),
    (_severity, {"level": "bad"}, "level"),
    (_severity, {"defect_width_mm": -0.2}, "defect_width_mm"),
    (_severity, {"resolvable_mm": math.inf}, "resolvable_mm"),
    (_severity, {"sr": True}, "sr"),
    (_severity, {"method": "guess"}, "method"),
    (_severity, {"width_uncertainty_mm": None}, "width_uncertainty_mm"),  # summary()'s TypeError
    (_severity, {"defect_width_mm": None, "method": "relative"}, "width_uncertainty_mm"),
    (_severity, {"note": None}, "note"),
])
def test_results_built_by_hand_check_their_fields(build, kw, name):
    with pytest.raises(InvalidParameterError, match=f"^Invalid value for the '{name}' "):
        build(**kw)


def _result(**kw):
    from cmtool import fault_frequencies
    from cmtool.diagnose import DiagnosisResult, Verdict

    b = get_bearing("skf-6205")
    cond = OperatingCondition.from_rpm(1800.0)
    return DiagnosisResult(**{
        "fault": Verdict.OUTER_RACE, "confidence": 0.9, "severity": _severity(),
        "evidence": (_evidence(),), "fault_frequencies": fault_frequencies(b, cond),
        "channel": "x", "band_hz": (1000.0, 3000.0), "spectrum": None,
        "indicators": {"rms": 1.0}, "notes": ("a note",), "channels": {"x": "analysed"},
        "config": DiagnosisConfig(), "bearing": b, "condition": cond, **kw})


def test_a_diagnosis_result_built_by_hand_with_documented_values_is_taken():
    import json

    res = _result(evidence=[_evidence()], notes=["a", "b"], fault="outer_race",
                  channel=None, band_hz=None, indicators={}, confidence=0)
    assert isinstance(res.evidence, tuple) and res.notes == ("a", "b")
    assert json.loads(json.dumps(res.to_dict()))["fault"] == "outer_race"
    assert "Verdict: outer_race (confidence 0.00)" in res.summary()


@pytest.mark.parametrize(("kw", "name"), [
    # each passed, to fail later in summary(), to_dict() or order_map (or never)
    ({"fault": "cage"}, "fault"),
    ({"confidence": 1.5}, "confidence"),
    ({"confidence": math.nan}, "confidence"),
    ({"confidence": "high"}, "confidence"),
    ({"severity": None}, "severity"),
    ({"evidence": ({"fault": "outer_race"},)}, "evidence"),
    ({"evidence": None}, "evidence"),
    ({"fault_frequencies": (1.0, 2.0)}, "fault_frequencies"),
    ({"channel": 0}, "channel"),
    ({"band_hz": (3000.0, 1000.0)}, "band_hz"),
    ({"band_hz": (-10**400, 1000.0)}, "band_hz"),
    ({"spectrum": np.zeros(3)}, "spectrum"),  # an AttributeError in to_dict() and plot()
    ({"indicators": {"rms": "1"}}, "indicators['rms']"),
    ({"indicators": {"rms": 10**400}}, "indicators['rms']"),
    ({"indicators": [("rms", 1.0)]}, "indicators"),
    ({"notes": "one note"}, "notes"),
    ({"channels": {"x": None}}, "channels['x']"),
    ({"config": None}, "config"),
    ({"bearing": "skf-6205"}, "bearing"),
    ({"condition": (1800.0, 0.0)}, "condition"),
    ({"metadata": None}, "metadata"),
    ({"speed": 30.0}, "speed"),
    # to_dict() is JSON: these made json.dumps fail
    ({"metadata": {"fs": np.float32(1.0)}}, "metadata"),
    ({"metadata": {"n": np.int64(3)}}, "metadata"),
    ({"metadata": {1: "x"}}, "metadata"),
    ({"metadata": {"a": [b"x"]}}, "metadata"),
])
def test_a_diagnosis_result_built_by_hand_checks_its_fields(kw, name):
    start = f"^Invalid value for the {re.escape(repr(name))} "
    with pytest.raises(InvalidParameterError, match=start):
        _result(**kw)


def test_the_summary_of_a_file_stating_1e308_rpm_shows_its_lines_by_6_digits():
    # BPFO was printed with its 307 digits ("5974625894599869597900...00.00 Hz")
    x = np.random.default_rng(0).normal(size=20_000)
    rec = Recording(data=x[None], fs=20_000.0, channels=[Channel(name="x", unit="g")],
                    bearing=get_bearing("skf-6205"),
                    condition=OperatingCondition.from_rpm(1e308))
    text = diagnose(rec).summary()
    assert ("Fault lines: BPFO 5.97463e+306 Hz, BPFI 9.02537e+306 Hz, 2xBSF 7.85574e+306 Hz, "
            "FTF 6.63847e+305 Hz, load zone 5.97463e+306 Hz") in text.splitlines()
    # a line any recording can hold keeps its two decimals
    res = diagnose(dataclasses.replace(rec, condition=OperatingCondition.from_rpm(1800.0)))
    assert "Fault lines: BPFO 107.54 Hz, BPFI 162.46 Hz, " in res.summary()


def test_a_prediction_is_json_as_every_public_result():
    # ModelPrediction had no to_dict (AttributeError), unlike the result it comes from
    import json

    from .conftest import recording

    pred = diagnose(recording("outer_race")).prediction(duration=0.5)
    out = json.loads(json.dumps(pred.to_dict(), allow_nan=False))
    assert out["fault"] == pred.fault == "outer_race"
    assert out["band_hz"] == pytest.approx(list(pred.band_hz), rel=1e-5)  # 6 digits, as evidence
    assert np.array_equal(out["freqs"], pred.freqs) and np.array_equal(out["ratio"], pred.ratio)


def _prediction(**kw):
    from cmtool.diagnose import ModelPrediction

    return ModelPrediction(**{"fault": "outer_race", "defect_width_mm": 0.5,
                              "radial_load": 200.0, "band_hz": (2000.0, 4000.0),
                              "freqs": np.array([0.0, 1.0]), "ratio": np.array([1.0, 2.5]),
                              **kw})


def test_a_prediction_built_by_hand_keeps_the_callers_arrays_and_is_a_value():
    import pickle

    freqs = np.array([0.0, 1.0])
    p = _prediction(freqs=freqs, ratio=[1.0, 2.5])  # a list was an AttributeError
    assert freqs.flags.writeable  # the caller's own array was made read-only
    freqs[0] = 5.0
    assert p.freqs[0] == 0.0 and not p.freqs.flags.writeable and not p.ratio.flags.writeable
    assert pickle.loads(pickle.dumps(p)) == p != _prediction(ratio=np.array([1.0, 3.0]))


@pytest.mark.parametrize(("kw", "name"), [
    ({"fault": "bogus"}, "fault"),
    ({"defect_width_mm": -1.0}, "defect_width_mm"),
    ({"radial_load": "x"}, "radial_load"),  # a ValueError of float() in to_dict()
    ({"band_hz": None}, "band_hz"),
    ({"freqs": ["0", "1"]}, "freqs"),
    ({"ratio": np.zeros(3)}, "ratio"),
])
def test_a_prediction_built_by_hand_checks_its_fields(kw, name):
    with pytest.raises(InvalidParameterError, match=f"^Invalid value for the '{name}' "):
        _prediction(**kw)


def test_the_json_of_a_result_built_by_hand_holds_no_nan_in_its_metadata():
    import json

    res = _result(metadata={"fs": math.inf, "speed_range_hz": {"inner_race": [1.0, math.nan]},
                            "list": (math.inf, 2.0)})
    out = json.loads(json.dumps(res.to_dict(), allow_nan=False))["metadata"]
    assert out == {"fs": None, "speed_range_hz": {"inner_race": [1.0, None]},
                   "list": [None, 2.0]}


def test_the_simulations_kept_for_predictions_are_bounded_by_their_bytes(monkeypatch):
    # 16 entries whatever their size (16 predictions of a minute at 1 MHz: 7.7 GB), each
    # a view that kept the simulation's whole output alive
    import gc
    import types
    import weakref

    import cmtool.model
    from cmtool.diagnose import _prediction

    def fake(bearing, condition, defect, *, duration, fs, params, rng):
        n = int(duration * fs)
        return types.SimpleNamespace(casing_acceleration=np.ones((2, n)))

    monkeypatch.setattr(cmtool.model, "simulate", fake)
    _prediction._simulated.cache_clear()
    b, cond = get_bearing("skf-6205"), OperatingCondition.from_rpm(1800.0)
    first = _prediction._simulated(b, cond, "outer_race", 0.5, 1e6, 2.0)  # 16 MB
    assert first.size == 2_000_000 and not first.flags.writeable
    assert _prediction._simulated(b, cond, "outer_race", 0.5, 1e6, 2.0) is first
    alive = weakref.ref(first)
    del first
    for duration in (2.1, 2.2, 2.3, 2.4):
        _prediction._simulated(b, cond, "outer_race", 0.5, 1e6, duration)
    gc.collect()
    assert alive() is None
    assert _prediction._simulated.cache_nbytes() <= _prediction._SIMULATED_CACHE_BYTES
    _prediction._simulated.cache_clear()


def test_the_summary_states_the_unit_of_the_sr_amplitude(rec):
    # "SR amplitude 1.637" had no unit, and a channel in g gives m/s^2: nothing said so
    in_g = diagnose(rec("outer_race", unit="g"))
    assert in_g.indicator_unit == "m/s^2"
    assert f"SR amplitude {in_g.indicators['sr']:.4g} m/s^2" in in_g.summary()
    r = rec("outer_race")
    velocity = Recording(data=r.data, fs=r.fs, channels=[Channel(name="v", unit="mm/s")],
                         bearing=r.bearing, condition=r.condition)
    res = diagnose(velocity)  # no acceleration channel: every channel is read
    assert res.indicator_unit == "m/s"
    assert re.search(rf"SR amplitude {res.indicators['sr']:.4g} m/s[,)]", res.summary())
    # built by hand without one: the documented SI, not a unit it cannot know
    assert "SR amplitude 0.3 (SI units)" in _result().summary()
    assert "SR amplitude 0.3 m, index 12.0 dB)" in _result(indicator_unit="m").summary()
    with pytest.raises(InvalidParameterError, match="^Invalid value for the 'indicator_unit' "):
        _result(indicator_unit="g")


def test_each_family_names_its_untested_lines_and_its_kinematic_line(sample_dir):
    # "3/5 harmonics of 32.98 Hz stand out (3x, 4x, 5x)": 1x and 2x were never tested (null
    # in the JSON), and the summary named untested lines only for a healthy verdict
    text = diagnose(sample_dir / "outer_race_co_rotation.h5").summary()
    assert ("outer_race: 3/5 harmonics of 32.98 Hz (BPFO 33.55 Hz, -1.7 %) stand out "
            "(3x, 4x, 5x; 1x, 2x not tested), ") in text
    assert "rolling_element: 2/5 harmonics of 34.10 Hz (2xBSF 34.79 Hz, -2.0 %) stand" in text
    assert "sidebands seen (15.6; 1x-1fm not tested)" in text
    ev = _evidence(harmonics=(_line(p_value=math.nan, snr_db=math.nan),
                              _line(label="2x", p_value=0.5)), fault="inner_race")
    assert ev.describe().startswith("inner_race: 0/2 harmonics of 100.50 Hz (BPFI 100.00 Hz, "
                                    "+0.5 %) stand out (none; 1x not tested), ")
    # a fit a hair below the line: +0.0 %, not -0.0 %
    assert "(BPFO 100.00 Hz, +0.0 %)" in _evidence(scale=0.9998).describe()
    phase = _evidence(domain="fault phase", scale=0.99).describe()
    assert phase.startswith("outer_race: 1/1 harmonics of order 0.990 of the fault phase "
                            "(mean 99.00 Hz; BPFO mean 100.00 Hz, -1.0 %) stand out (1x), ")


def test_the_summary_says_once_what_the_evidence_numbers_are(sample_dir):
    # "evidence 4.0", "sidebands seen (15.6)" and "strongest family outer_race (4.0)" had no unit
    text = diagnose(sample_dir / "outer_race_co_rotation.h5").summary()
    assert text.count("-log10") == 1
    assert ("Evidence (numbers are -log10 of p-values: 3 is p = 0.001; a family's is corrected "
            "for every band, hypothesis and channel tried, and a fault needs at least 3; its "
            "sidebands' in parentheses):\n  inner_race: ") in text


def _without(notes, first):
    assert notes[0].startswith(first), notes
    return notes[1:]


def test_speeds_given_that_contradict_the_recordings_are_noted(rec):
    # condition= replaced the file's speeds without a word, whatever they were
    r = rec("outer_race")  # 1800 rpm, outer race still
    bare = Recording(data=r.data, fs=r.fs, channels=r.channels, bearing=r.bearing)
    wrong = OperatingCondition.from_rpm(1800.0, -120.0, radial_load=300.0)
    res = diagnose(r, condition=wrong)
    alone = diagnose(bare, condition=wrong)  # a recording without speeds: nothing to contradict
    assert not any("differ" in n for n in alone.notes)
    # the note is all that changes: the decision is that of the speeds given
    got, want = res.to_dict(), alone.to_dict()
    assert _without(got.pop("notes"), "the speeds given (inner 1800 rpm, outer -120 rpm) "
                    "differ from the recording's operating condition (inner 1800 rpm, outer 0 "
                    "rpm) by 120 rpm in the outer race, more than 0.5 % of the fastest race's "
                    "speed (speed_tolerance") == want.pop("notes")
    assert got == {**want, "cmtool_version": got["cmtool_version"]}
    # within speed_tolerance (0.4 % of 1800 rpm) and with only the load changed: no note
    for same in (OperatingCondition.from_rpm(1807.0, 0.0, radial_load=300.0),
                 OperatingCondition.from_rpm(1800.0, 0.0, radial_load=50.0)):
        assert diagnose(r, condition=same).notes == diagnose(bare, condition=same).notes


def test_a_speed_profile_that_contradicts_the_recordings_is_noted(rec):
    r = rec("outer_race")
    own = SpeedProfile.from_rpm([0.0, 4.0], [1780.0, 1820.0], [0.0, 0.0])
    mine = Recording(data=r.data, fs=r.fs, channels=r.channels, bearing=r.bearing, speed=own)
    down = SpeedProfile.from_rpm([0.0, 4.0], [1820.0, 1780.0], [0.0, 0.0])
    note = diagnose(mine, speed=down).notes[0]
    assert note.startswith("the speed profile given (inner 1820 -> 1780 rpm, outer 0 rpm) "
                           "differs from the recording's speed profile (inner 1780 -> 1820 "
                           "rpm, outer 0 rpm) by 40 rpm in the inner race at 0 s, ")
    # the same profile, and a condition given where the file has a varying profile
    assert not any("differ" in n for n in diagnose(mine, speed=own).notes)
    steady = OperatingCondition.from_rpm(1800.0, 0.0)
    assert "differ from the recording's speed profile" in diagnose(mine, condition=steady).notes[0]


def test_a_measured_profile_given_for_a_recording_of_constant_speed_is_held_to_its_mean(rec):
    # a measured profile jitters about the file's constant speeds: compared knot by knot it
    # was said to differ "by 7.8 rpm in the inner race at 0.478 s ... check their values"
    r = rec("outer_race")
    inner, outer = r.condition.inner_race_rpm, r.condition.outer_race_rpm
    t = np.linspace(0.0, r.duration, 2000)
    jitter = 1.0 + 0.002 * np.random.default_rng(3).standard_normal(t.size)
    measured = SpeedProfile.from_rpm(t, inner * jitter, outer * jitter)
    assert not any("differ" in n for n in diagnose(r, speed=measured).notes)
    slower = SpeedProfile.from_rpm(t, 0.9 * inner * jitter, outer * jitter)
    note = next(n for n in diagnose(r, speed=slower).notes if "differ" in n)
    assert "in the inner race on average over the recording, more than 0.5 %" in note


@pytest.mark.parametrize(("channel", "shown"), [(10**400, "an integer of 1329 bits"), (5, "5"),
                                                ([0, -(10**30)], "a negative integer of 100 bits")])
def test_a_channel_index_out_of_range_is_named_readably(rec, channel, shown):
    # Channel index 10**400 printed its 401 digits
    from cmtool import RecordingError

    with pytest.raises(RecordingError, match=rf"^Channel index {shown} out of range for 1 "):
        diagnose(rec("healthy"), channel=channel)


def test_a_result_repr_names_its_spectrum_by_its_size(sample_dir):
    # the spectrum's arrays, printed whole, made the repr of a result over 30 kB
    res = diagnose(sample_dir / "outer_race_co_rotation.h5")
    text = repr(res)
    assert len(text) < 10_000
    assert f", spectrum=<BandSpectrum of {res.spectrum.freqs.size} frequencies>, " in text
    assert text.startswith("DiagnosisResult(fault=<Verdict.OUTER_RACE: 'outer_race'>, ")
    assert "spectrum=None, " in repr(_result())

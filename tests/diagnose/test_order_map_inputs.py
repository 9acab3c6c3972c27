"""order_map: what it refuses, and by which name."""

from __future__ import annotations

import re

import pytest

from cmtool.diagnose import diagnose, order_map
from cmtool.exceptions import InvalidParameterError

from .test_fault_phase import runup


def test_a_result_that_is_no_diagnosis_is_a_type_error():
    r = runup("outer_race", -1500.0, 5.0)
    for result in (None, {"fault": "outer_race"}):  # AttributeError: no 'speed'
        with pytest.raises(TypeError, match="result must be a DiagnosisResult"):
            order_map(r, result)


@pytest.mark.parametrize("max_order", [1e3, 1e300])
def test_a_max_order_the_envelope_cannot_resolve_is_named_max_order(max_order):
    # the error named 'samples_per_cycle', which order_map derives from max_order and the
    # caller never gave, and showed it with 61 digits at 1e300
    r = runup("outer_race", -1500.0, 5.0)
    got = re.escape(repr(max_order))
    with pytest.raises(InvalidParameterError,
                       match=rf"'max_order'.*envelope resolves.*but got {got} instead"):
        order_map(r, diagnose(r), max_order=max_order)


def test_the_too_fine_resampling_is_known_by_its_type_not_its_message(monkeypatch):
    # order_map recognised angular_resample's refusal by the first words of its message
    from cmtool.diagnose import _order_map
    from cmtool.dsp._angular import UpsamplingError

    def refuse(*args, **kwargs):
        raise UpsamplingError("worded otherwise")

    r = runup("outer_race", -1500.0, 5.0)
    res = diagnose(r)
    monkeypatch.setattr(_order_map, "angular_resample", refuse)
    with pytest.raises(InvalidParameterError, match=r"'max_order'.*but got 6\.5 instead"):
        order_map(r, res)

    def other(*args, **kwargs):
        raise InvalidParameterError("Invalid value for the 'samples_per_cycle' parameter.")

    monkeypatch.setattr(_order_map, "angular_resample", other)
    with pytest.raises(InvalidParameterError, match="'samples_per_cycle'"):
        order_map(r, res)  # another refusal passes as it is


def test_a_result_without_fault_or_evidence_is_refused_by_a_sentence():
    # a result built by hand so: "max() arg is an empty sequence", numpy's ValueError
    import dataclasses

    from cmtool.diagnose import Verdict

    r = runup("outer_race", -1500.0, 5.0)
    res = dataclasses.replace(diagnose(r), fault=Verdict.HEALTHY, evidence=())
    with pytest.raises(InvalidParameterError, match=r"^The order map needs a decided fault "
                       r"or the evidence of a fault family \(the result holds neither\)\.$"):
        order_map(r, res)


def test_plot_order_map_refuses_what_is_no_order_map_before_drawing():
    import numpy as np
    from matplotlib.figure import Figure

    from cmtool.diagnose import OrderMap
    from cmtool.plotting import plot_order_map

    ax = Figure().subplots()
    with pytest.raises(TypeError, match="order_map must be an OrderMap"):  # AttributeError
        plot_order_map(None, ax)
    swapped = OrderMap(np.arange(3.0), np.arange(4.0), np.zeros((4, 3)), "outer_race", "BPFO",
                       (1.0, 2.0))  # matplotlib's TypeError (Dimensions of C ...)
    with pytest.raises(InvalidParameterError, match=r"'order_map'.*shape \(len\(times\)"):
        plot_order_map(swapped, ax)
    assert not ax.collections
    lists = OrderMap([0.0, 1.0], [0.0, 1.0], [[1.0, 2.0], [3.0, 4.0]], "outer_race", "BPFO",
                     (1.0, 2.0))  # AttributeError: 'list' object has no attribute 'T'
    assert plot_order_map(lists, ax).collections

"""plot_spectrum on values no axis can draw."""

from __future__ import annotations

import io

import numpy as np
import pytest

from cmtool.dsp import amplitude_spectrum
from cmtool.exceptions import InvalidParameterError
from cmtool.plotting import plot_spectrum


def _sine(amplitude: float):
    t = np.arange(1000) / 1000.0
    return amplitude_spectrum(amplitude * np.sin(2 * np.pi * 50 * t), 1000.0)


@pytest.mark.filterwarnings("error")
def test_a_spectrum_within_what_an_axis_draws_is_drawn():
    from matplotlib.figure import Figure

    ax = plot_spectrum(_sine(1e306), Figure().subplots(), markers={"f0": 50.0})
    ax.figure.savefig(io.BytesIO(), format="png")
    assert 9e305 < ax.get_ylim()[1] < 1.2e306


def test_a_spectrum_past_what_an_axis_draws_is_refused_before_drawing():
    # 1.7e308 was drawn and the figure broke when saved: ValueError 'arange: cannot
    # compute length' from matplotlib's tick locator
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    with pytest.raises(InvalidParameterError, match=r"reaches 1\.7e\+308.*scale the"):
        plot_spectrum(_sine(1.7e308), ax)
    assert not ax.lines


@pytest.mark.parametrize("kwargs, name", [
    ({"markers": {"x": 1e308}}, r"markers\['x'\]"), ({"markers": {"x": -1e308}}, "markers"),
    ({"fmax": 1e308}, "fmax")])
def test_a_frequency_past_what_an_axis_draws_is_refused(kwargs, name):
    # the axis overflowed (RuntimeWarning: overflow encountered in multiply)
    from matplotlib.figure import Figure

    with pytest.raises(InvalidParameterError, match=name):
        plot_spectrum(_sine(1.0), Figure().subplots(), **kwargs)

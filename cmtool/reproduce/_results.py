"""Results of a reproduction: validation cases, Table 2, SR sweeps and the claims table."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._frozen import ReadOnlyArrays

__all__ = ["Claim", "FaultCase", "ReproductionResult", "SRSweep", "Table2Row"]

LOCATIONS = ("outer_race", "inner_race")
SENSE_NAMES = {"co": "co-rotation", "counter": "counter-rotation"}
LOCATION_NAMES = {"outer_race": "outer race", "inner_race": "inner race"}
SYMBOL = {"outer_race": "BPFO", "inner_race": "BPFI"}


def _readonly(values: Any) -> NDArray[np.float64]:
    arr = np.array(values, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, kw_only=True, eq=False)
class FaultCase(ReadOnlyArrays):
    """One validation case (a Figs. 9-11 analogue): a defect in one rotation sense.

    Attributes
    ----------
    location : str
        ``'outer_race'`` or ``'inner_race'``.
    sense : str
        ``'co'`` or ``'counter'``.
    inner_hz, outer_hz : float
        Signed race speeds [Hz].
    load : float
        Radial load [N].
    width : float
        Defect width [m].
    f_kinematic, f_modulation : float
        Kinematic fault line and its sideband spacing [Hz].
    tolerance : float
        Half width of the search for the line [Hz].
    peak_freq, peak_amplitude : float
        The envelope-spectrum peak found near ``f_kinematic`` [Hz], [m/s^2].
    df : float
        Frequency resolution of the envelope spectrum [Hz].
    harmonic_freqs, harmonic_amplitudes, harmonic_snr : ndarray
        Peaks near ``k f_kinematic``, ``k = 1 .. n``, and their SNR over the local floor.
    largest_freq, largest_amplitude : float
        The largest line of the envelope spectrum above 1 Hz.
    sr : float
        SR amplitude of the signal [m/s^2].
    spectrum_freqs, spectrum_amplitude : ndarray
        The envelope spectrum, up to ``(n + 1.5) f_kinematic``.
    time, signal : ndarray
        The start of the time signal [s], [m/s^2].
    """

    location: str
    sense: str
    inner_hz: float
    outer_hz: float
    load: float
    width: float
    f_kinematic: float
    f_modulation: float
    tolerance: float
    peak_freq: float
    peak_amplitude: float
    df: float
    harmonic_freqs: NDArray[np.float64]
    harmonic_amplitudes: NDArray[np.float64]
    harmonic_snr: NDArray[np.float64]
    largest_freq: float
    largest_amplitude: float
    sr: float
    spectrum_freqs: NDArray[np.float64]
    spectrum_amplitude: NDArray[np.float64]
    time: NDArray[np.float64]
    signal: NDArray[np.float64]

    def __post_init__(self) -> None:
        for name in ("harmonic_freqs", "harmonic_amplitudes", "harmonic_snr", "spectrum_freqs",
                     "spectrum_amplitude", "time", "signal"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    @property
    def label(self) -> str:
        """E.g. ``'outer race, co-rotation'``."""
        return f"{LOCATION_NAMES[self.location]}, {SENSE_NAMES[self.sense]}"

    @property
    def symbol(self) -> str:
        """``'BPFO'`` or ``'BPFI'``."""
        return SYMBOL[self.location]

    @property
    def error(self) -> float:
        """Relative error of the peak against the kinematic line."""
        return (self.peak_freq - self.f_kinematic) / self.f_kinematic


@dataclass(frozen=True, kw_only=True)
class Table2Row:
    """One cell pair of Table 2: a passing frequency three ways [Hz].

    ``erratum`` is None when the printed value agrees with the kinematics
    (within 0.5 %), else what is wrong with it.
    """

    sense: str
    location: str
    kinematic: float
    simulated: float
    paper: float
    erratum: str | None

    @property
    def simulated_error(self) -> float:
        """Relative error of the simulated value against the kinematics."""
        return (self.simulated - self.kinematic) / self.kinematic


@dataclass(frozen=True, kw_only=True, eq=False)
class SRSweep(ReadOnlyArrays):
    """SR amplitude against one variable (Fig. 12: defect width, Fig. 13: load).

    Attributes
    ----------
    variable : str
        ``'width'`` [m] or ``'load'`` [N].
    values : ndarray
        The grid.
    sr : dict
        ``(location, sense) -> ndarray`` of SR [m/s^2] at each grid value.
    healthy : dict
        ``sense -> ndarray``: SR of the healthy bearing at the same conditions.
    fixed : float
        The other variable's value (load [N] for the width sweep, width [m] for
        the load sweep).
    n_loaded : dict
        ``sense -> ndarray``: rollers in contact in the static solution.
    max_element_load : dict
        ``sense -> ndarray``: load of the most loaded roller [N].
    """

    variable: str
    values: NDArray[np.float64]
    sr: dict[tuple[str, str], NDArray[np.float64]]
    healthy: dict[str, NDArray[np.float64]]
    fixed: float
    n_loaded: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    max_element_load: dict[str, NDArray[np.float64]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", _readonly(self.values))
        for name in ("sr", "healthy", "n_loaded", "max_element_load"):
            object.__setattr__(self, name,
                               {k: _readonly(v) for k, v in getattr(self, name).items()})

    @property
    def display_values(self) -> NDArray[np.float64]:
        """The grid in display units: mm for widths, N for loads."""
        return self.values * 1e3 if self.variable == "width" else self.values

    @property
    def unit(self) -> str:
        """Display unit of the grid."""
        return "mm" if self.variable == "width" else "N"


@dataclass(frozen=True, kw_only=True)
class Claim:
    """One row of the claims table.

    ``verdict`` is ``'holds'``, ``'partly'`` or ``'does not hold'``.
    """

    claim: str
    source: str
    model: str
    verdict: str
    where: str
    why: str


@dataclass(frozen=True, kw_only=True, eq=False)
class ReproductionResult:
    """Everything a reproduction computed; :func:`render_report` turns it into Markdown."""

    config: Any
    cases: tuple[FaultCase, ...]
    table2: tuple[Table2Row, ...]
    width_sweep: SRSweep
    load_sweep: SRSweep
    claims: tuple[Claim, ...]
    notes: dict[str, Any]
    run_time: float
    n_simulations: int
    workers: int
    version: str
    started: str

    def case(self, location: str, sense: str) -> FaultCase:
        """Return the validation case of a defect location and rotation sense."""
        for c in self.cases:
            if c.location == location and c.sense == sense:
                return c
        raise KeyError((location, sense))

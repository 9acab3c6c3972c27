"""What ``cmtool reproduce`` runs: the paper's cases, the sweep grids and every open choice."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Self

import numpy as np

from .._validation import check_int, check_option, check_positive, invalid
from ..bearing import BearingGeometry, example_bearing
from ..model import ModelParameters

__all__ = ["CONTACTS", "PAPER_TABLE2", "SENSES", "ReproduceConfig", "contact_params"]

#: Table 2 of the seed paper as printed: ``(sense, location) -> Hz``.
PAPER_TABLE2: dict[tuple[str, str], float] = {
    ("co", "inner_race"): 47.17,
    ("co", "outer_race"): 33.55,
    ("counter", "inner_race"): 145.3,
    ("counter", "outer_race"): 206.7,
}

#: Rotation senses: the sign of the outer-race speed relative to the inner race.
SENSES: dict[str, float] = {"co": 1.0, "counter": -1.0}

#: The contact models a reproduction can use (``cmtool reproduce --contact``).
CONTACTS = ("paper", "realistic")


def contact_params(contact: str) -> ModelParameters:
    """Return the model of a reproduction: the paper's contact or the default's.

    Both are measured as the paper does (outer-race acceleration: no slip, no casing
    transfer path, no sensor noise); ``'realistic'`` has the default model's EHL
    film, contact damping and raceway waviness, ``'paper'`` dry undamped Hertz
    contacts and smooth races (:meth:`ModelParameters.paper`).

    Examples
    --------
    >>> print(contact_params("realistic").contact_damping, contact_params("paper").waviness)
    1.5 0.0
    """
    contact = check_option("contact", contact, CONTACTS)
    if contact == "paper":
        return ModelParameters.paper()
    return ModelParameters(slip=0.0, transfer_path=False, snr_db=None)

_FULL_WIDTHS = tuple(round(0.1e-3 * k, 6) for k in range(1, 21))  # 0.1 .. 2.0 mm
_FULL_LOADS = tuple(float(w) for w in range(100, 1001, 100))  # 100 .. 1000 N
_QUICK_WIDTHS = (0.1e-3, 0.5e-3, 1.0e-3, 1.5e-3, 2.0e-3)
_QUICK_LOADS = (100.0, 400.0, 700.0, 1000.0)


def _as_grid(name: str, values: Any) -> tuple[float, ...]:
    try:
        grid = tuple(float(v) for v in values)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int past float
        raise invalid(name, "sequences of positive numbers", values) from None
    if len(grid) < 2 or not all(np.isfinite(v) and v > 0 for v in grid) \
            or any(b <= a for a, b in zip(grid, grid[1:], strict=False)):
        raise invalid(name, "increasing sequences of at least two positive numbers", values)
    return grid


@dataclass(frozen=True, kw_only=True)
class ReproduceConfig:
    """Everything ``cmtool reproduce`` simulates, with the values the paper leaves open.

    Parameters
    ----------
    bearing : BearingGeometry
        The paper's Table 1 bearing (NU1004; the roller length, which the paper
        does not give, is the geometry's ``element_length``).
    params : ModelParameters
        The model: :meth:`ModelParameters.paper` (no slip, no casing transfer
        path, no sensor noise), so the measured channel is the outer-race
        acceleration itself.
    inner_rpm, outer_rpm : float
        Race speeds of section 3.2 [rpm]; ``outer_rpm`` is the magnitude, its
        sign is + for co-rotation and - for counter-rotation.
    validation_load : float
        Radial load of the validation cases (Figs. 9-11, Table 2) [N].
    sweep_load : float
        Radial load of the defect-size sweep (Fig. 12) [N].
    sweep_width : float
        Defect width of the load sweep (Fig. 13) [m].
    widths : sequence of float
        Defect widths of Fig. 12 [m].
    loads : sequence of float
        Radial loads of Fig. 13 [N] (the paper does not give its range).
    validation_width : float
        Defect width of the validation cases [m] (the paper does not give it).
    defect_depth : float or None
        Depth H [m]; None: deeper than the roller can drop, so the drop is the
        chord sagitta ``H_e`` (the paper does not give H).
    validation_duration, sweep_duration : float
        Simulated length of each validation case and each sweep point [s].
    settle : float
        Start of each signal left out of SR and spectra [s].
    fs : float
        Output sample rate [Hz].
    channel : {'x', 'y'}
        Measured direction; x is the direction of the radial load.
    n_harmonics : int
        Harmonics of the fault line examined in the envelope spectra.
    time_window : float
        Length of the time signal drawn in the Figs. 9-11 analogues [s].
    seed : int
        Root seed; every simulation gets its own seed derived from it and its
        index (with slip and noise off the model is deterministic anyway).
    quick_mode : bool
        Whether this is the coarse ``--quick`` configuration (recorded in the report).

    Examples
    --------
    >>> cfg = ReproduceConfig.quick()
    >>> print(len(cfg.widths), len(cfg.loads), cfg.sweep_duration)
    5 4 0.5
    >>> print(len(ReproduceConfig.full().widths))
    20
    """

    bearing: BearingGeometry = field(default_factory=example_bearing)
    params: ModelParameters = field(default_factory=ModelParameters.paper)
    inner_rpm: float = 1000.0
    outer_rpm: float = 625.0
    validation_load: float = 200.0
    sweep_load: float = 300.0
    sweep_width: float = 0.5e-3
    widths: tuple[float, ...] = _FULL_WIDTHS
    loads: tuple[float, ...] = _FULL_LOADS
    validation_width: float = 0.5e-3
    defect_depth: float | None = None
    validation_duration: float = 4.0
    sweep_duration: float = 4.0
    settle: float = 0.05
    fs: float = 50000.0
    channel: str = "x"
    n_harmonics: int = 4
    time_window: float = 0.25
    seed: int = 20261213
    quick_mode: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.bearing, BearingGeometry):
            raise TypeError(f"bearing must be a BearingGeometry, got "
                            f"{type(self.bearing).__name__}")
        if not isinstance(self.params, ModelParameters):
            raise TypeError(f"params must be ModelParameters, got {type(self.params).__name__}")
        for name in ("inner_rpm", "outer_rpm", "validation_load", "sweep_load", "sweep_width",
                     "validation_width", "validation_duration", "sweep_duration", "settle",
                     "fs", "time_window"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        if self.defect_depth is not None:
            object.__setattr__(self, "defect_depth",
                               check_positive("defect_depth", self.defect_depth))
        object.__setattr__(self, "widths", _as_grid("widths", self.widths))
        object.__setattr__(self, "loads", _as_grid("loads", self.loads))
        object.__setattr__(self, "channel", check_option("channel", self.channel, ("x", "y")))
        object.__setattr__(self, "n_harmonics",
                           check_int("n_harmonics", self.n_harmonics, minimum=2))
        object.__setattr__(self, "seed", check_int("seed", self.seed, minimum=0))
        for name in ("validation_duration", "sweep_duration"):
            if getattr(self, name) <= self.settle + 0.1:
                raise invalid(name, f"durations above settle + 0.1 s = {self.settle + 0.1:g} s",
                              getattr(self, name))

    @classmethod
    def full(cls, **changes: Any) -> Self:
        """Return the full run: the paper's grids, 4 s signals."""
        return cls(**changes)

    @classmethod
    def quick(cls, **changes: Any) -> Self:
        """Return the ``--quick`` run: 5 widths, 4 loads, 1 s cases, 0.5 s points."""
        values: dict[str, Any] = {"widths": _QUICK_WIDTHS, "loads": _QUICK_LOADS,
                                  "validation_duration": 1.0, "sweep_duration": 0.5,
                                  "quick_mode": True}
        values.update(changes)
        return cls(**values)

    def replace(self, **changes: Any) -> Self:
        """Return a copy with ``changes`` applied (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def channel_index(self) -> int:
        """Row of the measured direction in ``SimulationResult.casing_acceleration``."""
        return ("x", "y").index(self.channel)

    def outer_rpm_for(self, sense: str) -> float:
        """Signed outer-race speed of a rotation sense [rpm]."""
        return SENSES[check_option("sense", sense, tuple(SENSES))] * self.outer_rpm

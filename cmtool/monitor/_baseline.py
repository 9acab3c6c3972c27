"""Rule: an asset's baseline is the median of its first N recordings that are not faulty."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._frozen import FrozenMapping
from ._config import RISE_QUANTITIES
from ._point import RecordingPoint

__all__ = ["Baseline", "baseline"]


@dataclass(frozen=True, slots=True)
class Baseline:
    """The healthy reference of one asset.

    Attributes
    ----------
    values : mapping of str to float
        Median of each quantity over the baseline recordings (NaN when none
        of them has it).
    files : tuple of str
        The baseline recordings, in time order.
    wanted : int
        N, the number asked for; ``len(files)`` is smaller when the asset has
        fewer recordings that are not faulty.
    """

    values: Mapping[str, float] = field(default_factory=dict)
    files: tuple[str, ...] = ()
    wanted: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", FrozenMapping(self.values))

    @property
    def complete(self) -> bool:
        """Whether N recordings were available."""
        return len(self.files) >= self.wanted


def baseline(points: Sequence[RecordingPoint], n: int) -> Baseline:
    """Return the baseline of one asset's points, given in time order.

    A recording counts when the diagnosis claims no fault (``healthy`` and
    ``inconclusive`` both count). Each quantity's median is taken over the
    baseline recordings where it is finite.
    """
    chosen = [p for p in points if not p.is_faulty][:n]
    values = {}
    for q in RISE_QUANTITIES:
        finite = [v for v in (p.value(q) for p in chosen) if math.isfinite(v)]
        values[q] = float(np.median(finite)) if finite else math.nan
    return Baseline(values=values, files=tuple(p.file for p in chosen), wanted=n)

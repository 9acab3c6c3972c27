"""The numbers of a dataset spec and its history table, read as one rule."""

from __future__ import annotations

import math
import sys
from typing import Any

from .._validation import invalid, shown

__all__ = ["spec_number"]


def spec_number(key: str, value: Any, bounds: tuple[float, float, bool, bool] | None = None,
                *, infinite: bool = False) -> float:
    """Return ``value`` of ``key`` as a float within ``bounds``; finite unless ``infinite``.

    ``bounds`` is ``(low, high, low_open, high_open)``. TOML integers are
    unbounded: one past float64 is no finite number either, and is named by its
    size (its digits could fill a screen, or be too many for Python to print).

    Examples
    --------
    >>> spec_number("dataset.fs_hz", 20_000, (0.0, math.inf, True, False))
    20000.0
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise invalid(key, "numbers", value)
    if isinstance(value, int) and abs(value) > sys.float_info.max:
        raise invalid(key, "finite numbers", shown(value))
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not infinite):
        raise invalid(key, "finite numbers", value)
    if bounds is not None:
        lo, hi, lo_open, hi_open = bounds
        if value < lo or value > hi or (lo_open and value == lo) or (hi_open and value == hi):
            left = "(" if lo_open else "["
            right = ")" if hi_open else "]"
            raise invalid(key, f"numbers in {left}{lo:g}, {hi:g}{right}", value)
    return value

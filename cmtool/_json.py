"""JSON-safe numbers, shared by the results of every package."""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = ["json_float", "strict_json"]


def json_float(value: float | None, digits: int = 6) -> float | None:
    """Round to ``digits`` significant digits; None for None, NaN and Inf.

    Examples
    --------
    >>> json_float(3.14159265, 3), json_float(float("nan"))
    (3.14, None)
    """
    if value is None:
        return None
    value = float(value)
    if not math.isfinite(value):
        return None
    return float(f"{value:.{digits}g}")


def _finite_or_none(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite_or_none(v) for v in value]
    return value


def strict_json(value: Any, **kwargs: Any) -> str:
    """``json.dumps`` that writes strict JSON: a NaN or an infinity becomes ``null``.

    Python's ``json`` writes ``NaN`` and ``Infinity``, which no other JSON parser
    reads; the writer documents what ``null`` means where it can occur.

    Examples
    --------
    >>> strict_json({"snr_db": float("inf"), "levels": [10.0, float("inf")]}, sort_keys=True)
    '{"levels": [10.0, null], "snr_db": null}'
    """
    return json.dumps(_finite_or_none(value), allow_nan=False, **kwargs)

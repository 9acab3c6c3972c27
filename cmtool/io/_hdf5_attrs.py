"""HDF5 attribute values as plain Python values, their content checked (private).

Bad content of an attribute (text that is not UTF-8, a boolean or text where a
number belongs, an array of the wrong rank) is named with its attribute: it is
not damage to the file, and must not be reported as a truncated or corrupt one.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..exceptions import RecordingError

__all__ = ["attr_number", "attr_strings", "attr_value", "number_value", "plain"]

# h5py decodes invalid UTF-8 of a variable-length string with surrogateescape
_SURROGATE = re.compile("[\ud800-\udfff]")


def _not_text(where: str, key: str) -> RecordingError:
    return RecordingError(f"{where} attribute {key!r} is not valid UTF-8 text.")


def plain(value: Any, where: str, key: str) -> Any:
    """Turn an HDF5 attribute value into a plain Python value; text must be UTF-8."""
    if isinstance(value, bytes):
        try:
            return value.decode()
        except UnicodeDecodeError:
            raise _not_text(where, key) from None
    if isinstance(value, str):
        if _SURROGATE.search(value):
            raise _not_text(where, key)
        return str(value)
    if isinstance(value, np.ndarray):
        if value.ndim == 0:
            return plain(value[()], where, key)
        return [plain(v, where, key) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    return value


def attr_value(attrs: Mapping[str, Any], key: str, where: str) -> Any:
    """Return attribute ``key`` of ``attrs`` as a plain value (see :func:`plain`)."""
    try:
        value = attrs[key]
    except UnicodeDecodeError:  # h5py decoding the text itself
        raise _not_text(where, key) from None
    return plain(value, where, key)


def number_value(value: Any, where: str, key: str) -> float:
    """Return a plain attribute value as a finite float; a bool or text is not a number."""
    if isinstance(value, bool):  # float(True) would make fs = 1 Hz
        raise RecordingError(f"{where} attribute {key!r} is a boolean ({value!r}), not a "
                             "number.")
    if isinstance(value, str):
        try:
            float(value)
        except ValueError:
            pass
        else:
            raise RecordingError(f"{where} attribute {key!r} is text ({value!r}), not a "
                                 "number; store it as a number.")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise RecordingError(f"{where} attribute {key!r} is not a number: {value!r}.") from None
    if not math.isfinite(out):
        raise RecordingError(f"{where} attribute {key!r} is not finite: {value!r}.")
    return out


def attr_number(attrs: Mapping[str, Any], key: str, where: str) -> float:
    """Return attribute ``key`` of ``attrs`` as a finite float (see :func:`number_value`)."""
    return number_value(attr_value(attrs, key, where), where, key)


def attr_strings(attrs: Mapping[str, Any], key: str, where: str) -> list[str]:
    """Return attribute ``key`` of ``attrs``, a string or 1-D array of strings, as a list."""
    try:
        arr = np.asarray(attrs[key])
    except UnicodeDecodeError:
        raise _not_text(where, key) from None
    if arr.ndim > 1:
        raise RecordingError(f"{where} attribute {key!r} must be a string or a 1-D array of "
                             f"strings, got shape {arr.shape}.")
    values = np.atleast_1d(arr).tolist()
    bad = next((v for v in values if not isinstance(v, str | bytes)), None)
    if bad is not None:
        raise RecordingError(f"{where} attribute {key!r} must hold strings, got {bad!r}.")
    return [plain(v, where, key) for v in values]

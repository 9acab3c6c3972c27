"""Grey-scale mathematical morphology for 1-D signals and the multiscale morphological filter.

Definitions (Serra 1982; Maragos and Schafer 1987), for a structuring element (SE)
``g[k]``, ``k = 0 .. L-1``, whose origin is ``c = (L - 1) // 2``::

    erosion   (x ⊖ g)[n] = min_k  x[n + k - c] - g[k]
    dilation  (x ⊕ g)[n] = max_k  x[n - k + c] + g[k]      (the reflected SE)
    opening   O(x) = (x ⊖ g) ⊕ g        closing   C(x) = (x ⊕ g) ⊖ g

Samples outside the signal are ignored (the erosion pads with +inf and the dilation
with -inf), so that ``O(x) <= x <= C(x)`` and the idempotence ``O(O(x)) = O(x)``,
``C(C(x)) = C(x)`` hold up to the last sample, not only in the interior.

A flat SE (``g = 0``, given as an int length) uses the van Herk / Gil-Werman running
minimum and maximum: three comparisons per sample whatever ``L``, so each pass is
O(n) (windows shorter than 24 samples use at most five vectorised window-doubling
passes instead, which is faster there). Shaped SEs (triangle, semicircle) run a
compiled O(n L) loop.
"""

from __future__ import annotations

import functools
import logging
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._numba import cached_njit
from .._validation import check_int, check_option, check_positive, invalid, shown
from ._common import safe_exponent, scaled, signal_along

__all__ = [
    "MORPHOLOGICAL_OPERATORS",
    "closing",
    "dilation",
    "erosion",
    "morphological_filter",
    "multiscale_morphological_filter",
    "opening",
    "structuring_element",
]

logger = logging.getLogger(__name__)

_SHAPES = ("flat", "triangle", "semicircle")

_MAX_SE_LENGTH = 2**27
"""Longest structuring element of :func:`structuring_element` [samples]. An SE is as long
as the pattern it keeps or removes, about one impact response (milliseconds: thousands of
samples), and never longer than the signal it is used on; 2**27 samples (1 GiB of
float64, minutes at any sample rate) is far beyond either, while 2**36 would fail in the
allocation (512 GiB) rather than here."""


# --------------------------------------------------------------------------- kernels
@cached_njit(nogil=True)
def _running_extreme_vhgw(x2d, before, after, sign, out):  # pragma: no cover - compiled
    """Compute ``sign * min(sign * x)`` over the window ``[i - before, i + after]``.

    van Herk / Gil-Werman: prefix and suffix minima inside blocks of the window
    length ``w``, then ``min(suffix[i], prefix[i + w - 1])``; samples outside the
    signal count as +inf (after the sign flip). The signal is processed in chunks
    of about 16k samples so that the two work buffers stay in cache.
    """
    rows, n = x2d.shape
    w = before + after + 1
    chunk = max(1, 16384 // w) * w
    g = np.empty(chunk + 2 * w)
    h = np.empty(chunk + 2 * w)
    inf = np.inf
    for r in range(rows):
        for c0 in range(0, n, chunk):
            cn = min(chunk, n - c0)
            # padded index c0 + p holds signal sample c0 + p - before
            nblk = (cn + 2 * w - 2) // w
            interior = c0 - before >= 0 and c0 + nblk * w - before <= n
            for b in range(nblk):
                s = b * w
                acc = inf
                for q in range(w):
                    j = c0 + s + q - before
                    if interior or 0 <= j < n:
                        v = sign * x2d[r, j]
                    else:
                        v = inf
                    acc = v if v < acc else acc
                    g[s + q] = acc
                acc = inf
                for q in range(w - 1, -1, -1):
                    j = c0 + s + q - before
                    if interior or 0 <= j < n:
                        v = sign * x2d[r, j]
                    else:
                        v = inf
                    acc = v if v < acc else acc
                    h[s + q] = acc
            for i in range(cn):
                a = h[i]
                c = g[i + w - 1]
                out[r, c0 + i] = sign * (a if a < c else c)


@cached_njit(nogil=True, fastmath={"nnan", "nsz"})
def _running_extreme_doubling(x2d, before, after, sign, out):  # pragma: no cover - compiled
    """Compute what :func:`_running_extreme_vhgw` does, by window doubling (short windows).

    ``m_2w[i] = min(m_w[i], m_w[i + w])`` until ``2w`` exceeds the window, then one
    overlapping pair; ``ceil(log2(w))`` vectorisable passes over a cached chunk.
    """
    rows, n = x2d.shape
    w = before + after + 1
    chunk = 4096
    a = np.empty(chunk + w - 1)
    inf = np.inf
    for r in range(rows):
        for c0 in range(0, n, chunk):
            cn = min(chunk, n - c0)
            m = cn + w - 1
            base = c0 - before
            if base >= 0 and base + m <= n:
                for p in range(m):
                    a[p] = sign * x2d[r, base + p]
            else:
                for p in range(m):
                    j = base + p
                    a[p] = sign * x2d[r, j] if 0 <= j < n else inf
            width = 1
            while 2 * width <= w:
                lim = m - width
                for p in range(lim):
                    u = a[p]
                    v = a[p + width]
                    a[p] = u if u < v else v
                m = lim
                width *= 2
            off = w - width
            for i in range(cn):
                u = a[i]
                v = a[i + off]
                out[r, c0 + i] = sign * (u if u < v else v)


_DOUBLING_MAX_WINDOW = 24  # measured crossover: doubling wins below, van Herk above


def _running_extreme(x2d, before, after, sign, out):
    """Compute the running min (sign=+1) or max (sign=-1) over ``[i - before, i + after]``."""
    if before + after + 1 <= _DOUBLING_MAX_WINDOW:
        _running_extreme_doubling(x2d, before, after, sign, out)
    else:
        _running_extreme_vhgw(x2d, before, after, sign, out)


@cached_njit(nogil=True)
def _shaped_extreme(x2d, g, origin, sign, out):  # pragma: no cover - compiled
    """Erosion (sign=+1) or dilation (sign=-1) by a non-flat SE ``g``.

    erosion:  out[n] = min_k x[n + k - origin] - g[k]
    dilation: out[n] = max_k x[n - k + origin] + g[k]
    (as ``sign * min_k (sign * x[j] - g[k])``), samples outside the signal ignored.
    """
    rows, n = x2d.shape
    length = g.shape[0]
    if sign > 0:
        lo = origin                 # j = i + k - origin >= 0 for all k when i >= lo
        hi = n - (length - 1 - origin)
    else:
        lo = length - 1 - origin    # j = i - k + origin
        hi = n - origin
    for r in range(rows):
        for i in range(n):
            acc = np.inf
            if lo <= i < hi:
                for k in range(length):
                    j = i + k - origin if sign > 0 else i - k + origin
                    v = sign * x2d[r, j] - g[k]
                    acc = v if v < acc else acc
            else:
                for k in range(length):
                    j = i + k - origin if sign > 0 else i - k + origin
                    if 0 <= j < n:
                        v = sign * x2d[r, j] - g[k]
                        acc = v if v < acc else acc
            out[r, i] = sign * acc


# --------------------------------------------------------------------------- SE handling
def structuring_element(length: int, shape: Literal["flat", "triangle", "semicircle"] = "flat",
                        *, height: float | None = None) -> NDArray[np.float64]:
    """Return a structuring element (SE) of ``length`` samples.

    Parameters
    ----------
    length : int
        Number of samples, from 1 to 2**27 (an SE is about one impact response long,
        and no longer than the signal it is used on).
    shape : {'flat', 'triangle', 'semicircle'}, optional
        ``'flat'`` is all zeros (height must be None); ``'triangle'`` rises linearly
        from 0 at both ends to ``height`` at the centre; ``'semicircle'`` is
        ``height * sqrt(1 - u**2)`` with ``u`` running from -1 to 1 along the SE.
    height : float, optional
        Peak height of a shaped SE in signal units (default 1.0). It should be
        comparable with the signal amplitude: a shaped SE far taller than the signal
        makes the operators differ from the flat ones by a near-constant offset.

    Returns
    -------
    ndarray, shape (length,)
        The SE values ``g[k]``; the origin is sample ``(length - 1) // 2``.

    Examples
    --------
    >>> from cmtool.dsp import structuring_element
    >>> structuring_element(5, "triangle", height=2.0).tolist()
    [0.0, 1.0, 2.0, 1.0, 0.0]
    """
    length = check_int("length", length, minimum=1)
    if length > _MAX_SE_LENGTH:
        raise invalid("length", f"integers from 1 to {_MAX_SE_LENGTH} (2**27 samples: an SE "
                      "is about one impact response long)", shown(length))
    check_option("shape", shape, _SHAPES)
    if shape == "flat":
        if height is not None:
            raise invalid("height", "None for a flat structuring element", height)
        return np.zeros(length)
    h = 1.0 if height is None else check_positive("height", height)
    if length == 1:
        return np.array([h])
    u = np.linspace(-1.0, 1.0, length)
    if shape == "triangle":
        return h * (1.0 - np.abs(u))
    return h * np.sqrt(np.clip(1.0 - u * u, 0.0, None))


def _samples(length: int) -> str:
    """``'N samples'``, or the size of a huge ``N`` (``'an integer of 100 bits'``)."""
    described = shown(length)
    return f"{described} samples" if isinstance(described, int) else repr(described)


def _as_se(se: Any, n: int) -> tuple[int | None, np.ndarray | None]:
    """Return ``(flat_length, None)`` or ``(None, values)`` for a user SE; check it fits."""
    if isinstance(se, int | np.integer) and not isinstance(se, bool):
        length = check_int("se", se, minimum=1)
        values = None
    else:
        try:
            raw = np.asarray(se)
        except (TypeError, ValueError):  # a ragged nesting
            raise invalid("se", "positive int lengths or 1-D finite arrays",
                          type(se).__name__) from None
        if raw.dtype.kind not in "fiub":  # a cast reads text as numbers, drops imaginary parts
            raise invalid("se", "positive int lengths or 1-D finite arrays",
                          type(se).__name__)
        if raw.dtype.kind == "b":  # scipy.ndimage's footprint: read as heights 1 and 0
            raise invalid("se", "positive int lengths or 1-D finite arrays of heights (a "
                          "boolean footprint is none: give the length of a flat SE)",
                          f"an array of {raw.size} booleans")
        values = raw.astype(np.float64)
        if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
            raise invalid("se", "positive int lengths or non-empty 1-D finite arrays",
                          f"an array of shape {values.shape}")
        length = values.size
    if length > n:
        raise invalid("se", f"structuring elements no longer than the signal ({n} samples)",
                      f"a structuring element of {length} samples" if length < 10**20 else
                      f"a structuring element whose length is {shown(length)}")
    if values is None or not np.any(values):  # an all-zero array is a flat SE: fast path
        return length, None
    return None, values


def _rows(x: np.ndarray, axis: int) -> tuple[np.ndarray, tuple[int, ...]]:
    moved = np.moveaxis(x, axis, -1)
    shape = moved.shape
    return np.ascontiguousarray(moved.reshape(-1, shape[-1]), dtype=np.float64), shape


def _unrows(y: np.ndarray, shape: tuple[int, ...], axis: int) -> np.ndarray:
    return np.moveaxis(y.reshape(shape), -1, axis)


def _flat(x2d: np.ndarray, before: int, after: int, sign: float,
          out: np.ndarray | None = None) -> np.ndarray:
    if out is None:
        out = np.empty_like(x2d)
    _running_extreme(x2d, before, after, sign, out)
    return out


def _origin(length: int) -> tuple[int, int]:
    before = (length - 1) // 2
    return before, length - 1 - before


def _erode2d(x2d: np.ndarray, flat: int | None, values: np.ndarray | None) -> np.ndarray:
    if flat is not None:
        before, after = _origin(flat)
        return _flat(x2d, before, after, 1.0)
    out = np.empty_like(x2d)
    _shaped_extreme(x2d, values, (values.size - 1) // 2, 1.0, out)
    return out


def _dilate2d(x2d: np.ndarray, flat: int | None, values: np.ndarray | None) -> np.ndarray:
    if flat is not None:
        before, after = _origin(flat)
        return _flat(x2d, after, before, -1.0)  # reflected window
    out = np.empty_like(x2d)
    _shaped_extreme(x2d, values, (values.size - 1) // 2, -1.0, out)
    return out


def _apply(x: ArrayLike, se: Any, axis: int, operator: str) -> np.ndarray:
    """Validate ``x`` and ``se`` and apply one operator of :data:`MORPHOLOGICAL_OPERATORS`."""
    arr, ax = signal_along(x, axis)
    flat, values = _as_se(se, arr.shape[ax])
    x2d, shape = _rows(arr, ax)
    with np.errstate(over="ignore", invalid="ignore"):  # refused by _held instead
        out = _combine(x2d, flat, values, operator)
    return _unrows(_held(out, operator), shape, ax)


def _held(out: np.ndarray, operator: str) -> np.ndarray:
    """Return ``out``, or refuse a result beyond float64 (an inf, or NaN of inf - inf).

    The gradient of samples of +-1e308 is 2e308, an erosion by an SE of 1e308 of
    samples of -1e308 too: such results were inf with an overflow warning.
    """
    if not np.all(np.isfinite(out)):
        raise invalid("x", f"signals and SEs whose {operator} float64 can hold",
                      f"a signal whose {operator} is beyond 1.8e308 in magnitude")
    return out


def erosion(x: ArrayLike, se: int | ArrayLike, *, axis: int = -1) -> NDArray[np.float64]:
    """Grey-scale erosion ``min_k x[n + k - c] - g[k]`` (running minimum for a flat SE).

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    se : int or array_like
        Structuring element: an int is the length of a flat SE in samples; an array
        gives the SE values (see :func:`structuring_element`). Not longer than the
        signal.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray
        Same shape as ``x``.

    Examples
    --------
    >>> from cmtool.dsp import erosion
    >>> erosion([3.0, 1.0, 4.0, 1.0, 5.0, 9.0], 3).tolist()
    [1.0, 1.0, 1.0, 1.0, 1.0, 5.0]
    """
    return _apply(x, se, axis, "erosion")


def dilation(x: ArrayLike, se: int | ArrayLike, *, axis: int = -1) -> NDArray[np.float64]:
    """Grey-scale dilation ``max_k x[n - k + c] + g[k]`` (running maximum for a flat SE).

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    se : int or array_like
        Structuring element: an int is the length of a flat SE in samples; an array
        gives the SE values (see :func:`structuring_element`). Not longer than the
        signal.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray
        Same shape as ``x``.

    Examples
    --------
    >>> from cmtool.dsp import dilation
    >>> dilation([3.0, 1.0, 4.0, 1.0, 5.0, 9.0], 3).tolist()
    [3.0, 4.0, 4.0, 5.0, 9.0, 9.0]
    """
    return _apply(x, se, axis, "dilation")


def opening(x: ArrayLike, se: int | ArrayLike, *, axis: int = -1) -> NDArray[np.float64]:
    """Morphological opening ``(x ⊖ g) ⊕ g``: removes peaks narrower than the SE.

    Anti-extensive (``opening(x) <= x``), increasing and idempotent.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    se : int or array_like
        Structuring element: an int is the length of a flat SE in samples; an array
        gives the SE values (see :func:`structuring_element`). Not longer than the
        signal.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray
        Same shape as ``x``.

    Examples
    --------
    >>> from cmtool.dsp import opening
    >>> opening([0.0, 0.0, 5.0, 0.0, 0.0, 2.0, 2.0, 2.0], 3).tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 2.0, 2.0]
    """
    return _apply(x, se, axis, "opening")


def closing(x: ArrayLike, se: int | ArrayLike, *, axis: int = -1) -> NDArray[np.float64]:
    """Morphological closing ``(x ⊕ g) ⊖ g``: fills valleys narrower than the SE.

    Extensive (``closing(x) >= x``), increasing and idempotent.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    se : int or array_like
        Structuring element: an int is the length of a flat SE in samples; an array
        gives the SE values (see :func:`structuring_element`). Not longer than the
        signal.
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray
        Same shape as ``x``.

    Examples
    --------
    >>> from cmtool.dsp import closing
    >>> closing([0.0, 0.0, -5.0, 0.0, 0.0], 3).tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0]
    """
    return _apply(x, se, axis, "closing")


# --------------------------------------------------------------------------- combinations
def _flat_average(x2d: np.ndarray, length: int, work: list[np.ndarray]) -> np.ndarray:
    """(O(C(x)) + C(O(x))) / 2 for a flat SE in six running extrema, into ``work`` buffers.

    Uses ``E(E(y)) = E'(y)`` and ``D(D(y)) = D'(y)`` with the doubled window, exact with
    the ignore-outside boundary rule. The result is left in ``work[0]``.
    """
    before, after = _origin(length)
    a, b, c = work
    _running_extreme(x2d, after, before, -1.0, a)          # a = D(x)
    _running_extreme(a, 2 * before, 2 * after, 1.0, b)     # b = E(E(D(x)))
    _running_extreme(b, after, before, -1.0, a)            # a = O(C(x))
    _running_extreme(x2d, before, after, 1.0, b)           # b = E(x)
    _running_extreme(b, 2 * after, 2 * before, -1.0, c)    # c = D(D(E(x)))
    _running_extreme(c, before, after, 1.0, b)             # b = C(O(x))
    np.add(a, b, out=a)
    a *= 0.5
    return a


class _Family:
    """The erosion family of one SE on rows ``x``, each member computed once, when needed.

    For a flat SE, ``E(E(y)) = E'(y)`` and ``D(D(y)) = D'(y)`` with the doubled window
    (exact with the ignore-outside boundary rule), which saves a pass in the
    open-closing and close-opening.
    """

    def __init__(self, x: np.ndarray, flat: int | None, values: np.ndarray | None) -> None:
        self.x, self._length, self._values = x, flat, values

    def _ero(self, y: np.ndarray) -> np.ndarray:
        return _erode2d(y, self._length, self._values)

    def _dil(self, y: np.ndarray) -> np.ndarray:
        return _dilate2d(y, self._length, self._values)

    @functools.cached_property
    def erosion(self) -> np.ndarray:
        return self._ero(self.x)

    @functools.cached_property
    def dilation(self) -> np.ndarray:
        return self._dil(self.x)

    @functools.cached_property
    def opening(self) -> np.ndarray:
        return self._dil(self.erosion)

    @functools.cached_property
    def closing(self) -> np.ndarray:
        return self._ero(self.dilation)

    @functools.cached_property
    def open_close(self) -> np.ndarray:
        if self._length is None:
            return self._dil(self._ero(self.closing))
        before, after = _origin(self._length)  # D(E(E(D(x)))) = D(E2(D(x)))
        return _flat(_flat(self.dilation, 2 * before, 2 * after, 1.0), after, before, -1.0)

    @functools.cached_property
    def close_open(self) -> np.ndarray:
        if self._length is None:
            return self._ero(self._dil(self.opening))
        before, after = _origin(self._length)  # E(D(D(E(x)))) = E(D2(E(x)))
        return _flat(_flat(self.erosion, 2 * after, 2 * before, -1.0), before, after, 1.0)


# name: (formula shown to users, how to compute it from the family)
_OPERATORS: dict[str, tuple[str, Callable[[_Family], np.ndarray]]] = {
    "erosion": ("x ⊖ g", lambda f: f.erosion),
    "dilation": ("x ⊕ g", lambda f: f.dilation),
    "opening": ("O(x) = (x ⊖ g) ⊕ g", lambda f: f.opening),
    "closing": ("C(x) = (x ⊕ g) ⊖ g", lambda f: f.closing),
    "open_close": ("O(C(x))", lambda f: f.open_close),
    "close_open": ("C(O(x))", lambda f: f.close_open),
    "average": ("(O(C(x)) + C(O(x))) / 2  (open-closing / close-opening average)",
                lambda f: 0.5 * (f.open_close + f.close_open)),
    "midrange": ("(O(x) + C(x)) / 2", lambda f: 0.5 * (f.opening + f.closing)),
    "gradient": ("(x ⊕ g) - (x ⊖ g)  (morphological gradient)",
                 lambda f: f.dilation - f.erosion),
    "tophat": ("x - O(x)  (white top-hat: positive impulses)", lambda f: f.x - f.opening),
    "blackhat": ("C(x) - x  (black top-hat: negative impulses)", lambda f: f.closing - f.x),
    "difference": ("C(x) - O(x)  (difference filter: impulses of both signs)",
                   lambda f: f.closing - f.opening),
}

MORPHOLOGICAL_OPERATORS: Mapping[str, str] = MappingProxyType(
    {name: formula for name, (formula, _) in _OPERATORS.items()})
"""Names accepted by the ``operator`` parameter and the operator each computes."""


def _combine(x2d: np.ndarray, flat: int | None, values: np.ndarray | None, operator: str,
             work: list[np.ndarray] | None = None) -> np.ndarray:
    """Apply one operator to rows; always a new array or one of the ``work`` buffers.

    The flat ``'average'``, the most used, runs in the three ``work`` buffers
    (allocated here when None), which the multiscale filter reuses across scales.
    """
    if flat is not None and operator == "average":
        return _flat_average(x2d, flat, work or [np.empty_like(x2d) for _ in range(3)])
    return _OPERATORS[operator][1](_Family(x2d, flat, values))


def morphological_filter(x: ArrayLike, se: int | ArrayLike, *,
                         operator: str = "average", axis: int = -1) -> NDArray[np.float64]:
    """Apply one morphological combination operator with the structuring element ``se``.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    se : int or array_like
        Flat SE length in samples, or SE values (see :func:`structuring_element`).
    operator : str, optional
        One of the keys of :data:`MORPHOLOGICAL_OPERATORS` (default ``'average'``):

        ===============  =====================================================
        ``average``      ``(O(C(x)) + C(O(x))) / 2``, smooths noise, keeps shape
        ``gradient``     ``(x ⊕ g) - (x ⊖ g)``, both edges of each impulse
        ``tophat``       ``x - O(x)``, positive impulses
        ``blackhat``     ``C(x) - x``, negative impulses
        ``difference``   ``C(x) - O(x)``, impulses of both signs
        ``midrange``     ``(O(x) + C(x)) / 2``
        others           ``erosion``, ``dilation``, ``opening``, ``closing``,
                         ``open_close`` = O(C(x)), ``close_open`` = C(O(x))
        ===============  =====================================================
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray
        Same shape as ``x``.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import morphological_filter
    >>> x = np.zeros(20)
    >>> x[10] = 1.0
    >>> float(morphological_filter(x, 5, operator="tophat")[10])
    1.0
    """
    check_option("operator", operator, MORPHOLOGICAL_OPERATORS)
    return _apply(x, se, axis, operator)


def _std(row: np.ndarray) -> float:
    """Return the standard deviation of ``row``, scaled exactly where its squares cannot hold.

    The squares of samples of 1e300 overflow (an infinite height, refused as if the
    caller had given it), their sum at 1.7e308 too (NaN: a flat SE), and those of 1e-300
    underflow (0: a flat SE). Rows within the safe range are computed as given.
    """
    exponent = safe_exponent(row)
    if exponent is None:
        return float(np.std(row))
    return float(np.ldexp(np.std(np.ldexp(row, -exponent)), exponent[0]))


def multiscale_morphological_filter(
    x: ArrayLike, *, scales: Any, operator: str = "average",
    shape: Literal["flat", "triangle", "semicircle"] = "flat",
    weights: Literal["equal", "kurtosis"] | ArrayLike = "equal",
    height: float | None = None, axis: int = -1,
) -> NDArray[np.float64]:
    """Weighted sum of one morphological operator over several SE lengths (MMF).

    ``y = sum_s w_s F(x; g_s)`` with ``sum_s w_s = 1``, where ``F`` is ``operator``
    (see :func:`morphological_filter`) and ``g_s`` the SE of length ``scales[s]``.

    This is the multiscale scheme behind the weighted multi-scale morphological
    gradient filter of Li et al. (2011), which the seed paper uses to denoise
    inter-shaft bearing signals; with ``operator='gradient'`` and
    ``weights='kurtosis'`` it is a data-weighted multiscale morphological gradient.
    The default ``operator='average'`` (the open-closing / close-opening average of
    Maragos and Schafer 1987) suppresses noise while keeping the impulse shape;
    ``'gradient'``, ``'tophat'`` and ``'difference'`` extract the impulses.

    Parameters
    ----------
    x : array_like
        Signal; samples along ``axis``.
    scales : sequence of int
        SE lengths in samples, each >= 1 and not longer than the signal. A common
        choice runs from a few samples up to about the duration of one impact response.
    operator : str, optional
        Combination operator, a key of :data:`MORPHOLOGICAL_OPERATORS`.
    shape : {'flat', 'triangle', 'semicircle'}, optional
        SE shape (see :func:`structuring_element`).
    weights : {'equal', 'kurtosis'} or array_like, optional
        ``'equal'``: ``w_s = 1/S``. ``'kurtosis'``: ``w_s`` proportional to the
        (non-excess) kurtosis of each scale's output, computed per signal, which
        favours the scales that return impulsive output. An array gives one
        non-negative weight per scale (normalised to sum 1).
    height : float, optional
        Height of a shaped SE in signal units; default ``0.1 * std(x)`` of each signal
        (ignored, and must be None, for ``shape='flat'``).
    axis : int, optional
        Axis of the samples (default -1).

    Returns
    -------
    ndarray
        Same shape as ``x``.

    References
    ----------
    B. Li, P. Zhang, Z. Wang, S. Mi, D. Liu, "A weighted multi-scale morphological
    gradient filter for rolling element bearing fault detection", ISA Transactions 50
    (2011) 599-608. P. Maragos, R. Schafer, "Morphological filters - Part I",
    IEEE Trans. ASSP 35 (1987) 1153-1169.

    Examples
    --------
    >>> import numpy as np
    >>> from cmtool.dsp import multiscale_morphological_filter
    >>> rng = np.random.default_rng(0)
    >>> x = np.zeros(2000)
    >>> x[::200] = 5.0
    >>> y = multiscale_morphological_filter(x + 0.3 * rng.standard_normal(2000),
    ...                                     scales=[3, 5, 7], operator="tophat")
    >>> print(f"{y[::200].mean():.0f}")
    5
    """
    check_option("operator", operator, MORPHOLOGICAL_OPERATORS)
    check_option("shape", shape, _SHAPES)
    arr, ax = signal_along(x, axis)
    n = arr.shape[ax]
    try:
        # as Python objects, so that check_int refuses bools and text as everywhere else
        scale_list = np.atleast_1d(np.asarray(scales, dtype=object)).tolist()
        nested = np.ndim(scales) > 1
    except (TypeError, ValueError):
        raise invalid("scales", "non-empty sequences of int SE lengths", scales) from None
    if not scale_list or nested:
        raise invalid("scales", "non-empty sequences of int SE lengths", scales)
    scale_list = [check_int("scales", s, minimum=1) for s in scale_list]
    too_long = [s for s in scale_list if s > n]
    if too_long:  # named by the first and the count, not the whole (maybe huge) list
        more = f" (and {len(too_long) - 1} more of the {len(scale_list)} scales)" \
            if len(too_long) > 1 else ""
        raise invalid("scales", f"SE lengths no longer than the signal ({n} samples)",
                      f"a scale of {_samples(too_long[0])}{more}")
    if shape == "flat" and height is not None:
        raise invalid("height", "None for shape='flat'", height)
    if isinstance(weights, str):
        check_option("weights", weights, ("equal", "kurtosis"))
        w_fixed = (None if weights == "kurtosis"
                   else np.full(len(scale_list), 1.0 / len(scale_list)))
    else:
        allowed = (f"'equal', 'kurtosis' or {len(scale_list)} non-negative finite numbers "
                   "with a positive sum")
        try:
            raw = np.asarray(weights)
        except (TypeError, ValueError):  # a ragged nesting
            raise invalid("weights", allowed, weights) from None
        if raw.dtype.kind not in "fiub":  # a cast reads text as numbers, drops imaginary parts
            raise invalid("weights", allowed, weights)
        w_fixed = raw.astype(np.float64)
        if (w_fixed.shape != (len(scale_list),) or not np.all(np.isfinite(w_fixed))
                or np.any(w_fixed < 0) or not w_fixed.max(initial=0.0) > 0):
            raise invalid("weights", allowed, weights)
        with np.errstate(over="ignore"):
            total = w_fixed.sum()
        if not np.isfinite(total):  # weights of 1e308 sum to inf: every weight was 0
            w_fixed = w_fixed / w_fixed.max()
            total = w_fixed.sum()
        w_fixed = w_fixed / total
    if height is not None:
        height = check_positive("height", height)

    x2d, shp = _rows(arr, ax)
    work = [np.empty_like(x2d) for _ in range(3)] if shape == "flat" else None

    def scale_output(s: int) -> np.ndarray:
        """``F(x; g_s)`` for every row: a fresh array or one of the ``work`` buffers."""
        if shape == "flat":
            return _combine(x2d, s, None, operator, work)
        out = np.empty_like(x2d)
        for r in range(x2d.shape[0]):
            h = height if height is not None else 0.1 * _std(x2d[r])
            g = structuring_element(s, shape, height=h) if h > 0 else None
            out[r] = _combine(x2d[r:r + 1], s if g is None else None, g, operator)[0]
        return out

    if w_fixed is not None:
        y = np.zeros_like(x2d)
        with np.errstate(over="ignore", invalid="ignore"):  # refused by _held instead
            for s, w_s in zip(scale_list, w_fixed, strict=True):
                out_s = scale_output(s)
                out_s *= w_s  # the work buffers are rewritten by the next scale anyway
                y += out_s
        return _unrows(_held(y, operator), shp, ax)
    outputs = np.empty((len(scale_list),) + x2d.shape)
    with np.errstate(over="ignore", invalid="ignore"):  # refused by _held instead
        for i, s in enumerate(scale_list):
            outputs[i] = scale_output(s)
    _held(outputs, operator)
    centred = outputs - outputs.mean(axis=-1, keepdims=True)
    # the kurtosis is scale-free: scale where m4 would overflow (1e77) or underflow, exactly
    centred, _ = scaled(centred)
    m2 = np.mean(centred ** 2, axis=-1)
    m4 = np.mean(centred ** 4, axis=-1)
    kurt = np.where(m2 > 0, m4 / np.where(m2 > 0, m2, 1.0) ** 2, 0.0)
    total = kurt.sum(axis=0, keepdims=True)
    w = np.where(total > 0, kurt / np.where(total > 0, total, 1.0), 1.0 / len(scale_list))
    logger.debug("MMF kurtosis weights per scale %s: %s", scale_list, w.tolist())
    y = np.einsum("sr,srn->rn", w, outputs)
    return _unrows(y, shp, ax)

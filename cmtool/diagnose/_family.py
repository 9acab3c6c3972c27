"""Evidence for one fault family in one envelope spectrum, against the recording's own lines.

A fault family is ``k s f0`` for ``k = 1 .. K``: one common scale ``s`` within
the slip tolerance moves every harmonic together (slip and a speed reading
that is slightly off scale the whole family). The evidence is not the height
of the lines but how unusual they are *in this spectrum*: each harmonic's
ratio over the floor is ranked among the spectrum's bins that neither the
family (all its harmonics, spread by slip, and their sidebands) nor the shaft
harmonics explain. A line that stands above all of them gets a p-value of
about ``1 / N``; a family of such lines is evidence however line-rich, noisy
or scaled the recording is, while a line-rich spectrum that happens to have
something near a fault line gets little. The K p-values are combined with
Fisher's method and multiplied by the number of distinct scales tried.

The sidebands the hypothesis predicts (at the rate the defect passes the
load) are tested the same way, separately: they confirm the modulation.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import special

from ._lines import Comb, FaultLines
from ._results import LineMatch
from ._spectra import BandSpectrum

__all__ = ["FamilyMatch", "Prepared", "family_mask", "known_line_mask",
           "line_mask", "match_family"]

_FLOOR_P = 1e-300
_TAIL_FROM = 0.95  # the reference's tail above this quantile is modelled as exponential
# the most one line can weigh: two such lines alone reach about the detection threshold,
# three exceed it, one never does
_LINE_P = 1e-5
_SLIP_SPREAD = 0.01  # a line's skirt: random slip spreads harmonic k over about +-1 % of k f0
_MIN_REFERENCE = 20  # fewer unexplained bins leave nothing to rank a line against


def _max3(a: NDArray[Any]) -> NDArray[Any]:
    """Maximum of each bin and its two neighbours along the last axis (nothing beyond the ends)."""
    # three shifted maxima: several times faster than a general filter of size 3
    out = a.copy()
    np.maximum(out[..., 1:], a[..., :-1], out=out[..., 1:])
    np.maximum(out[..., :-1], a[..., 1:], out=out[..., :-1])
    return out


class Prepared:
    """Band spectra of one channel stacked, with what every family test shares.

    All bands of a channel have the same resolution and length (up to the
    highest envelope frequency analysed), so every family is tested in every
    band at once. ``ratio``: the spectra's ratios already stacked, if at hand.
    """

    def __init__(self, specs: list[BandSpectrum], known: NDArray[np.bool_],
                 exclude: NDArray[np.bool_] | None = None, *,
                 ratio: NDArray[np.float64] | None = None) -> None:
        self.specs = specs
        self.df = specs[0].df
        self.ratio = np.stack([s.ratio for s in specs]) if ratio is None else ratio
        masked = known
        self.masked = masked if exclude is None else (masked | exclude[None, :])
        self.peak = _max3(self.ratio)
        self.near = _max3(self.masked)
        # never reference bins, whatever the family: the masked ones and those without power
        self.blocked = self.masked | ~(self.ratio > 0)

    def wide(self, b: int, idx: NDArray[np.intp], half: int) -> NDArray[np.float64]:
        """Band ``b``'s ratio at bins ``idx``, each the maximum over ``2 half + 1`` bins."""
        # only a few bins are read: their windows cost less than filtering the whole stack;
        # a window cut by an end of the spectrum takes its last bin again (the ratio is >= 0,
        # so this is the maximum of what lies inside)
        cols = np.clip(idx[:, None] + np.arange(-half, half + 1)[None, :], 0,
                       self.ratio.shape[1] - 1)
        return self.ratio[b, cols].max(axis=1)

    def select(self, rows: NDArray[np.intp]) -> Prepared:
        """Return the stack of the bands ``rows`` (with their masks)."""
        sub = Prepared.__new__(Prepared)
        sub.specs, sub.df = [self.specs[b] for b in rows], self.df
        sub.ratio, sub.masked = self.ratio[rows], self.masked[rows]
        sub.peak, sub.near = self.peak[rows], self.near[rows]
        sub.blocked = self.blocked[rows]
        return sub

    def band(self, b: int) -> Prepared:
        """Return the one-band stack of band ``b`` (with its masks)."""
        return self.select(np.array([b]))


@dataclass(frozen=True, slots=True, eq=False)
class FamilyMatch:
    """The evidence for one fault family in one band.

    Attributes
    ----------
    fault : str
    band : tuple of float
    scale : float
        The family's common scale (1 = the kinematic line).
    log10_p : float
        ``-log10`` of the family's p-value (harmonics, Fisher, times the scales
        tried); larger is stronger.
    sideband_log10_p : float
        ``-log10`` of the sidebands' combined p-value (0 when none predicted).
    sideband_window_hz : float
        Half width of each sideband's search window [Hz] (0 when none predicted).
    strength_db : float
        Mean ratio over the floor of the harmonics tested [dB].
    kurtosis : float
        Excess kurtosis of the band's envelope.
    """

    fault: str
    band: tuple[float, float]
    scale: float
    log10_p: float
    sideband_log10_p: float
    sideband_window_hz: float
    strength_db: float
    kurtosis: float
    spectrum: BandSpectrum
    _harmonic_hz: NDArray[np.float64]
    _harmonic_values: NDArray[np.float64]
    _harmonic_p: NDArray[np.float64]
    _sideband_labels: tuple[str, ...]
    _sideband_hz: NDArray[np.float64]
    _sideband_values: NDArray[np.float64]
    _sideband_p: NDArray[np.float64]

    @property
    def harmonics(self) -> tuple[LineMatch, ...]:
        """The K harmonics and what was found at each."""
        return tuple(_evidence(f"{k}x", c, self.spectrum, v, p) for k, (c, v, p) in enumerate(
            zip(self._harmonic_hz, self._harmonic_values, self._harmonic_p, strict=True),
            start=1))

    @property
    def sidebands(self) -> tuple[LineMatch, ...]:
        """The first-order sidebands of each harmonic (empty when none predicted)."""
        return tuple(_evidence(lab, c, self.spectrum, v, p) for lab, c, v, p in zip(
            self._sideband_labels, self._sideband_hz, self._sideband_values, self._sideband_p,
            strict=True))

    @property
    def untested_low(self) -> tuple[int, ...]:
        """Which of the first two harmonics could not be tested (on a masked line)."""
        return tuple(k for k, v in enumerate(self._harmonic_values[:2], 1) if np.isnan(v))

    @property
    def n_tested(self) -> int:
        """Harmonics that could be tested (not on a masked line, inside the spectrum)."""
        return int(np.count_nonzero(~np.isnan(self._harmonic_p)))


def known_line_mask(ratio: NDArray[np.float64], df: float,
                    combs: tuple[Comb, ...], *, min_ratio: float,
                    half_width: int = 2) -> NDArray[np.bool_]:
    """Bins holding a line of a healthy machine, for every band of a stack at once.

    Each comb ``(f, tol, anchored)`` is a line family a machine without a
    bearing defect has (a race speed, the mains, the load-zone rate): near each
    ``m f`` (within ``tol``) the highest bin is masked, with ``half_width`` bins
    either side, in every band where it stands ``min_ratio`` over the floor and
    is a peak inside the window (not the skirt of a line just outside it). An
    *anchored* comb is masked only in bands where its first or second harmonic
    is such a line: the comb must be there before a line near one of its
    higher harmonics is put down to it.
    A comb less than two bins apart (a race creeping at a fraction of an rpm)
    masks nothing: its harmonics cannot be told apart.

    Parameters
    ----------
    ratio : ndarray, shape (n_bands, n)
    df : float
    combs : tuple of Comb
    min_ratio : float
    half_width : int
    """
    ratio = np.atleast_2d(ratio)
    n_b, n = ratio.shape
    mask = np.zeros((n_b, n), dtype=bool)
    rows = np.arange(n_b)
    for f, tol, anchored, _line in combs:
        # under two bins apart, neighbouring harmonics share a window: the comb has no line of
        # its own to set aside (a creeping race), and its count of harmonics grows as 1 / f
        if f < 2.0 * df:
            continue
        m = np.arange(1, int((n - 1) * df / (f * (1 - tol))) + 1)
        lo = np.maximum((m * f * (1 - tol) / df).astype(np.int64) - 1, 0)
        hi = np.minimum(np.ceil(m * f * (1 + tol) / df).astype(np.int64) + 1, n - 1)
        found = []
        for a, b in zip(lo, hi, strict=True):
            if b <= a:
                continue
            j = a + np.argmax(ratio[:, a:b + 1], axis=1)
            # a line of its own (a peak inside the window), not the skirt of a neighbour
            found.append((j, (j > a) & (j < b) & (ratio[rows, j] >= min_ratio)))
        if not found:
            continue
        present = np.ones(n_b, dtype=bool)
        if anchored:
            present = found[0][1] | (found[1][1] if len(found) > 1 else False)
        # every line found (its band and bin) masked at once, with its neighbours inside
        band_of = np.concatenate([rows[hit & present] for _, hit in found])
        bin_of = np.concatenate([at[hit & present] for at, hit in found])
        cols = bin_of[:, None] + np.arange(-half_width, half_width + 1)[None, :]
        inside = (cols >= 0) & (cols < n)
        mask[np.broadcast_to(band_of[:, None], cols.shape)[inside], cols[inside]] = True
    return mask


def _intervals(n: int, centres: NDArray[np.float64], halves: NDArray[np.int64], df: float
               ) -> NDArray[np.bool_]:
    idx = np.rint(centres / df).astype(np.int64)
    ok = (idx >= 0) & (idx < n)
    lo = np.clip(idx[ok] - halves[ok], 0, n)
    hi = np.clip(idx[ok] + halves[ok] + 1, 0, n)
    edges = np.bincount(lo, minlength=n + 1) - np.bincount(hi, minlength=n + 1)
    return np.cumsum(edges[:-1]) > 0


def line_mask(n: int, df: float, centres: list[float], half_hz: float = 0.0,
              relative: float = 0.0) -> NDArray[np.bool_]:
    """Bins within two bins (plus ``half_hz`` and ``relative`` of the line) of ``centres``."""
    c = np.asarray(centres, dtype=np.float64)
    halves = (2 + (half_hz + relative * c) / df).astype(np.int64)
    return _intervals(n, c, halves, df)


def family_mask(n: int, df: float, lines: FaultLines, scale: float, orders: int,
                tol: float) -> NDArray[np.bool_]:
    """Bins of every harmonic (and half order) of the family, their slip skirts and sidebands.

    Where the modulation's own harmonics belong to the family
    (``lines.modulation_harmonics``), they are the sidebands of its harmonic 0.
    """
    step = 0.5 if lines.half_orders else 1.0
    fm = lines.modulation
    top = (n - 1) * df + orders * fm
    first = 0.0 if fm > 0 and lines.modulation_harmonics else step
    a = np.arange(first, top / (scale * lines.f0) + step, step)
    c = np.arange(-orders, orders + 1) if fm > 0 else np.zeros(1)
    centres = (a[:, None] * scale * lines.f0 + c[None, :] * fm).ravel()
    halves = (2 + (_SLIP_SPREAD * a[:, None] * lines.f0 + np.abs(c)[None, :] * fm * tol) / df
              ).astype(np.int64).ravel()
    return _intervals(n, centres, halves, df)


class _References:
    """The unexplained bins of each band's spectrum: their count and upper tail.

    Every band of a stack is ranked at once: the bins outside the reference
    are ``-inf`` (below any ratio). Each band's bins are sorted once: the tail
    is the end of the row, and a value's rank one binary search.
    """

    __slots__ = ("r_t", "sizes", "sorted", "theta")

    def __init__(self, stack: NDArray[np.float64]) -> None:
        # stack: (bands, bins), the bins that are not in the reference -inf
        stack = stack if stack.shape[1] else np.full((stack.shape[0], 1), -np.inf)
        self.sorted = np.sort(stack, axis=1)
        width = stack.shape[1]
        self.sizes = width - np.array([np.searchsorted(row, -np.inf, side="right")
                                       for row in self.sorted], dtype=np.int64)
        # the top n - t values of each band (t = the 95th percentile's rank), largest first
        n_top = self.sizes - (_TAIL_FROM * self.sizes).astype(np.int64)
        k = int(min(max(n_top.max(), 1), width))
        top = self.sorted[:, ::-1][:, :k]
        self.r_t = top[np.arange(stack.shape[0]), np.clip(n_top - 1, 0, k - 1)]
        with np.errstate(invalid="ignore"):  # a band without bins: -inf - -inf, not used
            excess = np.where(np.arange(k)[None, :] < n_top[:, None], top - self.r_t[:, None],
                              0.0)
        self.theta = np.maximum(excess.sum(axis=1) / np.maximum(n_top, 1), 1.0)

    def row(self, b: int) -> _References:
        """Return band ``b``'s reference alone."""
        one = _References.__new__(_References)
        one.sizes, one.sorted = self.sizes[b:b + 1], self.sorted[b:b + 1]
        one.r_t, one.theta = self.r_t[b:b + 1], self.theta[b:b + 1]
        return one

    def p_values(self, values: NDArray[np.float64], window: float) -> NDArray[np.float64]:
        """p-value of each value (bands, m) in its band, for a maximum over ``window`` bins.

        Below the reference's 95th percentile the p-value is the rank; above
        it, the tail is exponential with the mean excess of the top 5 % as its
        scale (at least 1, the tail of noise), and no single line counts for
        more than ``_LINE_P`` (so that one strong line is never a family).
        NaN where the value is (not tested) or the reference is too small.
        """
        r_t, theta = self.r_t[:, None], self.theta[:, None]
        with np.errstate(invalid="ignore"):
            tail = values > r_t
            body = ~tail & ~np.isnan(values)
            # a value far below the tail would overflow exp(); the rank replaces it below
            p1 = (1 - _TAIL_FROM) * np.exp(-np.maximum(values - r_t, 0.0) / theta)
        # the rank of a value below the tail (the reference bins at least as high): a value
        # in the tail (inf here) passes no bin
        below = np.where(body, values, np.inf)
        width = self.sorted.shape[1]
        rank = width - np.array([np.searchsorted(row, v, side="left")
                                 for row, v in zip(self.sorted, below, strict=True)],
                                dtype=np.int64)
        p1 = np.where(body, (rank + 1) / (self.sizes[:, None] + 1), p1)
        p1 = np.clip(p1, _LINE_P, 1.0 - 1e-16)
        out = -np.expm1(window * np.log1p(-p1))
        out[np.isnan(values) | (self.sizes < _MIN_REFERENCE)[:, None]] = np.nan
        return out


def _fisher(p: NDArray[np.float64]) -> NDArray[np.float64]:
    """Fisher's combination of each row's p-values (NaN: not counted; none: 1)."""
    tested = np.count_nonzero(~np.isnan(p), axis=-1)
    chi2 = -2.0 * np.nansum(np.log(np.maximum(p, _FLOOR_P)), axis=-1)
    return np.where(tested > 0, special.chdtrc(2 * tested, chi2), 1.0)


def match_family(prep: Prepared, lines: FaultLines, *, n_harmonics: int, tolerance: float,
                 sideband_orders: int, low_hz: float,
                 exclude: NDArray[np.bool_] | None = None) -> tuple[int, FamilyMatch]:
    """Fit and test one fault family in every band of a prepared stack; keep the strongest.

    Parameters
    ----------
    prep : Prepared
        The channel's band spectra with their masked bins (shaft harmonics and
        the lines another explanation accounts for): neither evidence nor reference.
    lines : FaultLines
    n_harmonics : int
        Harmonics tested (K).
    tolerance : float
        Relative half-range of the family's common scale.
    sideband_orders : int
        Sideband orders that belong to the family (excluded from the reference).
    low_hz : float
        Lowest frequency of the reference bins [Hz].
    exclude : ndarray of bool, optional
        More bins to leave out, for this test only (another family's lines).

    Returns
    -------
    band : int
        The band (index in the stack) where the family's evidence is strongest,
        the first of equals.
    match : FamilyMatch
        The evidence there, with the sidebands.
    """
    r = prep.ratio
    n_b, n = r.shape
    df = prep.df
    f0 = lines.f0
    blocked, near = prep.blocked, prep.near
    if exclude is not None:
        blocked = blocked | exclude[None, :]
        near = near | _max3(exclude)[None, :]
    k = np.arange(1, n_harmonics + 1)
    steps = max(int(2 * tolerance * n_harmonics * f0 / df * 2), 1)
    scales = np.linspace(1 - tolerance, 1 + tolerance, steps + 1)
    idx = np.rint(np.outer(k, scales * f0) / df).astype(np.int64)
    inside = idx < n - 2
    idx_c = np.minimum(idx, n - 1)
    values = np.where(inside[None] & ~near[:, idx_c], prep.peak[:, idx_c], np.nan)  # (B, K, S)
    # fmax: an untested (NaN) harmonic adds log(1) = 0
    score = np.log(np.fmax(values, 1.0)).sum(axis=1)
    best = np.argmax(score, axis=1)
    hv_all = values[np.arange(n_b), :, best]  # (B, K)
    lo = int(low_hz / df)
    # half-bin steps at the top harmonic: distinct three-bin windows are a sixth of them
    n_scales = max(1.0, len(scales) / 6.0)
    family: dict[tuple[int, int], NDArray[np.bool_]] = {}  # shared by bands of one scale

    def unexplained(rows: NDArray[np.intp] | slice, orders: int) -> NDArray[np.float64]:
        # the reference bins of each band in ``rows``, the others -inf
        keys = best[rows].tolist()
        for key in set(keys):
            if (key, orders) not in family:
                family[key, orders] = family_mask(n, df, lines, float(scales[key]), orders,
                                                  tolerance)
        explained = np.stack([family[key, orders][lo:] for key in keys])
        explained |= blocked[rows, lo:]
        return np.where(explained, -np.inf, r[rows, lo:])

    # A dense family (half orders, a slow modulation, a short recording) can
    # explain nearly every bin.  Its sideband orders are then given back to the
    # reference, the farthest first, until at least _MIN_REFERENCE bins are
    # left: a stricter test (for the sidebands too, then ranked among some of
    # their own) rather than none.
    stack = unexplained(slice(None), max(sideband_orders, 0))
    refs = _References(stack)
    for orders in range(max(sideband_orders, 0) - 1, -1, -1):
        few = np.flatnonzero(refs.sizes < _MIN_REFERENCE)
        if few.size == 0:
            break
        stack[few] = unexplained(few, orders)
        refs = _References(stack)
    hp_all = refs.p_values(hv_all, 3.0)  # a maximum over 3 bins
    levels = -np.log10(np.clip(_fisher(hp_all) * n_scales, _FLOOR_P, 1.0))
    # the harmonics decide the band (the first of equals); the sidebands are read there only
    b = int(np.argmax(levels))
    level, hp = float(levels[b]), hp_all[b]
    s = float(scales[best[b]])
    hv = hv_all[b]
    fm = lines.modulation
    labels: tuple[str, ...] = ()
    sb_hz = sb_v = sb_p = np.zeros(0)
    sb_log10 = 0.0
    half = 0
    if fm > 0:
        # the modulation rate is known to about 1 % (more where the speeds drift apart)
        half = 1 + int(lines.modulation_spread * fm / df)
        sb_hz = (k[:, None] * s * f0 + np.array([-1.0, 1.0])[None, :] * fm).ravel()
        i = np.rint(sb_hz / df).astype(np.int64)
        ok = (i > lo) & (i < n - half - 1)
        i_c = np.clip(i, 0, n - 1)
        sb_v = np.where(ok & ~near[b, i_c], prep.wide(b, i_c, half), np.nan)
        labels = _sideband_labels(n_harmonics)
        sb_p = refs.row(b).p_values(sb_v[None], 2.0 * half + 1)[0]
        sb_log10 = -math.log10(max(float(_fisher(sb_p)), _FLOOR_P))
    tested = hv[~np.isnan(hv)]
    strength = float(10 * np.log10(np.mean(np.maximum(tested, 1e-12)))) if tested.size else 0.0
    spec = prep.specs[b]
    return b, FamilyMatch(fault=lines.fault, band=spec.band, scale=s, log10_p=level,
                          sideband_log10_p=sb_log10, sideband_window_hz=half * df,
                          strength_db=strength,
                          kurtosis=spec.kurtosis, spectrum=spec, _harmonic_hz=k * s * f0,
                          _harmonic_values=hv, _harmonic_p=hp, _sideband_labels=labels,
                          _sideband_hz=sb_hz, _sideband_values=sb_v, _sideband_p=sb_p)


@functools.lru_cache(maxsize=8)
def _sideband_labels(n_harmonics: int) -> tuple[str, ...]:
    return tuple(f"{k}x{c:+d}fm" for k in range(1, n_harmonics + 1) for c in (-1, 1))


def _evidence(label: str, centre: float, spec: BandSpectrum, value: float, p: float
              ) -> LineMatch:
    r, df = spec.ratio, spec.df
    i = int(round(centre / df))
    found = centre
    if 1 <= i < r.size - 1:
        found = (i - 1 + int(np.argmax(r[i - 1:i + 2]))) * df
    snr = 10 * math.log10(value) if not math.isnan(value) and value > 0 else math.nan
    return LineMatch(label=label, expected_hz=float(centre), found_hz=float(found),
                     snr_db=float(snr), p_value=float(p))

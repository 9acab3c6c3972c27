"""The contact law of one rolling element with an EHL film in series with Hertz.

An element between the races is compressed by ``delta_H = (Q / K)^(1/n)`` (Hertz,
both contacts) while the lubricant keeps the surfaces apart by the central film
thickness ``h(Q)`` of the two contacts. With ``delta`` the geometric approach of
the races along the element (``delta > 0``: overlap of the dry profiles), the
load satisfies

    delta = delta_H(Q) - h(Q),        h(Q) = h_1 (Q / 1 N)^(-a)

(``a`` = 0.166 for line contacts, Pan & Hamrock 1989; 0.067 for point contacts,
Hamrock & Dowson 1977). The film is thin and very stiff at load (``dh/dQ`` is
small) and soft at light load, where ``dQ/d delta = Q / (delta_H / n + a h)``
falls to zero: an element takes up load smoothly as it enters the load zone,
instead of with the Hertz law's almost instantaneous stiffness
(``dQ/d delta ~ delta^(1/9)`` is 13 % of its loaded value 10 nm past contact).
Below 0.1 % of the bearing's load the law is tapered to zero (C2, reaching zero at
0.001 %), so that an element far from the load zone carries nothing. (A taper up
to 1 % of the load was tried to save the kernel some elements: it brought back
the spikes at slow rolling, where the flanking elements of the load zone carry
1-3 % of it: kurtosis 9-16 at 600 / +480 rpm, 300-500 N.)

The law is tabulated on a uniform grid of ``delta`` with ``Q`` and ``dQ/d delta``
at the nodes (cubic Hermite interpolation; the kernel reads each interval's
polynomial coefficients) and, per node, bounds
on ``|Q'|`` and ``|Q''|`` of the interpolant over two intervals either side (for
the bound on the next Newton correction). Above the table (a load 10 times the
bearing's) the film thickness is frozen: ``Q = K (delta + h_top)^n``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..bearing import BearingGeometry, OperatingCondition
from ..exceptions import InvalidParameterError
from ._hertz import E_PRIME, Contact, contacts

__all__ = ["FilmLaw", "central_film_thickness", "entrainment_speed", "film_law"]

_TAPER_FROM = 1e-5  # the taper runs from 1e-5 ... (times the bearing's load)
_TAPER_TO = 1e-3  # ... to 1e-3 W, where the film law takes over unchanged
_TOP = 10.0  # the table reaches a load of 10 W
_NODES_PER_FILM = 10.0  # nodes per film thickness at the load W (resolution of the onset)
_MAX_SPACING = 20e-9  # m
_MAX_NODES = 1 << 17
_WINDOW = 2  # the per-node bounds cover _WINDOW intervals either side: |step| <= 1 spacing


def entrainment_speed(bearing: BearingGeometry, condition: OperatingCondition) -> float:
    """Mean rolling speed of the surfaces through each contact [m/s].

    In pure rolling both contacts have ``u = |w_i - w_o| (1 - r^2) D / 4``.

    Examples
    --------
    >>> from cmtool import OperatingCondition, example_bearing
    >>> c = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    >>> print(f"{entrainment_speed(example_bearing(), c):.3f} m/s")
    1.279 m/s
    """
    r = bearing.diameter_ratio
    omega = 2.0 * math.pi * abs(condition.inner_race_hz - condition.outer_race_hz)
    return omega * (1.0 - r * r) * bearing.pitch_diameter / 4.0


def central_film_thickness(contact: Contact, load: ArrayLike, speed: float, viscosity: float,
                           pressure_viscosity: float) -> NDArray[np.float64]:
    """Central EHL film thickness of one contact [m].

    Line contacts: Pan & Hamrock (1989), ``H = 2.922 W'^-0.166 U^0.692 G^0.470``;
    point contacts: Hamrock & Dowson (1977),
    ``H = 2.69 U^0.67 G^0.53 W^-0.067 (1 - 0.61 exp(-0.73 k))``; ``H = h / R_x``,
    ``U = eta u / (E' R_x)``, ``G = alpha E'``, ``W' = Q / (l E' R_x)``,
    ``W = Q / (E' R_x^2)``.
    """
    q = np.asarray(load, dtype=np.float64)
    rx = contact.rx
    u = viscosity * speed / (E_PRIME * rx)
    g = pressure_viscosity * E_PRIME
    if contact.line:
        assert contact.length is not None
        w = q / (contact.length * E_PRIME * rx)
        return rx * 2.922 * w**-0.166 * u**0.692 * g**0.470
    w = q / (E_PRIME * rx * rx)
    shape = 1.0 - 0.61 * math.exp(-0.73 * contact.ellipticity)
    return rx * 2.69 * u**0.67 * g**0.53 * w**-0.067 * shape


@dataclass(frozen=True, slots=True, eq=False)
class FilmLaw:
    """The tabulated law ``Q(delta)`` of one element (see the module docstring).

    ``table[i] = (Q, dQ/d delta, max |Q'|, max |Q''|)`` at ``delta_lo + i step``;
    the last two over the interpolant within ``window`` nodes.
    """

    delta_lo: float  # m: Q = 0 below
    step: float  # m
    table: NDArray[np.float64]  # (n_nodes, 4)
    stiffness: float  # K [N/m^n], for the extrapolation above the table
    exponent: float
    top_film: float  # h at the top of the table [m]
    film_at_load: float  # h(W), both contacts [m]
    film_exponent: float  # a
    window: int = _WINDOW

    @property
    def coefficients(self) -> NDArray[np.float64]:
        """Per interval ``(c0, c1, c2, c3, d1, d2, d3, max |Q'|, max |Q''|)``.

        On interval ``i`` at ``t`` in [0, 1): ``Q = c0 + t (c1 + t (c2 + t c3))``
        and ``dQ/d delta = d1 + t (d2 + t d3)`` (the cubic Hermite interpolant);
        the bounds are node ``i``'s.
        """
        y, m, h = self.table[:, 0], self.table[:, 1], self.step
        y0, y1, m0, m1 = y[:-1], y[1:], m[:-1], m[1:]
        c1 = h * m0
        c2 = 3.0 * (y1 - y0) - h * (2.0 * m0 + m1)
        c3 = 2.0 * (y0 - y1) + h * (m0 + m1)
        out = np.column_stack([y0, c1, c2, c3, c1 / h, 2.0 * c2 / h, 3.0 * c3 / h,
                               self.table[:-1, 2], self.table[:-1, 3]])
        out.setflags(write=False)
        return out

    @property
    def delta_hi(self) -> float:
        """Last node of the table [m]."""
        return self.delta_lo + (self.table.shape[0] - 1) * self.step

    def evaluate(self, delta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return ``(Q, dQ/d delta)`` at ``delta`` [m], as the kernel does."""
        d = np.asarray(delta, dtype=np.float64)
        q = np.zeros(d.shape)
        dq = np.zeros(d.shape)
        x = (d - self.delta_lo) / self.step
        n_nodes = self.table.shape[0]
        inside = (x >= 0.0) & (x < n_nodes - 1)
        i = np.floor(x[inside]).astype(np.int64)
        t = x[inside] - i
        y0, m0 = self.table[i, 0], self.table[i, 1]
        y1, m1 = self.table[i + 1, 0], self.table[i + 1, 1]
        q[inside], dq[inside] = hermite(t, y0, m0, y1, m1, self.step)
        above = x >= n_nodes - 1
        base = d[above] + self.top_film
        q[above] = self.stiffness * base**self.exponent
        dq[above] = self.exponent * q[above] / base
        return q, dq


def hermite(t: ArrayLike, y0: ArrayLike, m0: ArrayLike, y1: ArrayLike, m1: ArrayLike,
            h: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Cubic Hermite value and slope at ``t`` in [0, 1] of an interval of length ``h``."""
    t = np.asarray(t, dtype=np.float64)
    t2 = t * t
    value = ((2.0 * t - 3.0) * t2 + 1.0) * y0 + ((t - 2.0) * t + 1.0) * t * h * m0 \
        + (3.0 - 2.0 * t) * t2 * y1 + (t - 1.0) * t2 * h * m1
    slope = 6.0 * (t2 - t) * (y0 - y1) / h + ((3.0 * t - 4.0) * t + 1.0) * m0 \
        + (3.0 * t - 2.0) * t * m1
    return value, slope


def _solve_load(delta: NDArray[np.float64], k: float, n: float, h1: float, a: float
                ) -> NDArray[np.float64]:
    """Solve ``(Q/K)^(1/n) - h1 Q^-a = delta`` for Q > 0 (Newton on log Q, bracketed)."""
    # both terms increase with y = log Q: bracket, then safeguarded Newton
    lo = np.full(delta.shape, math.log(1e-30))
    hi = np.full(delta.shape, math.log(1e12))
    with np.errstate(divide="ignore"):
        y = np.clip(np.where(delta > 0.0, np.log(k * np.maximum(delta, 0.0) ** n),
                             -np.log(np.maximum(-delta, 0.0) / h1) / a), lo, hi)
    for _ in range(200):
        q = np.exp(y)
        dh = (q / k) ** (1.0 / n)
        film = h1 * q**-a
        f = dh - film - delta
        lo = np.where(f < 0.0, y, lo)
        hi = np.where(f > 0.0, y, hi)
        y_new = y - f / (dh / n + a * film)
        outside = (y_new <= lo) | (y_new >= hi)
        y_new = np.where(outside, 0.5 * (lo + hi), y_new)
        if np.max(np.abs(y_new - y)) < 1e-14:
            y = y_new
            break
        y = y_new
    return np.exp(y)


def _smootherstep(t: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """``S = 6t^5 - 15t^4 + 10t^3`` on [0, 1] (0 below, 1 above) and its derivatives."""
    t = np.clip(t, 0.0, 1.0)
    s = t**3 * (10.0 + t * (-15.0 + 6.0 * t))
    s1 = 30.0 * t * t * (1.0 - t) ** 2
    s2 = 60.0 * t * (1.0 - t) * (1.0 - 2.0 * t)
    return s, s1, s2


@functools.lru_cache(maxsize=32)  # simulations of one operating point share their law
def film_law(bearing: BearingGeometry, condition: OperatingCondition, stiffness: float,
             exponent: float, viscosity: float, pressure_viscosity: float) -> FilmLaw | None:
    """Tabulate the element law for ``condition``; None when the races do not roll.

    Also None without a film: a pressure-viscosity coefficient of 0 gives a film of
    zero thickness at every load, the Hertz law alone (its limit as the
    coefficient goes to 0).

    Parameters
    ----------
    bearing, condition : the bearing and its speeds and load (``radial_load`` > 0).
    stiffness, exponent : Hertz's K [N/m^n] and n of one element (both contacts).
    viscosity : dynamic viscosity of the lubricant at the inlet [Pa s].
    pressure_viscosity : its pressure-viscosity coefficient [1/Pa].
    """
    speed = entrainment_speed(bearing, condition)
    if speed <= 0.0:
        return None
    load = condition.radial_load
    inner, outer = contacts(bearing)
    h1 = float(sum(central_film_thickness(c, 1.0, speed, viscosity, pressure_viscosity)
                   for c in (inner, outer)))  # both contacts at Q = 1 N
    if h1 == 0.0:  # the node spacing below divided by the film: a ZeroDivisionError
        return None
    if not math.isfinite(h1):  # a NaN node count: "cannot convert float NaN to integer"
        raise InvalidParameterError(
            f"The lubricant film of lubricant_viscosity = {viscosity:g} Pa s and "
            f"pressure_viscosity = {pressure_viscosity:g} 1/Pa has no finite thickness; "
            "give the oil's values in Pa s and 1/Pa.")
    a = 0.166 if inner.line else 0.067
    k, n = stiffness, exponent

    def approach(q: float) -> float:
        return (q / k) ** (1.0 / n) - h1 * q**-a

    film_w = h1 * load**-a
    lo, d1, hi = approach(_TAPER_FROM * load), approach(_TAPER_TO * load), approach(_TOP * load)
    spacing = min(_MAX_SPACING, film_w / _NODES_PER_FILM, (d1 - lo) / 20.0)
    n_nodes = min(_MAX_NODES, int(math.ceil((hi - lo) / spacing)) + 1)
    spacing = (hi - lo) / (n_nodes - 1)
    delta = lo + spacing * np.arange(n_nodes)
    q = _solve_load(delta, k, n, h1, a)
    dh = (q / k) ** (1.0 / n)
    film = h1 * q**-a
    denom = dh / n + a * film
    q1 = q / denom
    s, s1, _ = _smootherstep((delta - lo) / (d1 - lo))
    value = q * s
    slope = q1 * s + q * s1 / (d1 - lo)
    m1, m2 = _interpolant_bounds(value, slope, spacing, _WINDOW)
    table = np.column_stack([value, slope, m1, m2])
    table.setflags(write=False)
    return FilmLaw(delta_lo=lo, step=spacing, table=table, stiffness=k, exponent=n,
                   top_film=float(film[-1]), film_at_load=film_w, film_exponent=a)


def _interpolant_bounds(y: NDArray[np.float64], m: NDArray[np.float64], h: float,
                        window: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Max ``|Q'|`` and ``|Q''|`` of the cubic Hermite interpolant near each node.

    Per interval the second derivative is linear (extremes at the ends) and the
    first a quadratic (ends and vertex); node ``i`` gets the maxima over the
    intervals ``i - window .. i + window - 1``.
    """
    dy = (y[1:] - y[:-1]) / h
    m0, m1 = m[:-1], m[1:]
    c_start = (6.0 * dy - 4.0 * m0 - 2.0 * m1) / h  # Q'' at the start of each interval
    c_end = (-6.0 * dy + 2.0 * m0 + 4.0 * m1) / h
    second = np.maximum(np.abs(c_start), np.abs(c_end))
    first = np.maximum(np.abs(m0), np.abs(m1))
    # vertex of the quadratic Q'(t): Q''(t) = 0 at t* = c_start / (c_start - c_end)
    with np.errstate(divide="ignore", invalid="ignore"):
        tv = c_start / (c_start - c_end)
    inside = (tv > 0.0) & (tv < 1.0)
    tvi = tv[inside]
    _, vertex = hermite(tvi, y[:-1][inside], m0[inside], y[1:][inside], m1[inside], h)
    first[inside] = np.maximum(first[inside], np.abs(vertex))
    n_int = second.size
    pad2 = np.concatenate([np.full(window, second[0]), second, np.full(window, second[-1])])
    pad1 = np.concatenate([np.full(window, first[0]), first, np.full(window, first[-1])])
    n_nodes = n_int + 1
    out1 = np.zeros(n_nodes)
    out2 = np.zeros(n_nodes)
    for shift in range(2 * window):  # node i covers intervals i - window .. i + window - 1
        out1 = np.maximum(out1, pad1[shift: shift + n_nodes])
        out2 = np.maximum(out2, pad2[shift: shift + n_nodes])
    return out1, out2

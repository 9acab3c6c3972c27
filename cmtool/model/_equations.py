"""The bearing's equations of motion in plain numpy: the readable reference.

Degrees of freedom ``q = [x_i, y_i, x_o, y_o, x_c, y_c]``: inner race, outer
race (both rigid rings) and the two casing coordinates of the transfer path.
The compiled kernel (``_kernel.py``) implements the same equations; the tests
compare the two.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..bearing import BearingGeometry, OperatingCondition
from ._defects import KIND_INNER, KIND_OUTER, LocalizedDefect, pack_defects
from ._film import FilmLaw, film_law
from ._parameters import ModelParameters
from ._slip import slip_process
from ._waviness import Waviness

__all__ = ["BearingSystem", "build_system", "slip_process", "with_waviness"]

N_DOF = 6  # inner x, y; outer x, y; casing x, y
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, slots=True, eq=False)
class BearingSystem:
    """Everything the equations need, in SI units, precomputed once.

    Built by :func:`build_system`; private to the model package.
    """

    n_elements: int
    stiffness: float  # K [N/m^n]
    exponent: float  # n
    half_clearance: float  # C_r / 2 [m]
    mass: NDArray[np.float64]  # (6,) kg; the casing rows are 1 (per unit mass)
    damping: NDArray[np.float64]  # (6, 6) N s/m, casing rows one-way coupled
    support_stiffness: float  # k_s [N/m]
    load: NDArray[np.float64]  # (2,) N, on the inner race
    unbalance_inner: float
    unbalance_outer: float
    omega_inner: float  # rad/s, signed
    omega_outer: float
    omega_cage: float
    omega_spin: float  # element spin relative to the cage, rad/s
    cage_angle0: float
    slip_h: float
    slip_eps: NDArray[np.float64]
    slip_int: NDArray[np.float64]
    transfer: bool
    transfer_k: float  # omega_n^2 [1/s^2]
    transfer_c: float  # 2 zeta omega_n [1/s]
    defect_ints: NDArray[np.int64]
    defect_vals: NDArray[np.float64]
    film: FilmLaw | None = None  # EHL film in series (None: the Hertz law alone)
    contact_damping: float = 0.0  # Hunt-Crossley alpha [s/m]: Q (1 + alpha d(delta)/dt)
    waviness: Waviness | None = None

    # -- kinematics ------------------------------------------------------------
    def slip_integral(self, t: float) -> float:
        """Integral of the speed jitter from 0 to ``t`` (exact for linear pieces).

        Before t = 0 (the run-in) the jitter is held at its value at t = 0.
        """
        if t < 0.0:
            return float(self.slip_eps[0]) * t
        h = self.slip_h
        k = int(t / h)
        tau = t - k * h
        e0, e1 = self.slip_eps[k], self.slip_eps[k + 1]
        return self.slip_int[k] + e0 * tau + (e1 - e0) * tau * tau / (2.0 * h)

    def slip_rate(self, t: float) -> float:
        """Return the speed jitter ``eps(t)`` (linear between the grid points; held before 0)."""
        if t < 0.0:
            return float(self.slip_eps[0])
        h = self.slip_h
        k = int(t / h)
        tau = t - k * h
        return self.slip_eps[k] + (self.slip_eps[k + 1] - self.slip_eps[k]) * tau / h

    def cage_speed(self, t: float) -> float:
        """``d theta_0 / dt = omega_o + (omega_c - omega_o)(1 + eps(t))`` [rad/s]."""
        return self.omega_outer + (self.omega_cage - self.omega_outer) * (1.0 + self.slip_rate(t))

    def cage_angle(self, t: float) -> float:
        """Angle of element 0 [rad]: ``theta_o + (omega_c - omega_o)(t + S(t))``."""
        s = self.slip_integral(t)
        return (self.cage_angle0 + self.omega_outer * t
                + (self.omega_cage - self.omega_outer) * (t + s))

    def element_angles(self, t: float) -> NDArray[np.float64]:
        """Angles theta_j of all elements [rad], eq. (5)."""
        z = self.n_elements
        return self.cage_angle(t) + TWO_PI * np.arange(z) / z

    def gaps(self, t: float) -> NDArray[np.float64]:
        """Gap of each element before contact: ``C_r/2 + H_d - r_i - r_o`` [m]."""
        return self.gaps_and_rates(t)[0]

    def gaps_and_rates(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Gaps [m] and their time derivatives [m/s].

        ``H_d`` is the defects' drop, ``r_i``, ``r_o`` the heights of the raceway
        profiles (waviness) under each element.
        """
        z = self.n_elements
        theta = self.element_angles(t)
        cage_speed = self.cage_speed(t)
        g = np.full(z, self.half_clearance)
        rate = np.zeros(z)
        for (kind, element), (width, drop, pos) in zip(self.defect_ints, self.defect_vals,
                                                       strict=True):
            if kind == KIND_INNER or kind == KIND_OUTER:
                omega = self.omega_inner if kind == KIND_INNER else self.omega_outer
                s = np.mod(theta - (omega * t + pos), TWO_PI)
                inside = s <= width
                g[inside] += drop * np.sin(np.pi * s[inside] / width)
                rate[inside] += drop * np.pi / width * np.cos(np.pi * s[inside] / width) \
                    * (cage_speed - omega)
            else:
                spin_rate = self.omega_spin * (1.0 + self.slip_rate(t))
                spin = self.omega_spin * (t + self.slip_integral(t)) + pos
                for offset in (0.0, math.pi):  # outer race contact, inner race contact
                    s = (spin - offset) % TWO_PI
                    if s <= width:
                        g[element] += drop * math.sin(math.pi * s / width)
                        rate[element] += drop * math.pi / width \
                            * math.cos(math.pi * s / width) * spin_rate
        if self.waviness is not None:
            for race, omega in ((0, self.omega_inner), (1, self.omega_outer)):
                r, slope = self.waviness.evaluate(race, theta - omega * t)
                g -= r
                rate -= slope * (cage_speed - omega)
        return g, rate

    # -- forces ----------------------------------------------------------------
    def law(self, delta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Element load and its slope against the deflection: film law or Hertz."""
        if self.film is not None:
            return self.film.evaluate(delta)
        d = np.maximum(delta, 0.0)
        load = self.stiffness * d**self.exponent
        slope = self.exponent * self.stiffness * d ** (self.exponent - 1.0)
        slope[delta <= 0.0] = 0.0
        return load, slope

    def contact(self, q: NDArray[np.float64], t: float,
                v: NDArray[np.float64] | None = None
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                           NDArray[np.float64]]:
        """Return ``(F, force, K_t, C_t)``: element forces and the force on the outer race.

        ``K_t`` and ``C_t`` are its 2x2 tangents against the relative displacement
        and velocity of the races.

        ``delta_j = (x_i - x_o) cos theta_j + (y_i - y_o) sin theta_j - g_j``;
        ``F_j = Q(delta_j) (1 + alpha d(delta_j)/dt)``, at least 0 (Hunt-Crossley
        damping, which vanishes with the load); the outer race receives
        ``+sum F_j e_j`` and the inner race ``-sum F_j e_j`` (model-notes item 1).
        ``v`` (default: at rest) gives the race velocities.
        """
        theta = self.element_angles(t)
        c, s = np.cos(theta), np.sin(theta)
        gap, gap_rate = self.gaps_and_rates(t)
        ux, uy = q[0] - q[2], q[1] - q[3]
        delta = ux * c + uy * s - gap
        load, slope = self.law(delta)
        ks = slope
        aq = np.zeros(1)
        force_j = load
        if self.contact_damping > 0.0:
            vx, vy = (0.0, 0.0) if v is None else (v[0] - v[2], v[1] - v[3])
            omega = self.cage_speed(t)
            rate = vx * c + vy * s + omega * (-ux * s + uy * c) - gap_rate
            alpha = self.contact_damping
            force_j = load * (1.0 + alpha * rate)
            on = force_j > 0.0
            force_j = np.where(on, force_j, 0.0)
            ks = np.where(on, slope * (1.0 + alpha * rate), 0.0)
            aq = np.where(on, alpha * load, 0.0)  # dF/d(rate)
        # the rotation of e_j (d rate / d u = omega e_perp, a term omega dt smaller than
        # the velocity's) is left out of the tangent; next_correction_bound counts it
        force = np.array([np.sum(force_j * c), np.sum(force_j * s)])
        kt = np.array([[np.sum(ks * c * c), np.sum(ks * c * s)],
                       [np.sum(ks * c * s), np.sum(ks * s * s)]])
        ct = np.array([[np.sum(aq * c * c), np.sum(aq * c * s)],
                       [np.sum(aq * c * s), np.sum(aq * s * s)]])
        return force_j, force, kt, ct

    def next_correction_bound(self, t: float, q: NDArray[np.float64], dq: NDArray[np.float64],
                              c0: float, c1: float, v: NDArray[np.float64] | None = None
                              ) -> float:
        """Bound the Newton correction that follows ``q -> q + dq`` [m] (or inf).

        ``v`` is the velocity at ``q`` (needed with contact damping); the velocity
        then changes by ``c1 dq``. The residual after the update is the contact
        law's linearisation error. For element j with ``Delta = dw . e_j`` and
        ``Delta_p = dw . e_perp`` (``dw`` the relative update) it is at most
        ``M2 Delta^2 |1 + alpha r| / 2 + alpha M1 |Delta| (c1 |Delta| + |omega| |dw|)``
        with ``M1``, ``M2`` bounds of ``|Q'|``, ``|Q''|`` over the step: for the
        Hertz law ``n K (3 delta / 2)^(n-1)`` and ``n (n-1) K 2^(2-n) delta^(n-2)``
        while ``|Delta| <= delta / 2`` (``Q''`` falls with the deflection for
        ``n < 2``, by at most ``2^(2-n)``); for the film law the table's bounds,
        while ``|Delta|`` is within one node spacing. The tangent leaves out the
        rotation of ``e_j`` in the rate, so ``alpha (Q + M1 |Delta|) |omega| |dw|`` is
        added. The residual is ``-s`` on the inner and ``+s`` on the outer race, and
        the Newton matrix is at least ``min(A, B)`` times the identity
        (``A = c0 m_i + c1 c_i``, ``B = c0 m_o + c1 c_o + k_s``; the contact tangent
        is positive semidefinite), so the next bearing correction is at most
        ``sqrt(2) sum |rem_j| / min(A, B)``; the one-way casing's is smaller. An
        element that might change contact or leave the bound's range gives inf.
        """
        theta = self.element_angles(t)
        c, s = np.cos(theta), np.sin(theta)
        gap, gap_rate = self.gaps_and_rates(t)
        ux, uy = q[0] - q[2], q[1] - q[3]
        delta = ux * c + uy * s - gap
        wx, wy = dq[0] - dq[2], dq[1] - dq[3]
        move = wx * c + wy * s
        w_norm = math.hypot(wx, wy)
        if self.film is not None:
            film = self.film
            x = (delta - film.delta_lo) / film.step
            loaded = x >= 0.0
            if np.any(~loaded & (delta + w_norm >= film.delta_lo)) or \
                    np.any(loaded & (x + np.abs(move) / film.step >= film.table.shape[0] - 1)):
                return math.inf
            if np.any(loaded & (np.abs(move) > (film.window - 1) * film.step)):
                return math.inf
            i = np.floor(x[loaded]).astype(np.int64)
            m1, m2 = film.table[i, 2], film.table[i, 3]
        else:
            loaded = delta > 0.0
            if np.any(~loaded & (w_norm >= -delta)) or np.any(
                    loaded & (np.abs(move) > 0.5 * delta)):
                return math.inf
            n, k = self.exponent, self.stiffness
            dl = delta[loaded]
            m1 = n * k * (1.5 * dl) ** (n - 1.0)
            m2 = n * (n - 1.0) * k * 2.0 ** (2.0 - n) * dl ** (n - 2.0)
        mv = np.abs(move[loaded])
        factor = np.ones(mv.shape)
        extra = np.zeros(mv.shape)
        alpha = self.contact_damping
        if alpha > 0.0:
            vx, vy = (0.0, 0.0) if v is None else (v[0] - v[2], v[1] - v[3])
            omega = self.cage_speed(t)
            rate = (vx * c + vy * s + omega * (-ux * s + uy * c) - gap_rate)[loaded]
            change = alpha * (c1 * mv + abs(omega) * w_norm)
            if np.any(1.0 + alpha * rate <= 2.0 * change):
                return math.inf  # the force might reach its clip at zero
            factor = np.abs(1.0 + alpha * rate)
            load, _ = self.law(delta[loaded])
            extra = alpha * c1 * m1 * mv * mv + alpha * (load + m1 * mv) * abs(omega) * w_norm
        rem = float(np.sum(0.5 * m2 * mv * mv * factor + extra))
        m, d = self.mass, np.diag(self.damping)
        a = c0 * m[0] + c1 * d[0]
        b = c0 * m[2] + c1 * d[2] + self.support_stiffness
        return math.sqrt(2.0) * rem / min(a, b)

    def external(self, t: float) -> NDArray[np.float64]:
        """Load and unbalance forces on all six coordinates at time ``t`` [N]."""
        f = np.zeros(N_DOF)
        wi, wo = self.omega_inner * t, self.omega_outer * t
        f[0] = self.load[0] + self.unbalance_inner * math.cos(wi)
        f[1] = self.load[1] + self.unbalance_inner * math.sin(wi)
        f[2] = self.unbalance_outer * math.cos(wo)
        f[3] = self.unbalance_outer * math.sin(wo)
        return f

    def force(self, t: float, q: NDArray[np.float64], v: NDArray[np.float64]
              ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Resultant of all forces but the damping matrix, and its tangents.

        The equation of motion is ``M a + C v = f(t, q, v)``; returns
        ``(f, -df/dq, -df/dv)``.
        """
        _, fc, kc, cc = self.contact(q, t, v)
        f = self.external(t)
        f[0:2] -= fc
        f[2:4] += fc - self.support_stiffness * q[2:4]
        k = np.zeros((N_DOF, N_DOF))
        k[0:2, 0:2] = kc
        k[0:2, 2:4] = -kc
        k[2:4, 0:2] = -kc
        k[2:4, 2:4] = kc + self.support_stiffness * np.eye(2)
        c = np.zeros((N_DOF, N_DOF))
        c[0:2, 0:2] = c[2:4, 2:4] = cc
        c[0:2, 2:4] = c[2:4, 0:2] = -cc
        if self.transfer:  # casing: xc'' + c (vc - vo) + k (xc - xo) = 0, one way
            f[4:6] = -self.transfer_k * (q[4:6] - q[2:4])
            k[4:6, 4:6] = self.transfer_k * np.eye(2)
            k[4:6, 2:4] = -self.transfer_k * np.eye(2)
        return f, k, c


def build_system(bearing: BearingGeometry, condition: OperatingCondition,
                 defects: tuple[LocalizedDefect, ...], params: ModelParameters,
                 slip: tuple[float, NDArray[np.float64], NDArray[np.float64]]
                 ) -> BearingSystem:
    """Collect the constants of the equations of motion."""
    r = bearing.diameter_ratio
    fi, fo = condition.inner_race_hz, condition.outer_race_hz
    fc = 0.5 * (fi * (1.0 - r) + fo * (1.0 + r))
    f_spin = bearing.pitch_diameter / (2.0 * bearing.element_diameter) * (1.0 - r * r) \
        * (fi - fo)
    c = params.damping
    c_out = c + params.outer_support_damping
    mass = np.array([params.inner_race_mass] * 2 + [params.outer_race_mass] * 2 + [1.0, 1.0])
    wn = TWO_PI * params.transfer_frequency
    tk, tc = wn * wn, 2.0 * params.transfer_damping * wn
    damping = np.diag([c, c, c_out, c_out, tc, tc])
    if params.transfer_path:
        damping[4, 2] = damping[5, 3] = -tc
    else:
        damping[4, 4] = damping[5, 5] = 0.0
    w = condition.radial_load
    ints, vals = pack_defects(defects, bearing)
    stiffness = params.stiffness_for(bearing)
    exponent = params.exponent_for(bearing)
    film = None
    if params.lubricant_viscosity is not None and w > 0.0:
        film = film_law(bearing, condition, stiffness, exponent, params.lubricant_viscosity,
                        params.pressure_viscosity)
    return BearingSystem(
        n_elements=bearing.n_elements,
        stiffness=stiffness,
        exponent=exponent,
        half_clearance=0.5 * bearing.radial_clearance,
        mass=mass,
        damping=damping,
        support_stiffness=params.outer_support_stiffness,
        load=np.array([w * math.cos(params.load_angle), w * math.sin(params.load_angle)]),
        unbalance_inner=params.unbalance_inner,
        unbalance_outer=params.unbalance_outer,
        omega_inner=TWO_PI * fi,
        omega_outer=TWO_PI * fo,
        omega_cage=TWO_PI * fc,
        omega_spin=TWO_PI * f_spin,
        cage_angle0=params.cage_angle,
        slip_h=slip[0],
        slip_eps=slip[1],
        slip_int=slip[2],
        transfer=params.transfer_path,
        transfer_k=tk if params.transfer_path else 0.0,
        transfer_c=tc if params.transfer_path else 0.0,
        defect_ints=ints,
        defect_vals=vals,
        film=film,
        contact_damping=params.contact_damping,
    )


def with_waviness(system: BearingSystem, waviness: Waviness | None) -> BearingSystem:
    """Return ``system`` with the raceway profiles ``waviness``."""
    return dataclasses.replace(system, waviness=waviness)

"""The bearing's equations of motion in plain numpy: the readable reference.

Degrees of freedom ``q = [x_i, y_i, x_o, y_o, x_c, y_c]``: inner race, outer
race (both rigid rings) and the two casing coordinates of the transfer path.
The compiled kernel (``_kernel.py``) implements the same equations; the tests
compare the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..bearing import BearingGeometry, OperatingCondition
from ._defects import KIND_INNER, KIND_OUTER, LocalizedDefect, pack_defects
from ._parameters import ModelParameters

__all__ = ["BearingSystem", "build_system", "slip_process"]

N_DOF = 6  # inner x, y; outer x, y; casing x, y
TWO_PI = 2.0 * math.pi


def slip_process(duration: float, params: ModelParameters, rng: np.random.Generator
                 ) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(h, eps, s)``: the cage-speed jitter on a grid of spacing ``h``.

    ``eps`` is an Ornstein-Uhlenbeck process (standard deviation ``params.slip``,
    correlation time ``params.slip_correlation_time``) sampled every ``h``
    seconds and linear in between; ``s[k]`` is its integral from 0 to ``k h``.
    With ``slip = 0`` both are zero.
    """
    tau = params.slip_correlation_time
    h = min(tau / 8.0, 1e-3)
    n = int(math.ceil(duration / h)) + 3
    if params.slip == 0.0:
        return h, np.zeros(n), np.zeros(n)
    rho = math.exp(-h / tau)
    shocks = rng.standard_normal(n)
    eps = np.empty(n)
    eps[0] = params.slip * shocks[0]
    scale = params.slip * math.sqrt(1.0 - rho * rho)
    for k in range(1, n):  # n is a few thousand per simulated second
        eps[k] = rho * eps[k - 1] + scale * shocks[k]
    s = np.zeros(n)
    s[1:] = np.cumsum(0.5 * h * (eps[1:] + eps[:-1]))
    return h, eps, s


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

    # -- kinematics ------------------------------------------------------------
    def slip_integral(self, t: float) -> float:
        """Integral of the speed jitter from 0 to ``t`` (exact for linear pieces)."""
        h = self.slip_h
        k = int(t / h)
        tau = t - k * h
        e0, e1 = self.slip_eps[k], self.slip_eps[k + 1]
        return self.slip_int[k] + e0 * tau + (e1 - e0) * tau * tau / (2.0 * h)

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
        """Gap of each element before contact: ``C_r/2 + H_d`` [m]."""
        z = self.n_elements
        theta = self.element_angles(t)
        g = np.full(z, self.half_clearance)
        for (kind, element), (width, drop, pos) in zip(self.defect_ints, self.defect_vals,
                                                       strict=True):
            if kind == KIND_INNER or kind == KIND_OUTER:
                omega = self.omega_inner if kind == KIND_INNER else self.omega_outer
                s = np.mod(theta - (omega * t + pos), TWO_PI)
                inside = s <= width
                g[inside] += drop * np.sin(np.pi * s[inside] / width)
            else:
                spin = self.omega_spin * (t + self.slip_integral(t)) + pos
                for offset in (0.0, math.pi):  # outer race contact, inner race contact
                    s = (spin - offset) % TWO_PI
                    if s <= width:
                        g[element] += drop * math.sin(math.pi * s / width)
        return g

    # -- forces ----------------------------------------------------------------
    def contact(self, q: NDArray[np.float64], t: float
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Return ``(Q, F, Kc)``: element loads, force on the outer race, 2x2 tangent.

        ``delta_j = (x_i - x_o) cos theta_j + (y_i - y_o) sin theta_j - g_j``;
        ``Q_j = K max(delta_j, 0)^n``; the outer race receives ``+sum Q_j e_j``
        and the inner race ``-sum Q_j e_j`` (model-notes item 1).
        """
        theta = self.element_angles(t)
        c, s = np.cos(theta), np.sin(theta)
        delta = (q[0] - q[2]) * c + (q[1] - q[3]) * s - self.gaps(t)
        d = np.maximum(delta, 0.0)
        load = self.stiffness * d**self.exponent
        slope = self.exponent * self.stiffness * d ** (self.exponent - 1.0)
        slope[delta <= 0.0] = 0.0
        force = np.array([np.sum(load * c), np.sum(load * s)])
        kc = np.array([[np.sum(slope * c * c), np.sum(slope * c * s)],
                       [np.sum(slope * c * s), np.sum(slope * s * s)]])
        return load, force, kc

    def next_correction_bound(self, t: float, q: NDArray[np.float64], dq: NDArray[np.float64],
                              c0: float, c1: float) -> float:
        """Bound the Newton correction that follows ``q -> q + dq`` [m] (or inf).

        The residual after the update is the contact law's linearisation error;
        for each element loaded before and after, with ``|Delta_j| <= delta_j / 2``,
        it is at most ``n (n-1) K 2^(2-n) delta_j^(n-2) Delta_j^2 / 2`` (Taylor;
        ``Q''`` falls with the deflection for ``n < 2``). The residual is ``-s`` on the
        inner and ``+s`` on the outer race, and the Newton matrix is at least
        ``min(A, B)`` times the identity (``A = c0 m_i + c1 c_i``,
        ``B = c0 m_o + c1 c_o + k_s``; the contact tangent is positive semidefinite),
        so the next bearing correction is at most ``sqrt(2) sum |rem_j| / min(A, B)``;
        the one-way casing's is smaller. A loaded element that moves by more than
        half its deflection, or a free one whose gap ``|w|`` could close, gives inf.
        """
        theta = self.element_angles(t)
        c, s = np.cos(theta), np.sin(theta)
        delta = (q[0] - q[2]) * c + (q[1] - q[3]) * s - self.gaps(t)
        move = (dq[0] - dq[2]) * c + (dq[1] - dq[3]) * s
        loaded = delta > 0.0
        w2 = (dq[0] - dq[2]) ** 2 + (dq[1] - dq[3]) ** 2
        if np.any(~loaded & (w2 >= delta * delta)) or np.any(
                loaded & (np.abs(move) > 0.5 * delta)):
            return math.inf
        n = self.exponent
        rem = 0.5 * n * (n - 1.0) * 2.0 ** (2.0 - n) * self.stiffness * np.sum(
            delta[loaded] ** (n - 2.0) * move[loaded] ** 2)
        m, d = self.mass, np.diag(self.damping)
        a = c0 * m[0] + c1 * d[0]
        b = c0 * m[2] + c1 * d[2] + self.support_stiffness
        return math.sqrt(2.0) * float(rem) / min(a, b)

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
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Resultant of all forces but the damping matrix, and the tangent stiffness.

        The equation of motion is ``M a + C v = f(t, q)``; returns ``(f, -df/dq)``.
        """
        _, fc, kc = self.contact(q, t)
        f = self.external(t)
        f[0:2] -= fc
        f[2:4] += fc - self.support_stiffness * q[2:4]
        k = np.zeros((N_DOF, N_DOF))
        k[0:2, 0:2] = kc
        k[0:2, 2:4] = -kc
        k[2:4, 0:2] = -kc
        k[2:4, 2:4] = kc + self.support_stiffness * np.eye(2)
        if self.transfer:  # casing: xc'' + c (vc - vo) + k (xc - xo) = 0, one way
            f[4:6] = -self.transfer_k * (q[4:6] - q[2:4])
            k[4:6, 4:6] = self.transfer_k * np.eye(2)
            k[4:6, 2:4] = -self.transfer_k * np.eye(2)
        return f, k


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
    return BearingSystem(
        n_elements=bearing.n_elements,
        stiffness=params.stiffness_for(bearing),
        exponent=params.exponent_for(bearing),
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
    )

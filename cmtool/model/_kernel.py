"""The compiled Newmark-Newton kernel of the bearing model (numba).

Same equations as ``_equations.py`` and the same algorithm as ``_newmark.py``,
specialised: the contact law is inlined, element directions come from a
rotation by the step's cage angle (exact sine/cosine every 1024 steps), a race
defect touches at most one element (found directly, not by a loop over the
elements), ``delta^(1/9)`` comes from a series about its last value when that
is close, the Newton system is solved in closed form from its 2 x 2 block
structure, and Newton stops as soon as a bound on its next correction is within
the tolerance (:func:`_next_correction_bound`). The kernel has no Python
callbacks and releases the GIL, so simulations run in parallel threads.
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import cached_njit
from ._defects import KIND_ELEMENT, KIND_INNER

__all__ = ["N_KIN", "N_OUT", "N_PARAM", "N_STATE", "run_chunk"]

# Layout of the parameter vector ``p``.
(P_DT, P_K, P_N, P_G0, P_MI, P_MO, P_CI, P_CO, P_KS, P_WX, P_WY, P_UI, P_UO, P_OMI, P_OMO,
 P_OMC, P_OMS, P_TH0, P_SLIPH, P_TK, P_TC, P_TRANSFER, P_TOL, P_MAXIT, P_QMAX,
 P_SLIPK0) = range(26)
N_PARAM = 26
N_STATE = 18  # q, v, a of the six coordinates
N_OUT = 14  # q (4), v (4), a (4), casing acceleration (2)
OK, NO_CONVERGENCE, DIVERGED = 0, 1, 2
# Rows of ``kin``, the kinematics of each step at time-varying speeds (see run_chunk):
# cage angle (slip included) and speed, race angles and speeds, element spin angle
# relative to the cage (slip included) and its rate [rad, rad/s].
(K_CAGE, K_OMC, K_PHI_I, K_PHI_O, K_OMI, K_OMO, K_SPIN, K_OMS) = range(8)
N_KIN = 8

_TWO_PI = 2.0 * math.pi
_ROUNDOFF = 8.0 * np.finfo(np.float64).eps  # a Newton correction this small is round-off
# Reassociation, contraction and approximate functions, but NaN and Inf kept
# meaningful: the divergence check relies on them.
_FAST = {"contract", "reassoc", "arcp", "afn"}


@cached_njit(nogil=True)
def _report(info, iterations, worst, t, value, code):  # pragma: no cover - compiled
    """Fill ``info`` (see :func:`run_chunk`) and return ``code``."""
    info[0] = iterations
    info[1] = worst
    info[2] = t
    info[3] = value
    return code


@cached_njit(nogil=True, fastmath=_FAST)
def run_chunk(p, offset_cos, offset_sin, defect_ints, defect_vals, slip_eps, slip_int, kin,
              state, step0, n_steps, out, col0, info):  # pragma: no cover - compiled
    """Advance ``state`` by ``n_steps`` steps from step ``step0``; fill ``out``.

    ``slip_eps`` and ``slip_int`` hold the slip grid from grid point ``p[P_SLIPK0]``
    on (a window of it: see ``_slip.py``). ``kin`` is empty (shape (N_KIN, 0)) at
    constant speeds; at time-varying speeds it holds the kinematics of each step of
    the chunk (rows ``K_*``, column ``k`` for step ``step0 + k + 1``), which then
    replace the constant-speed angles (and the slip grid is not read).
    ``out`` (N_OUT, decim, columns) holds the full-rate output by phase: step ``k``
    of the chunk is full-rate column ``col = col0 + k``, stored at
    ``out[:, col % decim, col // decim]`` (the layout :func:`fir_decimate` reads);
    ``info`` (float64, 4) receives the Newton iterations, the worst iteration
    count, the time of a failure and the last correction. Returns OK, NO_CONVERGENCE or DIVERGED.
    """
    dt = p[P_DT]
    k_contact = p[P_K]
    expo = p[P_N]
    expo_m1 = expo - 1.0
    ball = expo == 1.5
    g0 = p[P_G0]
    mi, mo, ci, co, ks = p[P_MI], p[P_MO], p[P_CI], p[P_CO], p[P_KS]
    wx, wy, ui, uo = p[P_WX], p[P_WY], p[P_UI], p[P_UO]
    omi, omo, omc, oms, th0 = p[P_OMI], p[P_OMO], p[P_OMC], p[P_OMS], p[P_TH0]
    h = p[P_SLIPH]
    slip_k0 = int(p[P_SLIPK0])
    tk, tc = p[P_TK], p[P_TC]
    transfer = p[P_TRANSFER] != 0.0
    tol = p[P_TOL]
    max_iter = int(p[P_MAXIT])
    q_max = p[P_QMAX]
    z = offset_cos.shape[0]
    n_def = defect_ints.shape[0]
    c0 = 4.0 / (dt * dt)  # 1 / (beta dt^2)
    c1 = 2.0 / dt  # gamma / (beta dt)
    c2 = 4.0 / dt  # 1 / (beta dt)
    big_a = c0 * mi + c1 * ci
    big_b = c0 * mo + c1 * co + ks
    inv_ab = 1.0 / big_a + 1.0 / big_b
    inv_casing = 1.0 / (c0 + c1 * tc + tk)
    inv_a = 1.0 / big_a
    inv_b = 1.0 / big_b
    inv_h = 1.0 / h
    half_inv_h = 0.5 / h
    z_per_turn = z / _TWO_PI
    turn_per_z = _TWO_PI / z
    half_dt = 0.5 * dt
    half_dt2 = 0.5 * dt * dt
    cs = np.empty(z)
    sn = np.empty(z)
    gap = np.empty(z)
    # delta^(n-1) by a series about the previous iterate's value when it is close
    # (|r| < 1e-3: truncation error below 2e-17 relative), else exp/log. The
    # deflections, powers and inverse deflections of the last iterate also feed the
    # bound on the next Newton correction.
    d_prev = np.zeros(z)
    p_prev = np.zeros(z)
    inv_prev = np.zeros(z)
    loaded = np.zeros(z, dtype=np.int64)  # elements in contact at the last iterate
    curvature = np.zeros(z)  # their delta^(n-2)
    # the Newton matrix is >= min(A, B) I (the contact tangent is positive semidefinite)
    bound_scale = c0 * _remainder_factor(expo) * k_contact / min(big_a, big_b)
    m1 = expo_m1
    m2 = m1 * (m1 - 1.0) / 2.0
    m3 = m2 * (m1 - 2.0) / 3.0
    m4 = m3 * (m1 - 3.0) / 4.0
    q = np.empty(4)
    qn = np.empty(4)
    vn = np.empty(4)
    an = np.empty(4)
    acc = np.empty(4)
    vel = np.empty(4)
    for i in range(4):
        qn[i] = state[i]
        vn[i] = state[6 + i]
        an[i] = state[12 + i]
    zx, zy = state[4], state[5]
    zvx, zvy = state[10], state[11]
    zax, zay = state[16], state[17]
    total_iter = 0.0
    worst = 0.0
    theta_prev = 0.0
    varying = kin.shape[1] > 0
    s_int = 0.0
    cc = 1.0
    sc = 0.0
    decim = out.shape[1]
    o_phase = col0 % decim
    o_col = col0 // decim
    for k in range(n_steps):
        t = (step0 + k + 1) * dt
        # -- kinematics: cage angle with slip, element directions, gaps --------
        if varying:
            theta_c = kin[K_CAGE, k]
        else:
            theta_c, s_int, eps = _cage(t, h, inv_h, half_inv_h, slip_k0, slip_eps, slip_int,
                                        th0, omo, omc)
        cc, sc = _rotate(k, theta_c, theta_prev, cc, sc)
        theta_prev = theta_c
        for j in range(z):
            cs[j] = cc * offset_cos[j] - sc * offset_sin[j]
            sn[j] = sc * offset_cos[j] + cc * offset_sin[j]
            gap[j] = g0
        for d in range(n_def):
            kind = defect_ints[d, 0]
            width = defect_vals[d, 0]
            drop = defect_vals[d, 1]
            pos = defect_vals[d, 2]
            if kind == KIND_ELEMENT:
                if varying:
                    spin = kin[K_SPIN, k] + pos
                else:
                    spin = oms * (t + s_int) + pos
                for half in range(2):  # contact with the outer race, then the inner
                    s = spin - half * math.pi
                    s -= _TWO_PI * math.floor(s / _TWO_PI)
                    if s <= width:
                        gap[defect_ints[d, 1]] += drop * math.sin(math.pi * s / width)
            else:
                # first element at or past the leading edge: theta_j - theta_d in [0, 2pi/z)
                if varying:
                    race = kin[K_PHI_I, k] if kind == KIND_INNER else kin[K_PHI_O, k]
                    x = (race + pos - theta_c) * z_per_turn
                else:
                    om = omi if kind == KIND_INNER else omo
                    x = (om * t + pos - theta_c) * z_per_turn
                jj = math.ceil(x)
                s = (jj - x) * turn_per_z
                if s <= width:
                    j = int(jj - z * math.floor(jj / z))
                    gap[j] += drop * math.sin(math.pi * s / width)
        # -- external forces ---------------------------------------------------
        fx_i, fy_i, fx_o, fy_o = wx, wy, 0.0, 0.0
        if varying:
            fx_i, fy_i, fx_o, fy_o = _unbalance(fx_i, fy_i, ui, uo, kin[K_PHI_I, k],
                                                kin[K_PHI_O, k])
        else:
            if ui != 0.0:
                fx_i += ui * math.cos(omi * t)
                fy_i += ui * math.sin(omi * t)
            if uo != 0.0:
                fx_o = uo * math.cos(omo * t)
                fy_o = uo * math.sin(omo * t)
        # -- Newton on the four bearing coordinates ------------------------------
        for i in range(4):
            q[i] = qn[i] + dt * vn[i] + half_dt2 * an[i]
        step_scale = _step_scale(qn, vn, an, dt)  # the round-off floor's scale
        converged = False
        it = 0
        corr = 0.0
        while it < max_iter:
            it += 1
            for i in range(4):
                acc[i] = c0 * (q[i] - qn[i]) - c2 * vn[i] - an[i]
                vel[i] = vn[i] + half_dt * (an[i] + acc[i])
            ux = q[0] - q[2]
            uy = q[1] - q[3]
            fx = 0.0
            fy = 0.0
            kxx = 0.0
            kxy = 0.0
            kyy = 0.0
            n_loaded = 0
            free_max = -math.inf  # the deflection of the element closest to contact
            for j in range(z):
                delta = ux * cs[j] + uy * sn[j] - gap[j]
                dp = d_prev[j]
                d_prev[j] = delta
                if delta > 0.0:
                    if ball:
                        pw = math.sqrt(delta)
                    else:
                        rr = delta * inv_prev[j] - 1.0 if dp > 0.0 else 1.0
                        if abs(rr) < 1e-3:
                            pw = p_prev[j] * (1.0 + rr * (m1 + rr * (m2 + rr * (m3 + rr * m4))))
                        else:
                            pw = math.exp(expo_m1 * math.log(delta))
                    inv = 1.0 / delta
                    p_prev[j] = pw
                    inv_prev[j] = inv
                    loaded[n_loaded] = j
                    curvature[n_loaded] = pw * inv
                    n_loaded += 1
                    load = k_contact * delta * pw
                    slope = expo * k_contact * pw
                    fx += load * cs[j]
                    fy += load * sn[j]
                    kxx += slope * cs[j] * cs[j]
                    kxy += slope * cs[j] * sn[j]
                    kyy += slope * sn[j] * sn[j]
                elif delta > free_max:
                    free_max = delta
            r0 = fx_i - fx - mi * acc[0] - ci * vel[0]
            r1 = fy_i - fy - mi * acc[1] - ci * vel[1]
            r2 = fx_o + fx - ks * q[2] - mo * acc[2] - co * vel[2]
            r3 = fy_o + fy - ks * q[3] - mo * acc[3] - co * vel[3]
            d0, d1, d2, d3 = _correction(r0, r1, r2, r3, kxx, kxy, kyy, inv_ab, inv_a, inv_b)
            q[0] += d0
            q[1] += d1
            q[2] += d2
            q[3] += d3
            corr = max(max(abs(d0), abs(d1)), max(abs(d2), abs(d3)))
            if not corr < q_max:  # also catches NaN
                return _report(info, total_iter, worst, t, corr, DIVERGED)
            q_size = max(max(abs(q[0]), abs(q[1])), max(abs(q[2]), abs(q[3])))
            if c0 * corr <= tol or corr <= _ROUNDOFF * max(q_size, step_scale) or \
                    bound_scale * \
                    _next_correction_bound(d0 - d2, d1 - d3, cs, sn, d_prev, loaded, curvature,
                                           n_loaded, free_max) <= tol:
                converged = True
                break
        if not converged:
            return _report(info, total_iter, worst, t, corr, NO_CONVERGENCE)
        total_iter += it
        if it > worst:
            worst = it
        separation = abs(q[0] - q[2]) + abs(q[1] - q[3])
        if separation > q_max:
            return _report(info, total_iter, worst, t, separation, DIVERGED)
        _advance(q, qn, vn, an, acc, c0, c2, half_dt, out, o_phase, o_col)
        zx, zy, zvx, zvy, zax, zay = _casing(transfer, zx, zy, zvx, zvy, zax, zay, vn, qn, an,
                                             c0, c1, c2, tc, tk, inv_casing, out, o_phase,
                                             o_col)
        o_phase += 1
        if o_phase == decim:
            o_phase = 0
            o_col += 1
    _save(state, qn, vn, an, zx, zy, zvx, zvy, zax, zay)
    return _report(info, total_iter, worst, (step0 + n_steps) * dt, 0.0, OK)


# -- pieces shared by both kernels (inlined into them) --------------------------------

@cached_njit(nogil=True, fastmath=_FAST, inline="always")
def _cage(t, h, inv_h, half_inv_h, slip_k0, slip_eps, slip_int, th0, omo,
          omc):  # pragma: no cover - compiled
    """Return ``(theta_c, S, eps)``: cage angle, slip integral and jitter at ``t``.

    See ``_slip.py`` for the slip grid.
    """
    kk = int(t * inv_h)
    tau = t - kk * h
    kk -= slip_k0  # the slip arrays start at grid point slip_k0
    e0 = slip_eps[kk]
    e1 = slip_eps[kk + 1]
    s_int = slip_int[kk] + e0 * tau + (e1 - e0) * tau * tau * half_inv_h
    return th0 + omo * t + (omc - omo) * (t + s_int), s_int, e0 + (e1 - e0) * tau * inv_h


@cached_njit(nogil=True, fastmath=_FAST, inline="always")
def _unbalance(fx_i, fy_i, ui, uo, phi_i, phi_o):  # pragma: no cover - compiled
    """Add the unbalance forces (fixed magnitudes) at the race angles ``phi_i``, ``phi_o``.

    Returns ``(fx_i, fy_i, fx_o, fy_o)``; the outer race has no other external force.
    """
    fx_o = 0.0
    fy_o = 0.0
    if ui != 0.0:
        fx_i += ui * math.cos(phi_i)
        fy_i += ui * math.sin(phi_i)
    if uo != 0.0:
        fx_o = uo * math.cos(phi_o)
        fy_o = uo * math.sin(phi_o)
    return fx_i, fy_i, fx_o, fy_o


@cached_njit(nogil=True, fastmath=_FAST, inline="always")
def _rotate(k, theta_c, theta_prev, cc, sc):  # pragma: no cover - compiled
    """Return the cosine and sine of ``theta_c`` from those of ``theta_prev``.

    A rotation by the step's angle (Taylor, exact to round-off for increments up to
    0.01 rad); exact every 1024 steps and for larger increments.
    """
    dth = theta_c - theta_prev
    if k % 1024 == 0 or abs(dth) > 1e-2:
        return math.cos(theta_c), math.sin(theta_c)
    d2 = dth * dth
    sd = dth * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0)))
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)))
    return cc * cd - sc * sd, sc * cd + cc * sd


@cached_njit(nogil=True, fastmath=_FAST, inline="always")
def _correction(r0, r1, r2, r3, kxx, kxy, kyy, inv_ab, inv_a,
                inv_b):  # pragma: no cover - compiled
    """Solve the 4x4 Newton system from its 2x2 blocks; return the correction.

    ``(I + (1/A + 1/B) Kc) w = r_i/A - r_o/B`` for ``w = dq_i - dq_o``, then each
    race's part (``A``, ``B``: the races' diagonal terms, ``Kc`` the contact tangent).
    """
    m00 = 1.0 + inv_ab * kxx
    m01 = inv_ab * kxy
    m11 = 1.0 + inv_ab * kyy
    bx = r0 * inv_a - r2 * inv_b
    by = r1 * inv_a - r3 * inv_b
    inv_det = 1.0 / (m00 * m11 - m01 * m01)
    wxr = (m11 * bx - m01 * by) * inv_det
    wyr = (m00 * by - m01 * bx) * inv_det
    kwx = kxx * wxr + kxy * wyr
    kwy = kxy * wxr + kyy * wyr
    return (r0 - kwx) * inv_a, (r1 - kwy) * inv_a, (r2 + kwx) * inv_b, (r3 + kwy) * inv_b


@cached_njit(nogil=True, fastmath=_FAST, inline="always")
def _step_scale(qn, vn, an, dt):  # pragma: no cover - compiled
    """Largest of ``|q_n|``, ``dt |v_n|`` and ``dt^2 |a_n|`` over the races' coordinates.

    The acceleration of an iterate, ``c0 (q - q_n) - c2 v_n - a_n``, carries the
    rounding of terms this large (times ``c0``): a correction within a few machine
    epsilons of it (or of ``|q|``) is round-off, also where the displacement passes
    through zero (as in :func:`cmtool.model.newmark`).
    """
    scale = 0.0
    for i in range(4):
        scale = max(scale, abs(qn[i]), dt * abs(vn[i]), dt * dt * abs(an[i]))
    return scale


@cached_njit(nogil=True, fastmath=_FAST, inline="always")
def _advance(q, qn, vn, an, acc, c0, c2, half_dt, out, o_phase,
             o_col):  # pragma: no cover - compiled
    """Accept the step: the Newmark update of the races' state, written to ``out``."""
    for i in range(4):
        acc[i] = c0 * (q[i] - qn[i]) - c2 * vn[i] - an[i]
        vn[i] = vn[i] + half_dt * (an[i] + acc[i])
        an[i] = acc[i]
        qn[i] = q[i]
        out[i, o_phase, o_col] = q[i]
        out[4 + i, o_phase, o_col] = vn[i]
        out[8 + i, o_phase, o_col] = acc[i]


@cached_njit(nogil=True, fastmath=_FAST, inline="always")
def _casing(transfer, zx, zy, zvx, zvy, zax, zay, vn, qn, an, c0, c1, c2, tc, tk, inv_casing,
            out, o_phase, o_col):  # pragma: no cover - compiled
    """Step the casing (one-way, linear: ``x'' + tc (x' - v_o) + tk (x - q_o) = 0``).

    Writes the casing acceleration (or the outer race's, without a transfer path)
    to ``out`` and returns the new ``(zx, zy, zvx, zvy, zax, zay)``.
    """
    if transfer:
        zx_new = (c0 * zx + c2 * zvx + zax + tc * (c1 * zx + zvx + vn[2])
                  + tk * qn[2]) * inv_casing
        zy_new = (c0 * zy + c2 * zvy + zay + tc * (c1 * zy + zvy + vn[3])
                  + tk * qn[3]) * inv_casing
        zax_new = c0 * (zx_new - zx) - c2 * zvx - zax
        zay_new = c0 * (zy_new - zy) - c2 * zvy - zay
        zvx = c1 * (zx_new - zx) - zvx
        zvy = c1 * (zy_new - zy) - zvy
        zx, zy, zax, zay = zx_new, zy_new, zax_new, zay_new
        out[12, o_phase, o_col] = zax
        out[13, o_phase, o_col] = zay
    else:
        out[12, o_phase, o_col] = an[2]
        out[13, o_phase, o_col] = an[3]
    return zx, zy, zvx, zvy, zax, zay


@cached_njit(nogil=True, inline="always")
def _save(state, qn, vn, an, zx, zy, zvx, zvy, zax, zay):  # pragma: no cover - compiled
    """Store the state at the end of a chunk (see :func:`run_chunk`)."""
    for i in range(4):
        state[i] = qn[i]
        state[6 + i] = vn[i]
        state[12 + i] = an[i]
    state[4], state[5] = zx, zy
    state[10], state[11] = zvx, zvy
    state[16], state[17] = zax, zay


@cached_njit(nogil=True)
def _remainder_factor(expo):  # pragma: no cover - compiled
    """``sqrt(2) n (n - 1) 2^(2 - n) / 2``: see :func:`_next_correction_bound`."""
    return math.sqrt(0.5) * expo * (expo - 1.0) * 2.0 ** (2.0 - expo)


@cached_njit(nogil=True, fastmath=_FAST, inline="always")
def _next_correction_bound(wx, wy, cs, sn, delta, loaded, curvature, n_loaded,
                           free_max):  # pragma: no cover - compiled
    """Bound the next Newton correction, up to ``K n (n-1) 2^(2-n) / (sqrt(2) min(A, B))``.

    After the update ``w = (wx, wy)`` of the relative displacement, the residual
    is the contact law's linearisation error. For an element loaded before and
    after, with ``|Delta_j| = |w . e_j| <= delta_j / 2``, Taylor's theorem gives
    ``|Q(delta + Delta) - Q - Q' Delta| <= n (n-1) K 2^(2-n) delta^(n-2) Delta^2 / 2``
    (``Q''`` falls with ``delta`` for ``n < 2``, and by at most ``2^(2-n)`` over the
    interval). The residual is ``(-s, s)`` with ``|s|`` at most the summed
    remainders, and the Newton matrix is at least ``min(A, B)`` times the identity,
    so the next correction is at most ``sqrt(2)`` times that sum over ``min(A, B)``.
    Returns ``sum delta^(n-2) Delta^2`` over the ``n_loaded`` elements listed in
    ``loaded`` (the factors are applied by the caller), or ``inf`` when a loaded
    element moves by more than half its deflection or ``|w|`` could close the gap
    of the free element closest to contact (deflection ``free_max``): then Newton
    iterates once more.
    """
    if wx * wx + wy * wy >= free_max * free_max:  # free_max < 0, or -inf if none
        return math.inf
    total = 0.0
    for i in range(n_loaded):
        j = loaded[i]
        dj = wx * cs[j] + wy * sn[j]
        if abs(dj) > 0.5 * delta[j]:
            return math.inf
        total += curvature[i] * dj * dj
    return total


@cached_njit(nogil=True, fastmath=True)
def fir_decimate(phased, taps, first, n_out, out, col0):  # pragma: no cover - compiled
    """``out[:, col0 + k] = sum_m taps[m] x[:, (first + k) decim + m]`` for k < n_out.

    ``x[:, i decim + p]`` is ``phased[:, p, i]`` (the layout :func:`run_chunk`
    writes), so each phase is a contiguous row and the polyphase sums run over
    consecutive outputs (vectorised), four taps per pass over a block of
    accumulators that stays in the L1 cache. ``phased`` must hold three columns
    past the last one the taps reach (their values are multiplied by zero).
    """
    n_ch, decim = phased.shape[0], phased.shape[1]
    n_taps = taps.shape[0]
    n_j = (n_taps + decim - 1) // decim
    n_j4 = (n_j + 3) // 4 * 4
    polyphase = np.zeros((decim, n_j4))
    for m in range(n_taps):
        polyphase[m % decim, m // decim] = taps[m]
    block = 512
    acc = np.empty(block)
    for c in range(n_ch):
        for k0 in range(0, n_out, block):
            nb = min(block, n_out - k0)
            acc[:nb] = 0.0
            for p in range(decim):
                row = phased[c, p]
                for j in range(0, n_j4, 4):
                    ta, tb = polyphase[p, j], polyphase[p, j + 1]
                    tc, td = polyphase[p, j + 2], polyphase[p, j + 3]
                    i0 = first + k0 + j
                    s0 = row[i0:i0 + nb]
                    s1 = row[i0 + 1:i0 + 1 + nb]
                    s2 = row[i0 + 2:i0 + 2 + nb]
                    s3 = row[i0 + 3:i0 + 3 + nb]
                    for k in range(nb):
                        acc[k] += (ta * s0[k] + tb * s1[k]) + (tc * s2[k] + td * s3[k])
            for k in range(nb):
                out[c, col0 + k0 + k] = acc[k]

"""The compiled kernel of the realistic default: film law, contact damping, waviness.

The same integrator as :func:`cmtool.model._kernel.run_chunk` (the seed paper's
formulation, which stays as it was), with the element law of ``_film.py`` (or the
Hertz law when the film is off), Hunt-Crossley contact damping and the raceway
profiles of ``_waviness.py``, and Newton stopping on the bound of
:func:`_general_bound`. Damping and profiles are always computed (zero when
switched off): branches on them cost more than they save (measured).
"""

from __future__ import annotations

import math

import numpy as np

from .._numba import cached_njit
from ._defects import KIND_ELEMENT, KIND_INNER
from ._kernel import (
    _FAST,
    _ROUNDOFF,
    DIVERGED,
    K_CAGE,
    K_OMC,
    K_OMI,
    K_OMO,
    K_OMS,
    K_PHI_I,
    K_PHI_O,
    K_SPIN,
    NO_CONVERGENCE,
    OK,
    P_CI,
    P_CO,
    P_DT,
    P_G0,
    P_K,
    P_KS,
    P_MAXIT,
    P_MI,
    P_MO,
    P_N,
    P_OMC,
    P_OMI,
    P_OMO,
    P_OMS,
    P_QMAX,
    P_SLIPH,
    P_SLIPK0,
    P_TC,
    P_TH0,
    P_TK,
    P_TOL,
    P_TRANSFER,
    P_UI,
    P_UO,
    P_WX,
    P_WY,
    _advance,
    _cage,
    _casing,
    _correction,
    _report,
    _rotate,
    _save,
    _step_scale,
    _unbalance,
)

__all__ = ["N_PARAM", "P_ALPHA", "P_FILM", "P_FLO", "P_FSTEP", "P_FTOP",
           "run_chunk_realistic"]

# Past the seed paper's parameters (``_kernel.N_PARAM`` of them):
(P_ALPHA, P_FILM, P_FLO, P_FSTEP, P_FTOP) = range(26, 31)
N_PARAM = 31
_TWO_PI = 2.0 * math.pi
_SQRT2 = math.sqrt(2.0)


@cached_njit(nogil=True, fastmath=_FAST)
def run_chunk_realistic(p, offset_cos, offset_sin, defect_ints, defect_vals, slip_eps,
                        slip_int, kin, law, wavy, wavy_rows, state, step0, n_steps, out, col0,
                        info):  # pragma: no cover - compiled
    """:func:`cmtool.model._kernel.run_chunk` for the realistic default.

    ``kin``: the kinematics at time-varying speeds, as for ``run_chunk`` (empty at
    constant speeds).

    ``law`` is the film law's table (``FilmLaw.coefficients``; used when ``p[P_FILM]``),
    ``wavy`` the raceway profiles (``Waviness.by_spacing`` flattened, ``wavy_rows``
    its third dimension; used when ``p[P_WAVY]``).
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
    alpha = p[P_ALPHA]
    film = p[P_FILM] != 0.0
    f_lo, f_step, f_top = p[P_FLO], p[P_FSTEP], p[P_FTOP]
    f_inv = 1.0 / f_step
    f_last = law.shape[0]  # intervals
    w_rows = wavy_rows  # M + 1 rows per race and kind, 2 Z columns
    w_cols = 2 * offset_cos.shape[0]
    w_per = w_rows - 1  # nodes between neighbouring elements
    w_nodes = w_per * offset_cos.shape[0]
    w_scale = w_nodes / _TWO_PI
    inv_nodes = 1.0 / w_nodes
    inv_per = 1.0 / w_per
    threshold = f_lo if film else 0.0  # deflection from which an element carries load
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
    gap_rate = np.zeros(z)
    # delta^(n-1) by a series about the previous iterate's value when it is close
    # (|r| < 1e-3: truncation error below 2e-17 relative), else exp/log. The
    # deflections, powers and inverse deflections of the last iterate also feed the
    # bound on the next Newton correction.
    d_prev = np.zeros(z)
    p_prev = np.zeros(z)
    inv_prev = np.zeros(z)
    loaded = np.zeros(z, dtype=np.int64)  # elements in contact at the last iterate
    curvature = np.zeros(z)  # their delta^(n-2)
    # for _general_bound, per loaded element: Q, 1 + alpha rate, |Q'| and |Q''| bounds,
    # and the largest |Delta| for which they hold
    b_load = np.zeros(z)
    b_fac = np.ones(z)
    b_m1 = np.zeros(z)
    b_m2 = np.zeros(z)
    b_lim = np.zeros(z)
    hertz_m1 = expo * k_contact * 1.5 ** expo_m1  # n K (3/2)^(n-1): times delta^(n-1)
    hertz_m2 = expo * expo_m1 * k_contact * 2.0 ** (2.0 - expo)  # times delta^(n-2)
    min_ab = min(big_a, big_b)
    # the Newton matrix is >= min(A, B) I (the contact tangent is positive semidefinite)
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
    eps = 0.0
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
            om_c = kin[K_OMC, k]
            phi_i = kin[K_PHI_I, k]
            phi_o = kin[K_PHI_O, k]
            w_i = kin[K_OMI, k]
            w_o = kin[K_OMO, k]
        else:
            theta_c, s_int, eps = _cage(t, h, inv_h, half_inv_h, slip_k0, slip_eps, slip_int,
                                        th0, omo, omc)
            om_c = omo + (omc - omo) * (1.0 + eps)  # d theta_c / dt
            phi_i = omi * t
            phi_o = omo * t
            w_i = omi
            w_o = omo
        cc, sc = _rotate(k, theta_c, theta_prev, cc, sc)
        theta_prev = theta_c
        for j in range(z):
            cs[j] = cc * offset_cos[j] - sc * offset_sin[j]
            sn[j] = sc * offset_cos[j] + cc * offset_sin[j]
            gap[j] = g0
        for j in range(z):
            gap_rate[j] = 0.0
        for d in range(n_def):
            kind = defect_ints[d, 0]
            width = defect_vals[d, 0]
            drop = defect_vals[d, 1]
            pos = defect_vals[d, 2]
            if kind == KIND_ELEMENT:
                if varying:
                    spin = kin[K_SPIN, k] + pos
                    spin_rate = kin[K_OMS, k]
                else:
                    spin = oms * (t + s_int) + pos
                    spin_rate = oms * (1.0 + eps)
                for half in range(2):  # contact with the outer race, then the inner
                    s = spin - half * math.pi
                    s -= _TWO_PI * math.floor(s / _TWO_PI)
                    if s <= width:
                        arg = math.pi * s / width
                        gap[defect_ints[d, 1]] += drop * math.sin(arg)
                        gap_rate[defect_ints[d, 1]] += drop * math.pi / width \
                            * math.cos(arg) * spin_rate
            else:
                # first element at or past the leading edge: theta_j - theta_d in [0, 2pi/z)
                if varying:
                    om = w_i if kind == KIND_INNER else w_o
                    race = phi_i if kind == KIND_INNER else phi_o
                    x = (race + pos - theta_c) * z_per_turn
                else:
                    om = omi if kind == KIND_INNER else omo
                    x = (om * t + pos - theta_c) * z_per_turn
                jj = math.ceil(x)
                s = (jj - x) * turn_per_z
                if s <= width:
                    j = int(jj - z * math.floor(jj / z))
                    arg = math.pi * s / width
                    gap[j] += drop * math.sin(arg)
                    gap_rate[j] += drop * math.pi / width * math.cos(arg) * (om_c - om)
        # raceway profiles under the elements (see _waviness.py)
        # one interpolation weight per race; element j reads column col + j
        row_i, fw_i, col_i = _profile_node((theta_c - phi_i) * w_scale, w_nodes, inv_nodes,
                                           w_per, inv_per, z)
        row_o, fw_o, col_o = _profile_node((theta_c - phi_o) * w_scale, w_nodes, inv_nodes,
                                           w_per, inv_per, z)
        # flat indices into wavy (race, kind, row, column): no views, which
        # would cost reference counting every step
        hi = (row_i * w_cols + col_i)  # race 0, heights
        ho = ((2 * w_rows + row_o) * w_cols + col_o)  # race 1, heights
        for j in range(z):
            a = wavy[hi + j]
            b = wavy[ho + j]
            gap[j] -= (a + fw_i * (wavy[hi + w_cols + j] - a)) \
                + (b + fw_o * (wavy[ho + w_cols + j] - b))
        rel_i = om_c - w_i
        rel_o = om_c - w_o
        si = hi + w_rows * w_cols  # the slopes follow the heights of each race
        so = ho + w_rows * w_cols
        for j in range(z):
            a = wavy[si + j]
            b = wavy[so + j]
            gap_rate[j] -= (a + fw_i * (wavy[si + w_cols + j] - a)) * rel_i \
                + (b + fw_o * (wavy[so + w_cols + j] - b)) * rel_o
        # -- external forces ---------------------------------------------------
        fx_i, fy_i, fx_o, fy_o = wx, wy, 0.0, 0.0
        if varying:
            fx_i, fy_i, fx_o, fy_o = _unbalance(fx_i, fy_i, ui, uo, phi_i, phi_o)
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
            vrx = vel[0] - vel[2]
            vry = vel[1] - vel[3]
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
                if film:
                    xf = (delta - f_lo) * f_inv
                    if xf < 0.0:
                        if delta > free_max:
                            free_max = delta
                        continue
                    i_f = int(xf)
                    if i_f < f_last:  # cubic Hermite on the table
                        tf = xf - i_f
                        load = law[i_f, 0] + tf * (law[i_f, 1] + tf * (law[i_f, 2]
                                                                       + tf * law[i_f, 3]))
                        slope = law[i_f, 4] + tf * (law[i_f, 5] + tf * law[i_f, 6])
                        b_m1[n_loaded] = law[i_f, 7]
                        b_m2[n_loaded] = law[i_f, 8]
                        b_lim[n_loaded] = f_step
                    else:  # above the table: Hertz with the film frozen
                        base = delta + f_top
                        pw = math.exp(expo_m1 * math.log(base))
                        load = k_contact * base * pw
                        slope = expo * k_contact * pw
                        b_lim[n_loaded] = -1.0  # no bound: iterate
                    curvature[n_loaded] = 0.0
                elif delta > 0.0:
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
                    curvature[n_loaded] = pw * inv
                    load = k_contact * delta * pw
                    slope = expo * k_contact * pw
                    b_m1[n_loaded] = hertz_m1 * pw
                    b_m2[n_loaded] = hertz_m2 * pw * inv
                    b_lim[n_loaded] = 0.5 * delta
                else:
                    if delta > free_max:
                        free_max = delta
                    continue
                loaded[n_loaded] = j
                # Hunt-Crossley: F = Q (1 + alpha d(delta)/dt), at least 0
                rate = vrx * cs[j] + vry * sn[j] + om_c * (-ux * sn[j] + uy * cs[j]) \
                    - gap_rate[j]
                fac = 1.0 + alpha * rate
                b_load[n_loaded] = load
                b_fac[n_loaded] = fac
                n_loaded += 1
                if fac <= 0.0:
                    continue  # clipped: no force, no tangent
                force = load * fac
                # d/d(delta), the velocity's share through c1 included; the rotation
                # of e_j (a term ~omega dt smaller) is left to the bound
                kk = slope * fac + c1 * alpha * load
                fx += force * cs[j]
                fy += force * sn[j]
                kxx += kk * cs[j] * cs[j]
                kxy += kk * cs[j] * sn[j]
                kyy += kk * sn[j] * sn[j]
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
            if c0 * corr <= tol or corr <= _ROUNDOFF * max(q_size, step_scale):
                converged = True
                break
            if c0 * _SQRT2 * _general_bound(d0 - d2, d1 - d3, cs, sn, loaded, n_loaded, b_load,
                                            b_fac, b_m1, b_m2, b_lim, alpha, c1, om_c,
                                            threshold - free_max) <= tol * min_ab:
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


@cached_njit(nogil=True, fastmath=_FAST, inline="always")
def _profile_node(x, n_nodes, inv_nodes, per, inv_per, z):  # pragma: no cover - compiled
    """Return ``(row, weight, column)`` of position ``x`` [nodes] on a raceway profile.

    The node ``x`` modulo ``n_nodes = z per`` is row ``row`` of column ``column`` in
    the by-spacing layout (``Waviness.by_spacing``), ``weight`` of the way to the next.
    """
    x -= n_nodes * math.floor(x * inv_nodes)
    cf = math.floor(x * inv_per)
    x -= cf * per
    row = min(int(x), per - 1)
    return row, x - row, min(int(cf), z - 1)


@cached_njit(nogil=True, fastmath=_FAST, inline="always")
def _general_bound(wx, wy, cs, sn, loaded, n_loaded, load, fac, m1, m2, lim, alpha, c1, om,
                   distance):  # pragma: no cover - compiled
    """Bound the next Newton correction with the film law and/or contact damping.

    Returns ``rem``: the next correction is at most ``sqrt(2) rem / min(A, B)``
    (``BearingSystem.next_correction_bound`` derives it). For loaded element ``i``
    the residual after the update ``w = (wx, wy)`` is at most
    ``m2 Delta^2 |fac| / 2 + alpha c1 m1 Delta^2 + alpha (Q + m1 |Delta|) |om| |w|``
    while ``|Delta| <= lim`` (``m1``, ``m2``: bounds of ``|Q'|``, ``|Q''|``;
    ``fac = 1 + alpha rate``; the last term is the rotation of ``e_j``, which the
    Newton matrix leaves out). ``inf`` when ``|w|`` could bring a free element
    (``distance`` short of carrying load) into contact, when a step leaves its
    bound's range, or when a damped force could reach its clip at zero.
    """
    w_norm = math.sqrt(wx * wx + wy * wy)
    if w_norm >= distance:
        return math.inf
    rem = 0.0
    for i in range(n_loaded):
        j = loaded[i]
        dj = abs(wx * cs[j] + wy * sn[j])
        if dj > lim[i]:
            return math.inf
        if alpha != 0.0:
            if fac[i] <= 2.0 * alpha * (c1 * dj + abs(om) * w_norm):
                return math.inf
            rem += (0.5 * m2[i] * fac[i] + alpha * c1 * m1[i]) * dj * dj \
                + alpha * (load[i] + m1[i] * dj) * abs(om) * w_norm
        else:
            rem += 0.5 * m2[i] * dj * dj
    return rem



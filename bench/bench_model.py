"""Benchmark of the dynamic bearing model (cmtool.model.simulate).

Prints, for the NU 1004 of the seed paper (outer-race defect 0.5 mm, 300 N,
1000 / -625 rpm) at dt = 4 us and 50 kHz output, on one core after compilation:

- wall time per simulated second, of the kernel alone and of simulate() as a
  whole (kernel + anti-alias decimation + set-up); target <= 35 ms;
- the ratio against scipy's solve_ivp (LSODA, numba-compiled right-hand side,
  max_step below the defect passage) on the same equations, in the same run
  (the baseline runs 0.05 s of signal and is scaled);
- the first-call time in a fresh process with a warm numba cache (target < 1 s);
- cost against duration (should be linear), and two threads against one.

Run: ``python bench/bench_model.py`` (add ``--quick`` for a shorter run).
``--sr-study`` instead prints the square-root amplitude of the paper's section 4
(defect size and load, co- and counter-rotation, inner and outer race) as given in
docs/model.md (about a minute).
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import scipy.integrate
from numba import njit

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cmtool import OperatingCondition, example_bearing  # noqa: E402
from cmtool.model import (  # noqa: E402
    LocalizedDefect,
    ModelParameters,
    _kernel,
    _simulate,
    simulate,
)
from cmtool.model._equations import build_system, slip_process  # noqa: E402
from cmtool.model._static import solve_static  # noqa: E402

DT = 4e-6
FS = 50000.0
BEARING = example_bearing()
CONDITION = OperatingCondition.from_rpm(1000, -625, radial_load=300)
DEFECT = LocalizedDefect(location="outer_race", width=0.5e-3)
PARAMS = ModelParameters(time_step=DT)


def best_of(fn, repeat):
    """Best wall time of ``repeat`` runs (and, in ``best_of.cpu``, best CPU time)."""
    times, cpu = [], []
    for _ in range(repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    best_of.cpu = min(cpu)
    return min(times)


def kernel_only(duration):
    """Time the compiled kernel alone over ``duration`` s (no decimation)."""
    gen = np.random.default_rng(1)
    slip = slip_process(duration + 0.01, PARAMS, gen)
    system = build_system(BEARING, CONDITION, (DEFECT,), PARAMS, slip)
    static = solve_static(system)
    p, oc, osn = _simulate._kernel_inputs(system, DT, 0.1 * BEARING.element_diameter, PARAMS)
    n = int(round(duration / DT))
    chunk = 1 << 15
    buf = np.empty((_kernel.N_OUT, 1, chunk))  # decim 1: the full-rate output as is
    info = np.zeros(4)

    def run():
        state = _simulate._initial_state(static, system)
        done = 0
        while done < n:
            m = min(chunk, n - done)
            _kernel.run_chunk(p, oc, osn, system.defect_ints, system.defect_vals,
                              system.slip_eps, system.slip_int, state, done, m, buf, 0, info)
            done += m

    return run


@njit(cache=True)
def _rhs(t, y, p, oc, osn, dints, dvals):
    """First-order form of the same equations (no slip) for solve_ivp."""
    z = oc.shape[0]
    th = p[_kernel.P_TH0] + p[_kernel.P_OMC] * t
    cc, sc = math.cos(th), math.sin(th)
    ux, uy = y[0] - y[2], y[1] - y[3]
    fx = fy = 0.0
    k, n, g0 = p[_kernel.P_K], p[_kernel.P_N], p[_kernel.P_G0]
    for j in range(z):
        c = cc * oc[j] - sc * osn[j]
        s = sc * oc[j] + cc * osn[j]
        gap = g0
        for d in range(dints.shape[0]):
            om = p[_kernel.P_OMI] if dints[d, 0] == 0 else p[_kernel.P_OMO]
            width, drop, pos = dvals[d, 0], dvals[d, 1], dvals[d, 2]
            a = (th + 2 * math.pi * j / z) - (om * t + pos)
            a -= 2 * math.pi * math.floor(a / (2 * math.pi))
            if a <= width:
                gap += drop * math.sin(math.pi * a / width)
        delta = ux * c + uy * s - gap
        if delta > 0:
            q = k * delta**n
            fx += q * c
            fy += q * s
    out = np.empty(12)
    out[0:6] = y[6:12]
    mi, mo, ci, co, ks = (p[_kernel.P_MI], p[_kernel.P_MO], p[_kernel.P_CI], p[_kernel.P_CO],
                          p[_kernel.P_KS])
    out[6] = (p[_kernel.P_WX] - fx - ci * y[6]) / mi
    out[7] = (p[_kernel.P_WY] - fy - ci * y[7]) / mi
    out[8] = (fx - ks * y[2] - co * y[8]) / mo
    out[9] = (fy - ks * y[3] - co * y[9]) / mo
    tk, tc = p[_kernel.P_TK], p[_kernel.P_TC]
    out[10] = -tc * (y[10] - y[8]) - tk * (y[4] - y[2])
    out[11] = -tc * (y[11] - y[9]) - tk * (y[5] - y[3])
    return out


def solve_ivp_baseline(duration):
    params = PARAMS.replace(slip=0.0)
    slip = slip_process(duration + 0.01, params, np.random.default_rng(1))
    system = build_system(BEARING, CONDITION, (DEFECT,), params, slip)
    static = solve_static(system)
    p, oc, osn = _simulate._kernel_inputs(system, DT, 1.0, params)
    y0 = np.zeros(12)
    y0[0:4] = static.displacement
    y0[4:6] = static.displacement[2:4]
    passage = DEFECT.angular_width(BEARING) / abs(system.omega_cage - system.omega_outer)
    t_eval = np.arange(int(duration * FS)) / FS
    _rhs(0.0, y0, p, oc, osn, system.defect_ints, system.defect_vals)  # compile

    def run():
        sol = scipy.integrate.solve_ivp(
            _rhs, (0.0, duration), y0, method="LSODA", t_eval=t_eval, rtol=1e-8,
            atol=1e-14, max_step=passage / 10,
            args=(p, oc, osn, system.defect_ints, system.defect_vals))
        if not sol.success:
            raise RuntimeError(sol.message)

    return run


def first_call_in_fresh_process():
    code = (
        f"import sys, time; sys.path.insert(0, {str(ROOT)!r}); t0 = time.perf_counter();"
        "from cmtool import OperatingCondition, example_bearing;"
        "from cmtool.model import simulate, LocalizedDefect;"
        "t1 = time.perf_counter();"
        "simulate(example_bearing(), OperatingCondition.from_rpm(1000, -625, radial_load=300),"
        " LocalizedDefect(location='outer_race', width=5e-4), duration=0.001, fs=50000);"
        "t2 = time.perf_counter(); print(t1 - t0, t2 - t1)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ, "NUMBA_NUM_THREADS": "1"})
    return [float(v) for v in out.stdout.split()]


def sr_study():
    """SR amplitude of the outer-race x acceleration, paper model, 1 s at 50 kHz."""
    params = ModelParameters.paper()

    def sr(rotation, location, width, load):
        cond = OperatingCondition.from_rpm(1000, rotation, radial_load=load)
        defect = LocalizedDefect(location=location, width=width)
        res = simulate(BEARING, cond, defect, duration=1.0, fs=FS, params=params)
        return np.mean(np.sqrt(np.abs(res.acceleration[2]))) ** 2

    widths = (0.1e-3, 0.3e-3, 0.5e-3, 1.0e-3, 1.5e-3, 2.0e-3)
    loads = (100.0, 200.0, 300.0, 500.0, 800.0)
    print("SR [m/s^2] against defect width [mm] at 300 N:", [w * 1e3 for w in widths])
    cases = [(name, rot, loc) for name, rot in (("co", 625), ("counter", -625))
             for loc in ("inner_race", "outer_race")]
    for name, rot, loc in cases:
        print(f"  {name:8s} {loc:10s}", " ".join(f"{sr(rot, loc, w, 300.0):6.2f}"
                                                 for w in widths))
    print("SR [m/s^2] against load [N] at 0.5 mm:", list(loads))
    for name, rot, loc in cases:
        print(f"  {name:8s} {loc:10s}", " ".join(f"{sr(rot, loc, 0.5e-3, w):6.2f}"
                                                 for w in loads))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    ap.add_argument("--sr-study", action="store_true", help="print the SR amplitude study")
    args = ap.parse_args()
    if args.sr_study:
        sr_study()
        return
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    repeat = 3 if args.quick else 5
    duration = 1.0

    def full(d=duration):
        return lambda: simulate(BEARING, CONDITION, DEFECT, duration=d, fs=FS, params=PARAMS,
                                rng=1)

    full()()  # compile / load the cache
    k_run = kernel_only(duration)
    k_run()
    t_kernel = best_of(k_run, repeat) / duration
    c_kernel = best_of.cpu / duration
    t_full = best_of(full(), repeat) / duration
    c_full = best_of.cpu / duration
    res = simulate(BEARING, CONDITION, DEFECT, duration=0.1, fs=FS, params=PARAMS, rng=1)
    print(f"NU1004, outer-race defect, 1000/-625 rpm, 300 N, dt = {DT * 1e6:g} us, "
          f"fs = {FS:g} Hz, one core; {res.newton_iterations:.2f} Newton iterations/step")
    print(f"  kernel alone          : {t_kernel * 1e3:8.1f} ms per simulated second "
          f"(CPU {c_kernel * 1e3:.1f} ms)")
    print(f"  simulate() end to end : {t_full * 1e3:8.1f} ms per simulated second "
          f"(CPU {c_full * 1e3:.1f} ms; kernel + anti-alias decimation of 14 channels "
          "+ set-up)")
    print(f"  load average during the run: {os.getloadavg()[0]:.2f} "
          f"(other processes share the core when it exceeds ~{os.cpu_count() or 1})")
    base_d = 0.02 if args.quick else 0.05
    b_run = solve_ivp_baseline(base_d)
    t_base = best_of(b_run, 1) / base_d
    c_base = best_of.cpu / base_d
    print(f"  solve_ivp LSODA (compiled RHS, {base_d} s, scaled): {t_base * 1e3:8.0f} ms per "
          f"simulated second (CPU {c_base * 1e3:.0f} ms) -> simulate() is "
          f"{t_base / t_full:.0f}x faster (CPU {c_base / c_full:.0f}x), the kernel "
          f"{t_base / t_kernel:.0f}x (CPU {c_base / c_kernel:.0f}x)")
    imp, first = first_call_in_fresh_process()
    print(f"  fresh process, warm cache: import {imp * 1e3:.0f} ms, first simulate() call "
          f"{first * 1e3:.0f} ms")
    print("  cost against duration (simulate(), end to end):")
    durations = (0.25, 0.5, 1.0) if args.quick else (0.5, 1.0, 2.0, 4.0)
    costs = []
    for d in durations:
        c = best_of(full(d), max(1, repeat - 2))
        costs.append(best_of.cpu)
        print(f"    {d:5.2f} s -> {c * 1e3:8.1f} ms wall, {best_of.cpu * 1e3:8.1f} ms CPU  "
              f"({best_of.cpu / d * 1e3:6.1f} ms CPU per simulated second)")
    slope, intercept = np.polyfit(durations, costs, 1)
    print(f"    linear fit of CPU time: {slope * 1e3:.1f} ms/s + {intercept * 1e3:.1f} ms")
    if hasattr(os, "sched_setaffinity") and len(os.sched_getaffinity(0) | set(range(2))) > 1:
        try:
            os.sched_setaffinity(0, set(range(os.cpu_count() or 1)))
        except OSError:
            pass
        n = min(2, os.cpu_count() or 1)
        one = best_of(full(), 1)
        with ThreadPoolExecutor(n) as pool:
            list(pool.map(lambda _: full()(), range(n)))  # warm the threads first
            rounds = []
            for _ in range(3):  # best of three: a single round is at the mercy of the machine
                t0 = time.perf_counter()
                list(pool.map(lambda _: full()(), range(n)))
                rounds.append(time.perf_counter() - t0)
            both = min(rounds)
        print(f"  {n} simulations in {n} threads: {both * 1e3:.0f} ms vs {one * 1e3:.0f} ms "
              f"for one ({n * one / both:.2f}x throughput)")


if __name__ == "__main__":
    main()

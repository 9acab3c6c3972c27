"""Benchmark of the dynamic bearing model (cmtool.model.simulate).

Prints, for the NU 1004 of the seed paper (outer-race defect 0.5 mm, 300 N,
1000 / -625 rpm) at dt = 4 us and 50 kHz output, on one core after compilation:

- CPU time per simulated second of the kernel alone and of simulate() as a whole
  (kernel + anti-alias decimation + set-up), for the realistic default (EHL film,
  contact damping, raceway waviness) beside the seed paper's formulation (the
  kernel as it was before them), in the same process; target: the default at most
  1.25 times the paper formulation per simulated second (exit status 1 if not);
- the ratio against scipy's solve_ivp (LSODA, numba-compiled right-hand side,
  max_step below the defect passage) on the same equations, in the same run
  (the baseline runs 0.05 s of signal and is scaled);
- the first-call time in a fresh process with a warm numba cache (target < 1 s);
- cost against duration (should be linear), and two threads against one.

Run: ``python bench/bench_model.py`` (add ``--quick`` for a shorter run).
``--sr-study`` instead prints the square-root amplitude of the paper's section 4
(defect size and load, co- and counter-rotation, inner and outer race) as given in
docs/model.md (about a minute). ``--cause`` prints the evidence of docs/model.md
on the impulsive healthy signal of the paper formulation (element entries against
the spikes; kurtosis with each candidate cure), ``--grid`` the kurtosis of healthy
and faulty casing signals over the grid of issue 15 (a few minutes).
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
import scipy.signal
from numba import njit

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cmtool import OperatingCondition, example_bearing, fault_frequencies  # noqa: E402
from cmtool.model import (  # noqa: E402
    LocalizedDefect,
    ModelParameters,
    _kernel,
    _simulate,
    simulate,
    static_load_distribution,
)
from cmtool.model._equations import build_system, slip_process  # noqa: E402
from cmtool.model._static import solve_static  # noqa: E402

DT = 4e-6
FS = 50000.0
BEARING = example_bearing()
CONDITION = OperatingCondition.from_rpm(1000, -625, radial_load=300)
DEFECT = LocalizedDefect(location="outer_race", width=0.5e-3)
PARAMS = ModelParameters(time_step=DT)  # the realistic default
# the seed paper's contact (dry, undamped, smooth races), otherwise the same model
PAPER = PARAMS.replace(lubricant_viscosity=None, contact_damping=0.0, waviness=0.0)
TARGET_RATIO = 1.25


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


def kernel_only(duration, params):
    """Time the compiled kernel alone over ``duration`` s (no decimation)."""
    gen = np.random.default_rng(1)
    slip = slip_process(duration + 0.01, params, gen)
    system, static = _simulate.prepare_system(BEARING, CONDITION, (DEFECT,), params, slip, gen)
    run_chunk, p, oc, osn, *tables = _simulate._kernel_inputs(
        system, DT, 0.1 * BEARING.element_diameter, params)
    n = int(round(duration / DT))
    chunk = 1 << 15
    buf = np.empty((_kernel.N_OUT, 1, chunk))  # decim 1: the full-rate output as is
    info = np.zeros(4)

    def run():
        state = _simulate._initial_state(static, system)
        done = 0
        while done < n:
            m = min(chunk, n - done)
            run_chunk(p, oc, osn, system.defect_ints, system.defect_vals, system.slip_eps,
                      system.slip_int, _simulate._NO_KIN, *tables, state, done, m, buf, 0,
                      info)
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
    params = PAPER.replace(slip=0.0)  # the right-hand side has the paper's contact
    slip = slip_process(duration + 0.01, params, np.random.default_rng(1))
    system = build_system(BEARING, CONDITION, (DEFECT,), params, slip)
    static = solve_static(system)
    _, p, oc, osn = _simulate._kernel_inputs(system, DT, 1.0, params)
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
        " LocalizedDefect(location='outer_race', width=5e-4), duration=0.01, fs=50000);"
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


def interleaved(runs, repeat):
    """Best CPU time of each of ``runs`` (name -> callable), taken in alternation."""
    best = dict.fromkeys(runs, math.inf)
    for _ in range(repeat):
        for name, fn in runs.items():
            c0 = time.process_time()
            fn()
            best[name] = min(best[name], time.process_time() - c0)
    return best


def kurtosis(x, band=None):
    """Excess kurtosis of ``x`` (50 kHz), raw or band-passed (fractions of fs)."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    if band is not None:
        sos = scipy.signal.butter(4, (band[0] * FS, band[1] * FS), btype="bandpass", fs=FS,
                                  output="sos")
        x = scipy.signal.sosfiltfilt(sos, x)
    return float(np.mean(x**4) / np.mean(x**2) ** 2 - 3.0)


def cause_study():
    """The evidence of docs/model.md: where the spikes sit, and what removes them."""
    smooth = ModelParameters.paper()  # outer-race acceleration, no slip, no noise
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    res = simulate(BEARING, cond, None, duration=0.5, fs=200_000, params=smooth)
    x = res.acceleration[2] - res.acceleration[2].mean()
    r = BEARING.diameter_ratio  # signed cage speed, eq. (6)
    f_cage = 0.5 * (cond.inner_race_hz * (1 - r) + cond.outer_race_hz * (1 + r))
    theta = (2.0 * math.pi * np.arange(BEARING.n_elements) / BEARING.n_elements
             + res.t[:, None] * 2.0 * math.pi * f_cage)
    u = res.displacement[0:2] - res.displacement[2:4]
    delta = u[0][:, None] * np.cos(theta) + u[1][:, None] * np.sin(theta) \
        - 0.5 * BEARING.radial_clearance
    change = np.diff((delta > 0.0).astype(int), axis=0)
    enter = res.t[1:][np.any(change == 1, axis=1)]
    leave = res.t[1:][np.any(change == -1, axis=1)]
    peaks, _ = scipy.signal.find_peaks(np.abs(x), height=8 * x.std(), distance=2000)
    print("Paper formulation, counter-rotation (1000 / -625 rpm, 300 N), outer race x:")
    print("  an element enters contact at", np.round(enter * 1e3, 2), "ms")
    print("  an element leaves contact at", np.round(leave * 1e3, 2), "ms")
    print("  spikes above 8 RMS at       ", np.round(res.t[peaks] * 1e3, 2), "ms, "
          f"{np.abs(x[peaks]).min() / x.std():.0f}-{np.abs(x[peaks]).max() / x.std():.0f} RMS")
    k0 = smooth.stiffness_for(BEARING)
    n0 = BEARING.hertz_exponent
    q_max = static_load_distribution(BEARING, cond, params=smooth).max_load

    def same_stiffness(n):  # same load and slope n Q / delta at the most loaded roller
        d = (q_max / k0) ** (1.0 / n0) * n / n0
        return smooth.replace(hertz_exponent=n, contact_stiffness=q_max / d**n)

    variants = {
        "paper formulation (Hertz n = 10/9)": smooth,
        "n = 3/2, same stiffness at the static load": same_stiffness(1.5),
        "n = 2, same stiffness at the static load": same_stiffness(2.0),
        "race damping x10 (2000 N s/m)": smooth.replace(damping=2000.0),
        "Hunt-Crossley contact damping (1.5 s/m)": smooth.replace(contact_damping=1.5),
        "Hunt-Crossley contact damping x10 (15 s/m)": smooth.replace(contact_damping=15.0),
        "EHL film in series": smooth.replace(lubricant_viscosity=0.0275),
        "raceway waviness (10 nm)": smooth.replace(waviness=10e-9),
        "film + waviness": smooth.replace(lubricant_viscosity=0.0275, waviness=10e-9),
        "film + damping + waviness (the default's contact)": ModelParameters(
            slip=0.0, transfer_path=False),
    }
    print("Healthy, 300 N, 1 s, outer-race x acceleration: excess kurtosis raw / "
          "band 0.1-0.45 fs, RMS [m/s^2]")
    for outer in (-625.0, 625.0, 0.0):
        cond = OperatingCondition.from_rpm(1000, outer, radial_load=300)
        print(f"  outer race {outer:+.0f} rpm:")
        for name, params in variants.items():
            r = simulate(BEARING, cond, None, duration=1.05, fs=FS, params=params, rng=3)
            x = r.acceleration[2][int(0.05 * FS):]
            print(f"    {name:50s} {kurtosis(x):8.1f} {kurtosis(x, (0.1, 0.45)):8.1f} "
                  f"{x.std():10.3g}")


def grid_study():
    """Kurtosis of the default's casing signal over the grid of issue 15 (1 s each)."""
    cases = [(None, 0.0), ("inner_race", 0.2e-3), ("outer_race", 0.2e-3),
             ("inner_race", 0.5e-3), ("outer_race", 0.5e-3)]
    print("inner rpm, outer/inner, load N | healthy raw, band | band kurtosis: inner 0.2, "
          "outer 0.2, inner 0.5, outer 0.5 mm")
    worst_healthy, worst_defect = -math.inf, math.inf
    for inner in (600.0, 1800.0, 3000.0):
        for ratio in (-0.8, -0.4, 0.0, 0.4, 0.8):
            for load in (100.0, 300.0, 500.0):
                cond = OperatingCondition.from_rpm(inner, ratio * inner, radial_load=load)
                row = []
                for loc, width in cases:
                    d = None if loc is None else LocalizedDefect(location=loc, width=width)
                    r = simulate(BEARING, cond, d, duration=1.05, fs=FS, rng=7)
                    x = r.casing_acceleration[0][int(0.05 * FS):]
                    if loc is None:
                        row += [kurtosis(x), kurtosis(x, (0.1, 0.45))]
                    else:
                        row.append(kurtosis(x, (0.1, 0.45)))
                worst_healthy = max(worst_healthy, *row[:2])
                worst_defect = min(worst_defect, *row[2:])
                print(f"{inner:6.0f} {ratio:+5.1f} {load:5.0f} | {row[0]:6.2f} {row[1]:6.2f} | "
                      + " ".join(f"{v:7.2f}" for v in row[2:]), flush=True)
    print(f"largest healthy kurtosis {worst_healthy:.2f} (target <= 2); smallest defect "
          f"band kurtosis {worst_defect:.2f} (target >= 3)")


REAL = ROOT.parent / "shared" / "data" / "real"  # third-party records beside the checkout
REAL_HEALTHY = ("cwru_normal_097.mat", "hitsm_spectraquest_Normal_600.mat", "uestc_N_800_1.mat",
                "uestc_N_800_3.mat", "uestc_N_1200_1.mat", "uestc_N_1200_3.mat")


def signal_figures(x, fs, bearing, cond):
    """What does not depend on the transfer path: kurtosis, crest factor, envelope
    family levels over the floor, spectral-kurtosis profile."""
    from cmtool.dsp import envelope_spectrum, harmonic_family

    x = np.asarray(x, dtype=float) - np.mean(x)
    sos = scipy.signal.butter(4, (0.1 * fs, 0.45 * fs), btype="bandpass", fs=fs, output="sos")
    xb = scipy.signal.sosfiltfilt(sos, x)
    ff = fault_frequencies(bearing, cond)
    spec = envelope_spectrum(xb, fs)
    families = {}
    for name, f0 in (("BPFO", ff.bpfo), ("BPFI", ff.bpfi), ("2BSF", ff.two_bsf)):
        fam = harmonic_family(spec, f0, n_harmonics=3, tol=0.01 * f0)
        families[name] = float(np.max(fam.snr))
    _, _, z = scipy.signal.stft(x, fs, nperseg=256)
    power = np.abs(z) ** 2
    sk = np.mean(power**2, axis=1) / np.mean(power, axis=1) ** 2 - 2.0
    freqs = np.linspace(0.0, 0.5 * fs, sk.size)
    inside = (freqs >= 0.05 * fs) & (freqs <= 0.45 * fs)
    return {"raw": kurtosis_at(x), "band": kurtosis_at(xb), "crest": np.abs(x).max() / x.std(),
            "families": families, "sk_median": float(np.median(sk[inside])),
            "sk_max": float(np.max(sk[inside]))}


def kurtosis_at(x):
    return float(np.mean(x**4) / np.mean(x**2) ** 2 - 3.0)


def real_study():
    """The default model's healthy bearing beside the real healthy records."""
    import json

    from cmtool import BearingGeometry, get_bearing
    from cmtool.io import read_recording

    manifest = {e["file"]: e for e in json.loads((REAL / "MANIFEST.json").read_text())["files"]}
    uestc = BearingGeometry(n_elements=8, element_diameter=7.938e-3,
                            pitch_diameter=33.494e-3, element_type="ball",
                            designation="uestc-204")  # the manifest's assumed geometry
    rows = []
    for name in REAL_HEALTHY:
        entry = manifest[name]
        options = {} if name.startswith("uestc") else {"fs": entry["sampling_rate_hz"]}
        rec = read_recording(REAL / name, **options)
        rpm = float(entry["shaft_speed_rpm"])
        bearing = uestc if name.startswith("uestc") else get_bearing("skf-6205")
        cond = OperatingCondition.from_rpm(rpm, 0.0, radial_load=100.0)
        x = rec.data[0][: int(4 * rec.fs)]
        rows.append((name, rec.fs, rpm, signal_figures(x, rec.fs, bearing, cond)))
        sim = simulate(bearing, cond, None, duration=4.05, fs=rec.fs, rng=5)
        y = sim.casing_acceleration[0][int(0.05 * rec.fs):]
        rows.append(("  model, same bearing, speed and fs, 100 N", rec.fs, rpm,
                     signal_figures(y, rec.fs, bearing, cond)))
        paper = simulate(bearing, cond, None, duration=4.05, fs=rec.fs,
                         params=ModelParameters.paper(transfer_path=True), rng=5)
        y = paper.casing_acceleration[0][int(0.05 * rec.fs):]
        rows.append(("  paper formulation, same", rec.fs, rpm,
                     signal_figures(y, rec.fs, bearing, cond)))
    print("record | fs | rpm | kurtosis raw | band 0.1-0.45 fs | crest | envelope family "
          "over floor, max of 3 harmonics: BPFO, BPFI, 2BSF | SK 0.05-0.45 fs: median, max")
    for name, fs, rpm, f in rows:
        fam = ", ".join(f"{v:.1f}" for v in f["families"].values())
        print(f"{name} | {fs:g} | {rpm:g} | {f['raw']:.2f} | {f['band']:.2f} | "
              f"{f['crest']:.1f} | {fam} | {f['sk_median']:.2f}, {f['sk_max']:.2f}")


CLI_ARGS = ["simulate", "--bearing", "nu1004", "--inner-rpm", "1000", "--outer-rpm", "-625",
            "--load-n", "300", "--fs", "50000", "--seed", "1", "-q"]
CLI_TARGET = 35e-3  # s of CPU per simulated second, end to end with the write (issue 14)
STARTUP_TARGET = 1.0  # s to the first kernel step, warm cache
RSS_TARGET = 400e6  # bytes, any duration


def run_cli(args, out):
    """Run ``cmtool *args -o out`` in a child pinned to one core; return (wall, CPU, RSS)."""
    cpu0 = sorted(os.sched_getaffinity(0))[0] if hasattr(os, "sched_getaffinity") else None
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "cmtool", *args, "-o", str(out), "--overwrite"], cwd=ROOT,
        env={**os.environ, "NUMBA_NUM_THREADS": "1"}, stdout=subprocess.DEVNULL,
        preexec_fn=(lambda: os.sched_setaffinity(0, {cpu0})) if cpu0 is not None else None)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"cmtool {' '.join(args)} failed")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024


def first_step_in_fresh_process(paper):
    """Seconds from the interpreter's start to the first kernel step of ``cmtool simulate``
    (a 1 ms healthy run's start-up: the process's time less that of its kernel)."""
    code = (
        "import sys, time; t0 = time.perf_counter();"
        f"sys.path.insert(0, {str(ROOT)!r});"
        "import cmtool.model._simulate as s;"
        "real = s._Run.blocks\n"
        "def blocks(self):\n"
        "    print(time.perf_counter() - t0, flush=True); yield from real(self)\n"
        "s._Run.blocks = blocks\n"
        "from cmtool.cli import main;"
        f"main({[*CLI_ARGS, '--duration-s', '0.001', *(['--paper'] if paper else [])]!r}"
        " + ['-o', sys.argv[1], '--overwrite'])"
    )
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([sys.executable, "-c", code, f"{tmp}/s.h5"], capture_output=True,
                             text=True, check=True, env={**os.environ, "NUMBA_NUM_THREADS": "1"})
    return float(out.stdout.split()[0])


def stream_study(quick):
    """Issue 14: CLI against in-process, start-up, RSS and time against duration."""
    import tempfile

    from cmtool.io import write_stream
    from cmtool.model import simulate_stream

    ok = True
    print("cmtool simulate -o (NU1004, 1000/-625 rpm, 300 N, 50 kHz, healthy, seed 1, one "
          f"core); load average {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "s.h5"
        for paper in (False, True):
            name = "paper's contact (--paper)" if paper else "default"
            extra = ["--paper"] if paper else []
            startup = min(first_step_in_fresh_process(paper) for _ in range(3))
            short = min(run_cli([*CLI_ARGS, "--duration-s", "0.001", *extra], out)[1]
                        for _ in range(3))
            d = 10.0 if quick else 60.0
            wall, cpu, rss = run_cli([*CLI_ARGS, "--duration-s", str(d), *extra], out)
            per = (cpu - short) / d
            cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
            params = ModelParameters.paper(transfer_path=True, slip=0.01) if paper else None
            if hasattr(os, "sched_setaffinity"):
                os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
            write_stream(simulate_stream(BEARING, cond, duration=0.01, fs=FS, params=params,
                                         rng=1), out, overwrite=True)  # load the kernels
            c0 = time.process_time()
            write_stream(simulate_stream(BEARING, cond, duration=d, fs=FS, params=params,
                                         rng=1), out, overwrite=True)
            inproc = (time.process_time() - c0) / d
            print(f"  {name}: {d:g} s: CLI {per * 1e3:.1f} ms CPU per simulated second "
                  f"(start-up {short:.2f} s CPU subtracted; wall {wall:.1f} s), in-process "
                  f"simulate_stream + write_stream {inproc * 1e3:.1f} ms: CLI/in-process "
                  f"{per / inproc:.2f}; start-up to the first kernel step {startup:.2f} s; "
                  f"peak RSS {rss / 1e6:.0f} MB")
            if not paper:
                ok &= per <= CLI_TARGET and startup <= STARTUP_TARGET
        print(f"  targets: CLI <= {CLI_TARGET * 1e3:.0f} ms per simulated second, start-up <= "
              f"{STARTUP_TARGET:g} s (default model)")
        durations = (10.0, 60.0, 120.0) if quick else (60.0, 600.0, 3600.0)
        print("  RSS and time against duration (default model, CLI with -o):")
        short = min(run_cli([*CLI_ARGS, "--duration-s", "0.001"], out)[1] for _ in range(3))
        costs = []
        for d in durations:
            wall, cpu, rss = run_cli([*CLI_ARGS, "--duration-s", str(d)], out)
            costs.append((cpu - short) / d)
            ok &= rss <= RSS_TARGET
            print(f"    {d:6.0f} s: wall {wall:7.1f} s, CPU {cpu:7.1f} s ({costs[-1] * 1e3:.1f} ms "
                  f"per simulated second, start-up subtracted), peak RSS {rss / 1e6:.0f} MB, "
                  f"file {out.stat().st_size / 1e6:.0f} MB")
        spread = max(costs) / min(costs)
        ok &= spread <= 1.15
        print(f"    target: RSS <= {RSS_TARGET / 1e6:.0f} MB at every duration; cost per "
              f"simulated second within 15 % across them (here {spread:.2f}x)")
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    ap.add_argument("--sr-study", action="store_true", help="print the SR amplitude study")
    ap.add_argument("--cause", action="store_true",
                    help="print the evidence on the paper formulation's healthy spikes")
    ap.add_argument("--grid", action="store_true", help="print the kurtosis grid of issue 15")
    ap.add_argument("--real", action="store_true",
                    help="compare the healthy model with the real healthy records")
    ap.add_argument("--stream", action="store_true",
                    help="cmtool simulate -o: CLI against in-process, start-up, RSS and time "
                         "for 60, 600 and 3600 s (--quick: 10, 60, 120 s)")
    args = ap.parse_args()
    if args.sr_study:
        sr_study()
        return 0
    if args.cause:
        cause_study()
        return 0
    if args.grid:
        grid_study()
        return 0
    if args.real:
        real_study()
        return 0
    if args.stream:
        return 0 if stream_study(args.quick) else 1
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    repeat = 3 if args.quick else 7
    duration = 1.0

    def full(d=duration, params=PARAMS):
        return lambda: simulate(BEARING, CONDITION, DEFECT, duration=d, fs=FS, params=params,
                                rng=1)

    runs = {"kernel, default": kernel_only(duration, PARAMS),
            "kernel, paper": kernel_only(duration, PAPER),
            "simulate(), default": full(), "simulate(), paper": full(params=PAPER)}
    for fn in runs.values():
        fn()  # compile / load the cache
    cpu = {k: v / duration for k, v in interleaved(runs, repeat).items()}
    res = simulate(BEARING, CONDITION, DEFECT, duration=0.1, fs=FS, params=PARAMS, rng=1)
    old = simulate(BEARING, CONDITION, DEFECT, duration=0.1, fs=FS, params=PAPER, rng=1)
    print(f"NU1004, outer-race defect, 1000/-625 rpm, 300 N, dt = {DT * 1e6:g} us, "
          f"fs = {FS:g} Hz, one core, CPU time (best of {repeat}, taken in turn); Newton "
          f"iterations per step {res.newton_iterations:.2f} (default), "
          f"{old.newton_iterations:.2f} (paper)")
    for what in ("kernel", "simulate()"):
        a, b = cpu[f"{what}, default"], cpu[f"{what}, paper"]
        print(f"  {what:10s}: default {a * 1e3:6.1f} ms, paper formulation {b * 1e3:6.1f} ms "
              f"per simulated second: {a / b:.2f}x")
    ratio = cpu["simulate(), default"] / cpu["simulate(), paper"]
    print(f"  target: the default at most {TARGET_RATIO:.2f}x the paper formulation per "
          f"simulated second end to end: {'met' if ratio <= TARGET_RATIO else 'MISSED'} "
          f"({ratio:.2f}x)")
    print(f"  load average during the run: {os.getloadavg()[0]:.2f} "
          f"(other processes share the core when it exceeds ~{os.cpu_count() or 1})")
    base_d = 0.02 if args.quick else 0.05
    b_run = solve_ivp_baseline(base_d)
    best_of(b_run, 1)
    c_base = best_of.cpu / base_d
    c_full = cpu["simulate(), paper"]
    print(f"  solve_ivp LSODA (compiled RHS, paper contact, {base_d} s, scaled): "
          f"CPU {c_base * 1e3:.0f} ms per simulated second -> simulate() with the same "
          f"contact is {c_base / c_full:.0f}x faster")
    imp, first = first_call_in_fresh_process()
    print(f"  fresh process, warm cache: import {imp * 1e3:.0f} ms, first simulate() call "
          f"{first * 1e3:.0f} ms")
    print("  cost against duration (simulate(), default, end to end):")
    durations = (0.25, 0.5, 1.0) if args.quick else (0.5, 1.0, 2.0, 4.0)
    costs = []
    for d in durations:
        c = best_of(full(d), max(1, repeat - 4))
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
    return 0 if ratio <= TARGET_RATIO else 1


if __name__ == "__main__":
    sys.exit(main())

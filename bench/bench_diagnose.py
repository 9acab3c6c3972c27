"""Benchmarks and accuracy study of ``cmtool.diagnose`` (prints its figures).

Usage (from the repository root)::

    python bench/bench_diagnose.py --speed          # 10 s, 2 ch, 51.2 kHz on one core
    python bench/bench_diagnose.py --memory         # 1-hour recording, peak memory
    python bench/bench_diagnose.py --batch          # 100 files, 2 workers vs 1
    python bench/bench_diagnose.py --accuracy       # the issue's grid: confusion matrix, MAE
    python bench/bench_diagnose.py --calibration    # the width's calibration set (own seeds)
    python bench/bench_diagnose.py --all

Every recording is simulated here with the model (seeds from 20_261_213 on; the
optional classifier is trained on seeds 1_000_000-1_999_999), so nothing is
downloaded. Threads of numpy/numba are limited to one for ``--speed``.
"""

from __future__ import annotations

import os
import sys

if "--speed" in sys.argv or "--all" in sys.argv:  # one core, set before numpy loads
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                "NUMBA_NUM_THREADS"):
        os.environ.setdefault(var, "1")

import argparse
import itertools
import json
import subprocess
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cmtool import OperatingCondition, example_bearing  # noqa: E402
from cmtool.model import LocalizedDefect, ModelParameters, simulate  # noqa: E402

SPEEDS_RPM = {"co": (1000.0, 625.0), "counter": (1000.0, -625.0), "stationary": (1000.0, 0.0)}
FAULTS = ("healthy", "inner_race", "outer_race", "rolling_element")
SEED0 = 20_261_213


def simulated(fault, rotation, width_mm, load, snr_db, seed, duration, fs=51_200.0):
    inner, outer = SPEEDS_RPM[rotation]
    cond = OperatingCondition.from_rpm(inner, outer, radial_load=load)
    defect = None if fault == "healthy" else LocalizedDefect(location=fault,
                                                              width=width_mm * 1e-3)
    return simulate(example_bearing(), cond, defect, duration=duration, fs=fs,
                    params=ModelParameters(snr_db=snr_db), rng=seed).to_recording()


# --- speed -----------------------------------------------------------------------------

def bench_speed(repeats: int = 5) -> None:
    from cmtool.diagnose import diagnose
    from cmtool.dsp import envelope_spectrum

    rec = simulated("outer_race", "stationary", 0.5, 300.0, 0.0, SEED0, 10.0)
    t0 = time.perf_counter()
    diagnose(rec)
    warm = time.perf_counter() - t0
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = diagnose(rec)
        times.append(time.perf_counter() - t0)
    base = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for name in rec.channel_names:
            envelope_spectrum(rec.channel_si(name), rec.fs, band=(2000.0, 12000.0))
        base.append(time.perf_counter() - t0)
    med, bmed = float(np.median(times)), float(np.median(base))
    print(f"speed: 10 s x 2 ch x 51.2 kHz: first call {warm:.2f} s (model references, "
          f"compilation), then median {med:.3f} s over {repeats} (min {min(times):.3f}); "
          f"target <= 0.5 s; verdict {res.fault}")
    print(f"       baseline (one band-passed envelope spectrum per channel) {bmed:.3f} s; "
          f"ratio {med / bmed:.1f}")


# --- memory ----------------------------------------------------------------------------

def _write_long(path: Path, hours: float) -> None:
    import h5py

    from cmtool.io import write_recording

    block = simulated("outer_race", "stationary", 0.5, 300.0, 0.0, SEED0 + 1, 10.0)
    write_recording(block, path)
    n_block = block.n_samples
    n_total = int(hours * 3600 * block.fs)
    rng = np.random.default_rng(0)
    with h5py.File(path, "r+") as f:
        attrs = dict(f["data"].attrs)
        del f["data"]
        ds = f.create_dataset("data", shape=(2, n_total), dtype="float32",
                              chunks=(1, 1 << 18))
        for k, v in attrs.items():
            ds.attrs[k] = v
        if "truth" in f:
            del f["truth"]  # a long field recording: no ground truth, no model path
        data = np.asarray(block.data, dtype=np.float32)
        scale = float(np.std(data))
        for a in range(0, n_total, n_block):
            b = min(n_total, a + n_block)
            noise = rng.normal(0.0, 0.3 * scale, (2, b - a)).astype(np.float32)
            ds[:, a:b] = data[:, : b - a] + noise


def bench_memory(hours: float = 1.0) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "long.h5"
        t0 = time.perf_counter()
        _write_long(path, hours)
        size = path.stat().st_size / 2**30
        print(f"memory: wrote a {hours:g} h, 2 ch, 51.2 kHz file ({size:.2f} GiB) in "
              f"{time.perf_counter() - t0:.0f} s")
        code = (f"import resource, time, json, sys; sys.path.insert(0, {str(REPO)!r})\n"
                "from cmtool.diagnose import diagnose\n"
                f"t = time.perf_counter(); r = diagnose({str(path)!r})\n"
                "print(json.dumps({'s': time.perf_counter() - t, 'fault': str(r.fault),"
                " 'rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"memory: diagnose() of the {hours:g} h file: peak RSS {r['rss_mb']:.0f} MB "
              f"(target < 1024 MB), {r['s']:.0f} s, verdict {r['fault']}")


# --- batch -----------------------------------------------------------------------------

def bench_batch(n_files: int = 100, duration: float = 5.0) -> None:
    from cmtool.cli import main
    from cmtool.io import write_recording

    with tempfile.TemporaryDirectory() as tmp:
        files = []
        for i in range(n_files):
            fault = FAULTS[i % 4]
            rec = simulated(fault, "stationary", 0.5, 300.0, 5.0, SEED0 + 100 + i, duration)
            p = Path(tmp) / f"rec{i:03d}_{fault}.h5"
            write_recording(rec, p)
            files.append(str(p))
        rates = {}
        for jobs in (1, 2):
            t0 = time.perf_counter()
            with open(os.devnull, "w") as null:
                old, sys.stdout = sys.stdout, null
                try:
                    code = main(["diagnose", *files, "--json", "--jobs", str(jobs), "-q"])
                finally:
                    sys.stdout = old
            dt = time.perf_counter() - t0
            rates[jobs] = n_files / dt
            print(f"batch: {n_files} files of {duration:g} s with --jobs {jobs}: {dt:.1f} s, "
                  f"{rates[jobs]:.2f} files/s (exit {code})")
        print(f"batch: speed-up of 2 workers over 1: {rates[2] / rates[1]:.2f}")


# --- accuracy --------------------------------------------------------------------------

def grid(full: bool = True):
    """The issue's grid: faults x rotation x width x load x SNR (slip 1 %, model default).

    The widths lie half-way between neighbouring reference widths of the severity
    estimator (its least favourable places), so the grid does not test the
    references against themselves.
    """
    widths = (0.136, 0.27, 0.535, 1.06, 1.935) if full else (0.27, 1.06)
    loads = (100.0, 300.0, 500.0) if full else (300.0,)
    snrs = (10.0, 2.5, -5.0) if full else (10.0, -5.0)
    cases = []
    seed = SEED0 + 10_000
    for rotation, load in itertools.product(SPEEDS_RPM, loads):
        for fault in FAULTS:
            for width, snr in itertools.product(widths if fault != "healthy" else (0.0,),
                                                snrs):
                seed += 1
                cases.append((fault, rotation, width, load, snr, seed))
    return cases


def _run_case(case, duration=4.0):
    from cmtool.diagnose import diagnose

    fault, rotation, width, load, snr, seed = case
    rec = simulated(fault, rotation, width, load, snr, seed, duration)
    res = diagnose(rec)
    return case, str(res.fault), res.severity.defect_width_mm, res.severity.width_uncertainty_mm


def run_accuracy(full: bool = True, workers: int = 2, duration: float = 4.0):
    """Diagnose the grid; return (rows, confusion, accuracy, mae)."""
    cases = grid(full)
    # cases of one condition run in one worker so that the model references are reused
    with ProcessPoolExecutor(workers) as pool:
        rows = list(pool.map(_run_case, cases, [duration] * len(cases), chunksize=8))
    labels = [*FAULTS, "inconclusive"]
    conf = np.zeros((4, 5), dtype=int)
    errs = []
    for (fault, *_rest), got, width, _sigma in rows:
        conf[FAULTS.index(fault), labels.index(got)] += 1
        if fault != "healthy" and got == fault and width is not None:
            errs.append(abs(width - _rest[1]))
    acc = float(np.trace(conf[:, :4]) / conf.sum())
    mae = float(np.mean(errs)) if errs else float("nan")
    return rows, conf, acc, mae, len(errs)


def calibration_cases(per_case: int = 40, seed0: int = 3_000_000):
    """Random widths 0.1-2 mm, loads, SNR -5..+10 dB; seeds 3_000_000 on (the width's own set).

    These are the seeds the width estimator's constants were chosen on (never
    the grid's): a check of its calibration, not an independent evaluation.
    """
    cases = []
    for idx, (rotation, fault) in enumerate(itertools.product(
            SPEEDS_RPM, ("inner_race", "outer_race", "rolling_element"))):
        rng = np.random.default_rng(seed0 + idx)
        for i in range(per_case):
            width = float(np.exp(rng.uniform(np.log(0.1), np.log(2.0))))
            load = float(rng.choice([100.0, 300.0, 500.0]))
            snr = float(rng.uniform(-5.0, 10.0))
            cases.append((fault, rotation, width, load, snr, seed0 + 1000 * idx + i))
    return cases


def bench_calibration(per_case: int = 40) -> None:
    t0 = time.perf_counter()
    cases = calibration_cases(per_case)
    with ProcessPoolExecutor(2) as pool:
        rows = list(pool.map(_run_case, cases, [4.0] * len(cases), chunksize=8))
    ok = [(abs(w - c[2]), s) for c, got, w, s in rows if got == c[0] and w is not None]
    err = np.array([e for e, _ in ok])
    sig = np.array([s for _, s in ok])
    print(f"calibration set: {len(rows)} recordings (seeds from 3_000_000), "
          f"{time.perf_counter() - t0:.0f} s; {len(ok)} correctly classified with a width: "
          f"MAE {err.mean():.3f} mm, error within 1 sigma {np.mean(err <= sig) * 100:.0f} %, "
          f"within 2 sigma {np.mean(err <= 2 * sig) * 100:.0f} %")


def bench_accuracy(full: bool = True) -> None:
    t0 = time.perf_counter()
    rows, conf, acc, mae, n_w = run_accuracy(full)
    labels = [*FAULTS, "inconclusive"]
    print(f"accuracy: {len(rows)} simulated recordings (4 s, 51.2 kHz, slip 1 %), "
          f"{time.perf_counter() - t0:.0f} s")
    print("confusion matrix (rows: truth, columns: verdict)")
    print(" " * 17 + "".join(f"{c[:12]:>14s}" for c in labels))
    for i, f in enumerate(FAULTS):
        print(f"{f:17s}" + "".join(f"{v:14d}" for v in conf[i]))
    print(f"fault accuracy {acc * 100:.1f} % (target >= 97 %); width MAE {mae:.3f} mm over "
          f"{n_w} correctly classified faults (target <= 0.15 mm)")
    inside = [(abs(w - width) <= s, abs(w - width) <= 2 * s)
              for (fault, _r, width, *_), got, w, s in rows
              if fault != "healthy" and got == fault and w is not None and s is not None]
    if inside:
        cov = np.mean(inside, axis=0) * 100
        print(f"width uncertainty: the error is within 1 sigma for {cov[0]:.0f} % and within "
              f"2 sigma for {cov[1]:.0f} % of them")
    by = {}
    for (fault, rotation, width, _load, _snr, _), got, w, _s in rows:
        key = (fault, rotation)
        ok, err = by.get(key, (0, []))
        by[key] = (ok + (got == fault), err + ([abs(w - width)] if w is not None and
                                                  got == fault else []))
    for (fault, rotation), (ok, err) in sorted(by.items()):
        n = sum(1 for r in rows if r[0][0] == fault and r[0][1] == rotation)
        e = f"{np.mean(err):.2f} mm" if err else "-"
        print(f"  {fault:16s} {rotation:10s} {ok:3d}/{n:3d} right, width MAE {e}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", action="store_true")
    ap.add_argument("--memory", action="store_true")
    ap.add_argument("--hours", type=float, default=1.0)
    ap.add_argument("--batch", action="store_true")
    ap.add_argument("--accuracy", action="store_true")
    ap.add_argument("--quick", action="store_true", help="a small accuracy grid")
    ap.add_argument("--calibration", action="store_true",
                    help="the width estimator's calibration set (seeds 3_000_000 on)")
    ap.add_argument("--all", action="store_true")
    a = ap.parse_args(argv)
    if a.speed or a.all:
        bench_speed()
    if a.batch or a.all:
        bench_batch()
    if a.accuracy or a.all:
        bench_accuracy(full=not a.quick)
    if a.calibration:
        bench_calibration()
    if a.memory or a.all:
        bench_memory(a.hours)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

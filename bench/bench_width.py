"""The defect width from the entry-to-impact time: accuracy and cost (prints its figures).

Usage (from the repository root)::

    python bench/bench_width.py --model [--per-cell 2]     # robustness cases, dynamic model
    python bench/bench_width.py --impulses [--per-cell 2]  # robustness cases, impulse trains
    python bench/bench_width.py --real                     # ../shared/data/real, known sizes
    python bench/bench_width.py --speed                    # 10 s, 51.2 kHz channel
    python bench/bench_width.py --all

The robustness cases are the benchmark seeds of ``bench/robustness.py``
(``robustness.SEEDS``), which nothing was developed or tuned on; every case
goes through :func:`cmtool.diagnose.diagnose`, and only the defects it
classified right are scored. For each claimed width: the error against the
truth, and whether the truth is within one and two sigma. The claimed width
is ``B = v dt`` (the element leaves the defect at its far edge, as in both
generators of this repository); each table also prints the same delays read
as ``B = 2 v dt``, the rigid-element bound of a deep defect
(:mod:`cmtool.diagnose._width`), to tell the delay's error from the relation's.

Targets (issue 11): width MAE <= 0.15 mm where a width is claimed, the truth
within 2 sigma for about 95 % of the claims, the width step <= 20 ms of CPU for
a 10 s, 51.2 kHz channel. The script exits with 1 when a target is missed.
"""

from __future__ import annotations

import os
import sys

if "--speed" in sys.argv or "--all" in sys.argv:  # one core, set before numpy loads
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                "NUMBA_NUM_THREADS"):
        os.environ.setdefault(var, "1")

import argparse
import re
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "bench"))

MAE_TARGET_MM = 0.15
COVERAGE_TARGET = 0.90  # within 2 sigma (95 % expected; 0.90 leaves room for ~100 claims)
SPEED_TARGET_S = 0.020


# --- robustness cases ------------------------------------------------------------------

def _one_case(case):
    """Diagnose one robustness case; the severity and the truth."""
    from cmtool.diagnose import diagnose

    import robustness

    res = diagnose(robustness.recording(case))
    s = res.severity
    return {"fault": case.fault, "got": str(res.fault), "rotation": case.rotation,
            "length": case.length, "fs": case.fs, "true_mm": case.width_mm,
            "width_mm": s.defect_width_mm, "sigma_mm": s.width_uncertainty_mm,
            "resolvable_mm": s.resolvable_mm, "note": s.note}


def _score(rows: list[dict], factor: float = 1.0) -> dict:
    """Figures of the claimed widths (``factor`` scales width and sigma)."""
    claimed = [r for r in rows if r["width_mm"] is not None]
    out = {"defects": len(rows), "claimed": len(claimed)}
    if claimed:
        err = np.array([factor * r["width_mm"] - r["true_mm"] for r in claimed])
        sig = np.array([factor * r["sigma_mm"] for r in claimed])
        out.update(mae=float(np.mean(np.abs(err))), median=float(np.median(np.abs(err))),
                   bias=float(np.median(err)), in1=float(np.mean(np.abs(err) <= sig)),
                   in2=float(np.mean(np.abs(err) <= 2 * sig)))
    return out


def _line(name: str, sc: dict) -> str:
    if not sc["claimed"]:
        return f"  {name:34s} no width claimed of {sc['defects']} defects"
    return (f"  {name:34s} widths {sc['claimed']:3d}/{sc['defects']:3d} "
            f"({sc['claimed'] / max(sc['defects'], 1):4.0%})  MAE {sc['mae']:.3f} mm  "
            f"median |err| {sc['median']:.3f} mm  median err {sc['bias']:+.3f} mm  "
            f"within 1 sigma {sc['in1']:4.0%}  2 sigma {sc['in2']:4.0%}")


def bench_robustness(generator: str, per_cell: int, jobs: int) -> bool:
    import robustness

    cases = [c for c in robustness.cases(generator, per_cell) if c.fault != "healthy"]
    t0 = time.perf_counter()
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:
            rows = list(pool.map(_one_case, cases, chunksize=2))
    else:
        rows = [_one_case(c) for c in cases]
    right = [r for r in rows if r["got"] == r["fault"]]
    print(f"{generator}: {len(cases)} defective benchmark cases (robustness.SEEDS, "
          f"{per_cell} per cell), {len(right)} classified right, "
          f"{time.perf_counter() - t0:.0f} s")
    sc = _score(right)
    print(_line("claimed width (B = v dt)", sc))
    print(_line("the same delays read as B = 2 v dt", _score(right, 2.0)))
    for key, values in (("fault", robustness.CLASSES[1:]), ("rotation", robustness.ROTATIONS),
                        ("length", robustness.LENGTHS)):
        for v in values:
            sub = [r for r in right if r[key] == v]
            if sub:
                print(_line(f"  {key} {v}", _score(sub)))
    silent = [r for r in right if r["width_mm"] is None]
    reasons: dict[str, int] = {}
    for r in silent:
        why = r["note"].split(";")[0].removeprefix("no width: ")
        why = re.sub(r"\d+(\.\d+)?", "N", why)
        reasons[why] = reasons.get(why, 0) + 1
    print("  why no width:", "; ".join(f"{k} ({v})" for k, v in
                                       sorted(reasons.items(), key=lambda kv: -kv[1])))
    ok = bool(sc["claimed"]) and sc["mae"] <= MAE_TARGET_MM and sc["in2"] >= COVERAGE_TARGET
    print(f"  target: MAE <= {MAE_TARGET_MM} mm and within 2 sigma >= {COVERAGE_TARGET:.0%}: "
          f"{'met' if ok else 'MISSED'}")
    return ok


# --- real recordings -------------------------------------------------------------------

def bench_real() -> None:
    from cmtool.diagnose import diagnose

    import real_data

    if not real_data.available():
        if real_data.EXPLICIT:  # a folder the user named must be there
            raise SystemExit(f"CMTOOL_REAL_DATA={real_data.ROOT} holds no MANIFEST.json")
        print(f"real: {real_data.ROOT} not found; skipped")
        return
    try:
        records = real_data.records()
    except real_data.ManifestError as exc:
        raise SystemExit(str(exc)) from None
    print("real recordings with a documented defect size (no constant was chosen on them):")
    print(f"  {'file':34s} {'label':16s} {'verdict':16s} {'true':>6s} {'width':>13s} "
          f"{'limit':>6s}  note")
    for r in records:
        if r.label == "healthy" or (r.size_mm is None and not r.problem):
            continue
        try:
            res = diagnose(real_data.recording(r))
        except (OSError, ValueError) as exc:  # RecordingError too: the others run on
            print(f"  {r.file[:34]:34s} not read: {exc}")
            continue
        s = res.severity
        width = (f"{s.defect_width_mm:.2f}+-{s.width_uncertainty_mm:.2f}"
                 if s.defect_width_mm is not None else "-")
        limit = f"{s.resolvable_mm:.2f}" if s.resolvable_mm is not None else "-"
        note = s.note.split(";")[0][:90]
        print(f"  {r.file[:34]:34s} {r.label:16s} {str(res.fault):16s} "
              f"{r.size_mm:6.2f} {width:>13s} {limit:>6s}  {note}")


# --- speed -----------------------------------------------------------------------------

def bench_speed(repeats: int = 10) -> bool:
    from scipy import fft

    from cmtool import OperatingCondition, fault_frequencies, get_bearing
    from cmtool.diagnose import diagnose
    from cmtool.diagnose._width import contact_speed, estimate_width
    from cmtool.model import LocalizedDefect, ModelParameters, simulate

    bearing = get_bearing("nu1004")
    cond = OperatingCondition.from_rpm(1500.0, radial_load=300.0)
    sim = simulate(bearing, cond, LocalizedDefect(location="outer_race", width=1.0e-3),
                   duration=10.0, fs=51_200.0, params=ModelParameters(snr_db=10.0),
                   rng=20_261_213)
    rec = sim.to_recording()
    res = diagnose(rec)
    ev = next(e for e in res.evidence if e.fault == "outer_race")
    ff = fault_frequencies(bearing, cond)
    y = np.asarray(rec.data[0], dtype=np.float64)
    args = (y, rec.fs, ev.band_hz, 1.0 / (ev.scale * ev.expected_hz),
            contact_speed("outer_race", bearing, ff))

    def run():
        return estimate_width(*args, element_diameter=bearing.element_diameter)

    est = run()
    times, base = [], []
    for _ in range(repeats):
        t0 = time.process_time()
        run()
        times.append(time.process_time() - t0)
        t0 = time.process_time()
        fft.rfft(y)
        base.append(time.process_time() - t0)
    med, bmed = float(np.median(times)), float(np.median(base))
    load = Path("/proc/loadavg").read_text().split()[:3] if Path("/proc/loadavg").exists() \
        else ["?"]
    ok = med <= SPEED_TARGET_S
    print(f"speed: width step of a 10 s, 51.2 kHz channel (model, outer race 1 mm, "
          f"verdict {res.fault}): median {med * 1e3:.1f} ms CPU over {repeats} "
          f"(min {min(times) * 1e3:.1f}); target <= {SPEED_TARGET_S * 1e3:.0f} ms: "
          f"{'met' if ok else 'MISSED'}")
    print(f"       baseline: one float64 rFFT of the channel {bmed * 1e3:.1f} ms CPU; "
          f"ratio {med / bmed:.1f}; load average {' '.join(load)}; width "
          f"{'-' if est.width is None else f'{est.width * 1e3:.2f} mm'}")
    return ok


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name in ("model", "impulses", "real", "speed", "all"):
        p.add_argument(f"--{name}", action="store_true")
    p.add_argument("--per-cell", type=int, default=2,
                   help="cases per rotation x length x class cell (default 2)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    a = p.parse_args(argv)
    if not any((a.model, a.impulses, a.real, a.speed, a.all)):
        p.error("choose at least one of --model, --impulses, --real, --speed, --all")
    ok = True
    if a.model or a.all:
        ok &= bench_robustness("model", a.per_cell, a.jobs)
    if a.impulses or a.all:
        ok &= bench_robustness("impulses", a.per_cell, a.jobs)
    if a.real or a.all:
        bench_real()
    if a.speed or a.all:
        ok &= bench_speed()
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())

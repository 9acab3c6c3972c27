"""Benchmark of dataset generation: throughput, 1 -> 2 worker scaling, peak memory.

Run from the repository root::

    python bench/bench_dataset.py            # full run (about a minute on 2 cores)
    python bench/bench_dataset.py --quick    # fewer samples

Figures printed:

- one-second 50 kHz NU1004 recordings per second of wall time with 1 worker (in
  process) and with 2 worker processes (target >= 25/s on this 2-core machine);
- the scaling efficiency from 1 to 2 workers, rate_2 / (2 rate_1) (target >= 80 %), and
  the same in CPU time per recording, which other work on a shared machine does not skew;
- the baseline: the model alone (simulate + to_recording, no files) in this process,
  and the dataset machinery's overhead against it;
- peak resident memory of the driver and of the busiest worker for two dataset sizes
  (each run in a fresh process); it must not grow with the number of samples;
- the wall time of ``cmtool dataset examples/dataset.toml --jobs 2`` in a fresh process
  (start-up included), which examples/dataset.toml and docs/dataset.md say is well
  under a minute on two cores.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def spec(n: int, per_shard: int = 4, seed: int = 1) -> dict:
    """``n`` one-second 50 kHz NU1004 recordings, every fault type, noise and slip."""
    return {
        "dataset": {"name": f"bench-{n}", "seed": seed, "sampling": "lhs", "count": n,
                    "duration_s": 1.0, "fs_hz": 50_000, "samples_per_shard": per_shard},
        "parameters": {
            "bearing": "nu1004",
            "fault_type": ["none", "inner_race", "outer_race", "rolling_element"],
            "fault_size_mm": {"min": 0.2, "max": 1.0},
            "inner_rpm": {"min": 800, "max": 1500},
            "outer_rpm": {"min": 300, "max": 700},
            "rotation": ["co-rotation", "counter-rotation", "stationary outer race"],
            "load_n": {"min": 100, "max": 400},
            "snr_db": {"min": 5, "max": 30},
        },
    }


def _rss_mib(who: int) -> float:
    return resource.getrusage(who).ru_maxrss / 1024.0  # Linux: kilobytes


def child(n: int, jobs: int) -> None:
    """Generate ``n`` samples with ``jobs`` workers; print JSON figures (fresh process)."""
    from cmtool.dataset import generate_dataset

    with tempfile.TemporaryDirectory() as tmp:
        result = generate_dataset(spec(n), Path(tmp) / "out", jobs=jobs)
        size = sum(p.stat().st_size for p in (Path(tmp) / "out").iterdir())
    print(json.dumps({
        "n": n, "jobs": jobs, "rate": result.samples_per_second, "elapsed": result.elapsed_s,
        "steady": result.computed_samples / result.busy_s * result.n_workers,
        "cpu_per_sample": result.cpu_s / result.computed_samples,
        "driver_mib": _rss_mib(resource.RUSAGE_SELF),
        "worker_mib": _rss_mib(resource.RUSAGE_CHILDREN), "bytes": size,
    }))


def run_child(n: int, jobs: int) -> dict:
    out = subprocess.run([sys.executable, __file__, "--child", str(n), str(jobs)],
                         check=True, capture_output=True, text=True, cwd=REPO)
    return json.loads(out.stdout.strip().splitlines()[-1])


def baseline(n: int, m: int) -> tuple[float, float]:
    """The model alone in this process: recordings per second, no files.

    It simulates the first ``m`` samples of the same n-sample design as the
    dataset runs (a Latin hypercube spreads them over the whole design).
    """
    from cmtool.dataset import load_spec
    from cmtool.dataset._simulate import simulate_sample

    s = load_spec(spec(n))
    bearing = s.bearings["nu1004"]
    simulate_sample(s.samples[0], bearing, duration=s.duration, fs=s.fs)  # compile / load
    start, cpu = time.perf_counter(), time.process_time()
    for sample in s.samples[:m]:
        simulate_sample(sample, bearing, duration=s.duration, fs=s.fs)
    return m / (time.perf_counter() - start), (time.process_time() - cpu) / m


def example_spec_seconds() -> float:
    """Wall time of ``cmtool dataset examples/dataset.toml --jobs 2`` in a fresh process."""
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "cmtool", "dataset",
                        str(REPO / "examples" / "dataset.toml"), "-o", str(Path(tmp) / "ex"),
                        "--jobs", "2", "-q"], check=True, cwd=REPO)
        return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer samples")
    parser.add_argument("--child", nargs=2, type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(*args.child)
        return
    n = 32 if args.quick else 128
    import os

    print(f"cores: {os.cpu_count()}; load average before: "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} (other work on the machine "
          "slows every figure)")
    print(f"samples of 1.0 s at 50 kHz, NU1004, mixed faults and rotation senses, "
          f"4 per shard, n = {n}")
    base, base_cpu = baseline(n, max(n // 4, 16))
    print(f"baseline, model alone in process:      {base:6.1f} recordings/s, "
          f"{1e3 * base_cpu:.1f} ms CPU each")
    run_child(8, 2)  # numba caches the kernel on disk; the first process may compile
    one = run_child(n, 1)
    two = run_child(n, 2)
    print(f"dataset, 1 worker (in process):        {one['rate']:6.1f} recordings/s "
          f"({one['rate'] / base:.2f} x baseline; in CPU time "
          f"{base_cpu / one['cpu_per_sample']:.2f} x)")
    print(f"dataset, 2 workers (processes):        {two['rate']:6.1f} recordings/s "
          f"(target >= 25/s); {two['steady']:.1f}/s without the workers' start-up")
    cpu1, cpu2 = 1e3 * one["cpu_per_sample"], 1e3 * two["cpu_per_sample"]
    print(f"CPU time per recording:                {cpu1:6.1f} ms with 1 worker, "
          f"{cpu2:.1f} ms with 2 (2 idle cores could do {2e3 / cpu2:.1f}/s)")
    eff = two["rate"] / (2.0 * one["rate"])
    steady = two["steady"] / (2.0 * one["steady"])
    print(f"scaling efficiency 1 -> 2 workers:     {100 * eff:6.1f} % wall time, "
          f"{100 * steady:.1f} % without start-up, {100 * cpu1 / cpu2:.1f} % in CPU time "
          "(target >= 80 %; wall figures need an otherwise idle machine)")
    print(f"storage: {two['bytes'] / n / 1e6:.2f} MB per recording (float32, gzip)")
    small, large = run_child(n // 4, 2), run_child(n, 2)
    for r in (small, large):
        print(f"peak RSS, n={r['n']:4d}, 2 workers: driver {r['driver_mib']:6.1f} MiB, "
              f"largest worker {r['worker_mib']:6.1f} MiB")
    growth = large["worker_mib"] / small["worker_mib"]
    print(f"worker peak memory ratio n={large['n']} / n={small['n']}: {growth:.2f} "
          "(1.00 = flat)")
    print(f"examples/dataset.toml, 2 workers:      {example_spec_seconds():6.1f} s wall, "
          "start-up included (documented: well under a minute)")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()

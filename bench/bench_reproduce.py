"""Run time of ``cmtool reproduce``: the quick and the full run.

Run from the repository root::

    python bench/bench_reproduce.py            # quick and full run (about 2 minutes on 2 cores)
    python bench/bench_reproduce.py --quick    # the quick run only

Figures printed, per run: wall time, the CPU time of this process and its
workers, the number of simulations and simulations per second of wall time.
The targets are those of the documentation (``docs/reproduce.md``): the quick
run in about 10 s and the full run in about a minute on 2 idle cores; the
wall time follows the load of the machine, the CPU time less so.
"""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cmtool.reproduce import ReproduceConfig, run_reproduction, write_report  # noqa: E402


def _cpu() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def run(name: str, config: ReproduceConfig, workers: int) -> None:
    """Run one reproduction with its report and figures, and print its figures."""
    with tempfile.TemporaryDirectory() as out:
        wall, cpu = time.perf_counter(), _cpu()
        result = run_reproduction(config, workers=workers)
        write_report(result, Path(out))
        wall, cpu = time.perf_counter() - wall, _cpu() - cpu
    print(f"{name:5s}: {wall:6.1f} s wall, {cpu:6.1f} s CPU, {result.n_simulations} simulations, "
          f"{result.n_simulations / wall:.2f} simulations/s ({workers} workers)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the quick run only")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    run("quick", ReproduceConfig.quick(), args.workers)
    if not args.quick:
        run("full", ReproduceConfig.full(), args.workers)


if __name__ == "__main__":
    main()

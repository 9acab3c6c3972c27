"""Benchmark of the command line's start-up: ``cmtool --help`` and ``cmtool frequencies``.

Run from the repository root::

    python bench/bench_cli_startup.py          # 9 runs of each command

Figures printed (median and best wall time of a fresh interpreter per run):

- the baseline: ``python -c pass`` and ``python -c "import cmtool"``, in the same process,
  which set what any command pays before cmtool does anything;
- ``cmtool --help`` and ``cmtool frequencies --bearing nu1004 --inner-rpm 1000
  --outer-rpm -625``: target <= 0.5 s each (median). Subcommands import their heavy
  parts (the diagnosis, numba kernels, Dask) only when they run, so ``--help`` stays light
  however many subcommands there are.

Each command runs once unmeasured first, with bytecode caching on (``PYTHONDONTWRITEBYTECODE``
removed from the children's environment): an installed cmtool starts from compiled modules,
and compiling every module at each start would be timed otherwise.

Exit code 1 when a target is missed. The load average is printed before and after: on a
shared machine a high load slows every figure alike; the same-process baseline shows it.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TARGET_S = 0.5
RUNS = 9


_ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def _time(argv: list[str]) -> tuple[float, float]:
    times = []
    for run in range(RUNS + 1):  # the first writes the bytecode, untimed
        start = time.perf_counter()
        subprocess.run(argv, cwd=REPO, env=_ENV, check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        if run:
            times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)


def _load() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "unknown"


def main() -> int:
    print(f"load average before: {_load()}")
    py = sys.executable
    rows = [
        ("python -c pass (baseline)", [py, "-c", "pass"], None),
        ("import cmtool (baseline)", [py, "-c", "import cmtool"], None),
        ("cmtool --help", [py, "-m", "cmtool", "--help"], TARGET_S),
        ("cmtool frequencies", [py, "-m", "cmtool", "frequencies", "--bearing", "nu1004",
                                "--inner-rpm", "1000", "--outer-rpm", "-625"], TARGET_S),
    ]
    missed = False
    for name, argv, target in rows:
        median, best = _time(argv)
        verdict = ""
        if target is not None:
            ok = median <= target
            missed |= not ok
            verdict = f"  target <= {target:.2f} s: {'met' if ok else 'MISSED'}"
        print(f"{name:30s} median {median:.3f} s, best {best:.3f} s{verdict}")
    print(f"load average after: {_load()}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())

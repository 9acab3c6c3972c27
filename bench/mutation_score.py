"""Mutation score per module, from the results of the last ``mutmut run``.

mutmut (``[tool.mutmut]`` in ``pyproject.toml``, ``docs/testing.md``) leaves one
``.meta`` file per mutated module under ``mutants/``; this script reads them and
prints, per module and per group (``bearing.py``, ``dsp/``, ``io/_hdf5.py``, the
diagnosis rules), how many mutants the tests killed. A timeout counts as killed
here (mutmut reports it apart); a mutant no test reaches, or one whose outcome mutmut calls
suspicious, counts as survived.

Target: at least 90 % killed in every group (issue 14); every survivor is listed
with the reason it is acceptable in ``docs/mutation-survivors.md``.
Exits 1 when a group misses the target, 2 when there are no results to read.
Run: ``mutmut run && python bench/mutation_score.py [--survivors]``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET = 0.90
GROUPS = {"bearing.py": "cmtool/bearing.py", "dsp/": "cmtool/dsp/",
          "io/_hdf5.py": "cmtool/io/_hdf5.py", "diagnosis rules": "cmtool/diagnose/_decision.py"}
# mutmut 3's result codes (mutmut.stats): the tests failed (1, 3), ran out of time, or a
# type check caught the mutant (37);
# anything else (0: they passed; 5, 33: no test covers it) is a survivor; None: not checked
KILLED = {1, 3, 36, -24, 24, 152, 255, 37}


def read_results(mutants: Path) -> dict[str, dict[str, int | None]]:
    """Exit code of every mutant, by module path (``cmtool/...py``)."""
    results = {}
    for meta in sorted(mutants.rglob("*.py.meta")):
        codes = json.loads(meta.read_text())["exit_code_by_key"]
        if codes:
            results[meta.relative_to(mutants).as_posix()[:-len(".meta")]] = codes
    return results


def tally(codes: dict[str, int | None]) -> Counter:
    c = Counter()
    for code in codes.values():
        if code is None:
            c["unchecked"] += 1
        elif code in KILLED:
            c["killed"] += 1
        else:  # survived, not covered, or an outcome mutmut calls suspicious
            c["survived"] += 1
    return c


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mutants", type=Path, default=ROOT / "mutants",
                        help="mutmut's working folder (default: mutants/ of the checkout)")
    parser.add_argument("--survivors", action="store_true", help="list the surviving mutants")
    args = parser.parse_args(argv)
    results = read_results(args.mutants)
    if not results:
        print(f"mutation_score: no mutmut results under {args.mutants}; run `mutmut run` first",
              file=sys.stderr)
        return 2
    print(f"{'module':34s} {'killed':>7s} {'of':>6s} {'score':>7s} {'unchecked':>9s}")
    for module, codes in results.items():
        c = tally(codes)
        checked = c["killed"] + c["survived"]
        score = f"{100 * c['killed'] / checked:6.1f}%" if checked else "      -"
        print(f"{module:34s} {c['killed']:7d} {checked:6d} {score} {c['unchecked']:9d}")
    print(f"\ntarget: at least {TARGET:.0%} killed in every group")
    missed = False
    for group, prefix in GROUPS.items():
        c = sum((tally(codes) for m, codes in results.items() if m.startswith(prefix)), Counter())
        checked = c["killed"] + c["survived"]
        if not checked or c["unchecked"]:
            print(f"{group:16s} incomplete: {c['unchecked']} of its mutants not checked")
            missed = True
            continue
        ok = c["killed"] / checked >= TARGET
        missed |= not ok
        print(f"{group:16s} {c['killed']:5d}/{checked:<5d} {100 * c['killed'] / checked:5.1f}%  "
              f"{'met' if ok else 'MISSED'}")
    if args.survivors:
        print()
        for codes in results.values():
            for name, code in codes.items():
                if code is not None and code not in KILLED:
                    print(name)
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())

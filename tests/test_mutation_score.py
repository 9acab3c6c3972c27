"""bench/mutation_score.py: the score per group and its exit code, on mutmut results."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "bench" / "mutation_score.py"
spec = importlib.util.spec_from_file_location("mutation_score", SCRIPT)
mutation_score = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mutation_score)


def write(mutants, module, codes):
    path = mutants / f"{module}.meta"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"exit_code_by_key": codes}))


def results(mutants, killed_in_dsp):
    # 10 mutants per group; the dsp group has `killed_in_dsp` of them killed
    for module in ("cmtool/bearing.py", "cmtool/io/_hdf5.py", "cmtool/diagnose/_decision.py"):
        write(mutants, module, {f"{module}_{i}": 1 for i in range(10)})
    codes = {f"a_{i}": (1 if i < killed_in_dsp else 0) for i in range(6)}
    write(mutants, "cmtool/dsp/_a.py", codes)
    write(mutants, "cmtool/dsp/_b.py", {f"b_{i}": (1 if i + 6 < killed_in_dsp else (5, 33)[i % 2])
                                        for i in range(4)})


@pytest.mark.parametrize(("killed", "status", "line"), [
    (9, 0, "dsp/ 9/10 90.0% met"),
    (8, 1, "dsp/ 8/10 80.0% MISSED"),
])
def test_each_group_is_scored_against_the_target(tmp_path, capsys, killed, status, line):
    results(tmp_path, killed)
    assert mutation_score.main(["--mutants", str(tmp_path), "--survivors"]) == status
    out = capsys.readouterr().out
    lines = [" ".join(row.split()) for row in out.splitlines()]
    assert line in lines
    assert "bearing.py 10/10 100.0% met" in lines
    survivors = [n for n in out.splitlines() if n.startswith(("a_", "b_"))]
    assert len(survivors) == 10 - killed  # a mutant no test reaches survives too


def test_unchecked_mutants_leave_the_group_incomplete(tmp_path, capsys):
    results(tmp_path, 10)
    write(tmp_path, "cmtool/dsp/_c.py", {"c_0": None})
    assert mutation_score.main(["--mutants", str(tmp_path)]) == 1
    assert "dsp/ incomplete: 1 of its mutants not checked" in \
        " ".join(capsys.readouterr().out.split())


def test_no_results_is_a_clear_error(tmp_path, capsys):
    assert mutation_score.main(["--mutants", str(tmp_path)]) == 2
    assert "run `mutmut run` first" in capsys.readouterr().err

"""``-q`` leaves warnings and errors only: the commands that write a file say nothing else."""

from __future__ import annotations

import pytest

from cmtool.cli import main


@pytest.mark.parametrize("quiet", [False, True])
def test_simulate_and_convert_are_silent_with_q(tmp_path, capsys, quiet):
    csv = tmp_path / "in.csv"
    csv.write_text("a\n" + "".join(f"{i % 7 - 3}\n" for i in range(2000)))
    runs = [["simulate", "--bearing", "nu1004", "--inner-rpm", "1000", "--load-n", "300",
             "--duration-s", "0.05", "-o", str(tmp_path / "sim.h5")],
            ["convert", str(csv), "--fs", "1000", "-o", str(tmp_path / "conv.h5")]]
    for argv in runs:
        assert main([*argv, *(["-q"] if quiet else [])]) == 0
        out, err = capsys.readouterr()
        assert (out == "") == quiet, out
        assert err == ""

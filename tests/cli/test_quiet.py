"""``-q``: no progress; commands that write a file say nothing else, the others their result."""

from __future__ import annotations

import shutil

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


@pytest.fixture
def two_recordings(tmp_path, sample_dir):
    folder = tmp_path / "pump"
    folder.mkdir()
    for name in ("healthy_co_rotation.h5", "outer_race_co_rotation.h5"):
        shutil.copy(sample_dir / name, folder / name)
    return folder


def test_trend_and_diagnose_print_their_result_with_q(two_recordings, capsys):
    # trend -q printed nothing at all: -q drops progress and notes, not the result
    files = sorted(str(p) for p in two_recordings.iterdir())
    for argv in (["trend", str(two_recordings), "--no-index", "--jobs", "1"],
                 ["diagnose", *files, "--jobs", "1", "--in-order"]):
        assert main(argv) == 0
        loud, _ = capsys.readouterr()
        assert main([*argv, "-q"]) == 0
        quiet, err = capsys.readouterr()
        assert quiet == loud and quiet.strip() and err == "", argv
    assert quiet.startswith(f"== {files[0]}\nVerdict: ")


def test_report_says_nothing_with_q_and_writes_its_file(two_recordings, capsys, tmp_path):
    out = tmp_path / "report.html"
    assert main(["report", str(two_recordings), "--no-index", "--jobs", "1", "-o", str(out),
                 "-q"]) == 0
    assert capsys.readouterr() == ("", "") and out.stat().st_size > 0


def test_the_help_says_what_q_keeps(capsys):
    for command in ("diagnose", "trend", "report"):
        assert main([command, "--help"]) == 0
        text = " ".join(capsys.readouterr().out.split())
        assert "the result that diagnose and trend print, warnings and errors still show" \
            in text, command


def test_warnings_still_show_with_q(tmp_path, capsys):
    # -q set the log level to ERROR: every warning (a time column left out, a damaged index
    # entry, recordings of different channels in one trend) vanished, though -q's help and
    # the README say that warnings still show
    src = tmp_path / "daq.csv"
    src.write_text("time,acc\n" + "".join(f"{i / 1000},{i % 7}\n" for i in range(300)))
    assert main(["convert", str(src), "--fs", "1000", "-q", "-o", str(tmp_path / "o.h5")]) == 0
    out, err = capsys.readouterr()
    assert out == "" and "cmtool: WARNING: daq.csv: column 'time' is the time axis" in err

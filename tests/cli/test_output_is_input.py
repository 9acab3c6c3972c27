"""No output of a command replaces one of its input recordings, even with --overwrite.

``convert`` refused its own input from the start; diagnose --plot, trend --csv
and --plot, report -o and simulate -o (against its --speed-profile) go through the
same check (cmtool._atomic.check_not_inputs): the same file by any name, through a
symbolic link either way, is refused with one line and exit 2, before any output is
written. trend's per-asset --plot names are
known only once the recordings are read (their assets): they are checked then, still
before any output is written (the trend index beside the data is saved by then).
"""

import os
import shutil

import pytest

from cmtool._atomic import check_not_inputs
from cmtool.exceptions import InvalidParameterError

from cli_helpers import assert_one_line_error, run

SAMPLE = "outer_race_co_rotation.h5"


@pytest.fixture
def rec(tmp_path, sample_dir):
    path = tmp_path / "rec.h5"
    shutil.copy(sample_dir / SAMPLE, path)
    return path


def _copy(rec, name):
    out = rec.with_name(name)
    shutil.copy(rec, out)
    return out


def _intact(path, rec):
    assert path.read_bytes() == rec.read_bytes()


@pytest.mark.parametrize("argv", [
    lambda f: ["trend", f, "--no-index", "--csv", f, "--overwrite"],
    lambda f: ["trend", f, "--no-index", "--plot", f, "--overwrite"],
    lambda f: ["diagnose", f, "--plot", f, "--overwrite"],
    lambda f: ["report", f, "--no-index", "-o", f, "--overwrite"],
], ids=["trend --csv", "trend --plot", "diagnose --plot", "report -o"])
def test_an_output_that_is_the_input_is_refused(argv, rec, capsys):
    suffix = {"--csv": ".txt", "-o": ".html"}
    args = argv("X")
    name = "rec" + next((suffix[a] for a in args if a in suffix), ".png")
    victim = _copy(rec, name)
    code, _, err = run(capsys, *[str(victim) if a == "X" else a for a in args])
    assert_one_line_error(code, err, "the output is the input file")
    _intact(victim, rec)


def test_a_link_to_the_input_is_refused_both_ways(rec, tmp_path, capsys):
    victim = _copy(rec, "rec.png")
    link = tmp_path / "link.png"
    os.symlink(victim.name, link)
    code, _, err = run(capsys, "diagnose", str(victim), "--plot", str(link), "--overwrite")
    assert_one_line_error(code, err, "the output is the input file")
    # the input is a link to the output: replacing the output would destroy the data
    folder = tmp_path / "d"
    folder.mkdir()
    os.symlink(os.path.join("..", "out.csv"), folder / "a.h5")
    csv = _copy(rec, "out.csv")
    code, _, err = run(capsys, "trend", str(folder), "--no-index", "--csv", str(csv),
                       "--overwrite")
    assert_one_line_error(code, err, "the output is the input file")
    _intact(csv, rec)
    assert link.is_symlink()


def test_a_per_file_plot_name_that_is_an_input_is_refused(rec, capsys):
    # with several files the plot of x.h5 is out_x.png beside --plot out.png
    victim = _copy(rec, "out_x.png")
    other = _copy(rec, "x.h5")
    code, _, err = run(capsys, "diagnose", str(victim), str(other), "--plot",
                       str(rec.with_name("out.png")), "--overwrite")
    assert_one_line_error(code, err, "the output is the input file")
    _intact(victim, rec)


def test_check_not_inputs_compares_files_not_names(rec, tmp_path):
    hard = tmp_path / "hard.png"
    os.link(rec, hard)
    with pytest.raises(InvalidParameterError, match="the output is the input file"):
        check_not_inputs([hard], [rec])
    check_not_inputs([tmp_path / "new.png"], [rec])  # a new file is never an input
    check_not_inputs([_copy(rec, "copy.png")], [rec])  # a copy is another file


def test_the_message_quotes_the_output_path(rec, tmp_path):
    # the output was named bare, unlike the sibling messages of cmtool._atomic
    link = tmp_path / "a b.png"
    os.symlink(rec.name, link)
    with pytest.raises(InvalidParameterError) as info:
        check_not_inputs([link], [rec], what="plot")
    assert str(info.value) == (f"{str(link)!r}: the output is the input file {str(rec)!r}; "
                               "write the plot to another name.")


def test_many_outputs_examine_each_input_once(tmp_path, monkeypatch):
    # each output was compared with os.path.samefile to every input: 2 stats per pair
    files = []
    for i in range(40):
        files.append(tmp_path / f"{i}.h5")
        files[-1].write_bytes(b"x")
    outputs = [tmp_path / f"{i}.png" for i in range(40)]
    for out in outputs:
        out.write_bytes(b"y")
    calls = []
    real_stat = os.stat

    def stat(path, *args, **kwargs):
        calls.append(path)
        return real_stat(path, *args, **kwargs)

    monkeypatch.setattr(os, "stat", stat)
    check_not_inputs(outputs, files, what="plot")
    assert len(calls) <= 4 * (len(files) + len(outputs))  # not len(files) * len(outputs)
    with pytest.raises(InvalidParameterError, match="the output is the input file"):
        check_not_inputs([*outputs, files[-1]], files, what="plot")
    monkeypatch.undo()
    missing = tmp_path / "gone.h5"  # an input that cannot be examined: compared by name
    os.symlink("nowhere.h5", missing)
    with pytest.raises(InvalidParameterError, match="the output is the input file"):
        check_not_inputs([missing], [missing], what="plot")


@pytest.mark.parametrize("command", ["trend", "report"])
def test_the_folders_are_walked_once_for_the_checks_and_the_collection(
        command, rec, tmp_path, capsys, monkeypatch):
    # find_recordings ran for the --csv check, for the --plot check and in collect_points
    import cmtool.monitor._discover as discover

    folder = tmp_path / "data"
    folder.mkdir()
    shutil.move(rec, folder / "rec.h5")
    walks = []
    real_walk = discover._walk
    monkeypatch.setattr(discover, "_walk", lambda f: walks.append(f) or real_walk(f))
    outputs = (["--csv", str(tmp_path / "t.csv"), "--plot", str(tmp_path / "t.png")]
               if command == "trend" else ["-o", str(tmp_path / "r.html")])
    code, _, err = run(capsys, command, str(folder), "--no-index", *outputs)
    assert (code, err) == (0, "")
    assert walks == [str(folder)]  # the folder as given


@pytest.mark.parametrize("spelling", ["same", "link"])
def test_simulate_does_not_replace_its_speed_profile(tmp_path, capsys, spelling):
    # with --overwrite, the profile it had just read was replaced by the recording
    profile = tmp_path / "profile.h5"
    profile.write_text("t_s,inner_rpm\n0,1000\n1,1000\n")
    out = profile
    if spelling == "link":
        out = tmp_path / "link.h5"
        out.symlink_to(profile.name)
    code, _, err = run(capsys, "simulate", "--bearing", "nu1004", "--fault", "inner",
                       "--load-n", "300", "--duration-s", "0.05", "--fs", "20000", "--seed", "1",
                       "--speed-profile", str(profile), "-o", str(out), "--overwrite")
    assert_one_line_error(code, err, "the output is the input file")
    assert profile.read_text() == "t_s,inner_rpm\n0,1000\n1,1000\n"

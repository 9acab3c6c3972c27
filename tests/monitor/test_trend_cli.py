"""``cmtool trend``, ``cmtool report`` and ``cmtool diagnose --fail-on`` through ``main([...])``."""

from __future__ import annotations

import csv
import dataclasses
import json
import logging
import os
import shutil
import socket
import time
from pathlib import Path

import pytest

from cmtool.cli import main
from cmtool.monitor._index import INDEX_NAME

from .conftest import BASELINE, new_recording
from badfiles import held_open_for_writing
from cli_helpers import assert_one_line_error, run

B = ["--baseline", str(BASELINE), "--jobs", "1"]


def test_json_one_object_per_recording_in_time_order(history, capsys):
    code, out, _ = run(capsys, "trend", str(history), "--json", *B)
    assert code == 0
    records = [json.loads(line) for line in out.splitlines()]
    assert len(records) == 16
    assert [r["asset"] for r in records] == ["fan-1"] * 8 + ["fan-2"] * 8
    for asset in ("fan-1", "fan-2"):
        times = [r["start_time"] for r in records if r["asset"] == asset]
        assert times == sorted(times)
    r = records[-1]
    assert {"asset", "measurement_point", "start_time", "state", "fault", "indicators",
            "schema", "cmtool_version"} <= set(r)
    assert r["state"] == "alarm" and r["fault"] == "outer_race"


@pytest.mark.parametrize(("level", "expected"), [("warning", 1), ("alarm", 1)])
def test_fail_on_exit_codes(history, capsys, level, expected):
    code, out, _ = run(capsys, "trend", str(history), "--fail-on", level, *B)
    assert code == expected
    assert "fan-2 / DE: alarm since" in out and "fan-1 / DE: ok since" in out


def test_fail_on_below_the_level_is_zero(history, capsys):
    code, _, _ = run(capsys, "trend", str(history / "fan-1"), "--fail-on", "warning", *B)
    assert code == 0


def test_csv_and_plots(history, capsys, tmp_path):
    table, png = tmp_path / "trend.csv", tmp_path / "trend.png"
    code, _, _ = run(capsys, "trend", str(history), "--csv", str(table), "--plot", str(png),
                     "-q", *B)
    assert code == 0
    rows = list(csv.DictReader(table.read_text().splitlines()))
    assert len(rows) == 16 and rows[0]["velocity_rms_mm_s"]
    for name in ("trend_fan-1_DE.png", "trend_fan-2_DE.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    # existing outputs are kept unless --overwrite
    code, _, err = run(capsys, "trend", str(history), "--csv", str(table), *B)
    assert_one_line_error(code, err, "exists; refusing to overwrite")
    code, _, err = run(capsys, "trend", str(history), "--plot", str(png), "-q", *B)
    assert_one_line_error(code, err, "exists; refusing to overwrite")


@pytest.mark.parametrize(("command", "output", "name", "when"), [
    ("trend", "--csv", "t.csv", "assess_trends"), ("trend", "--plot", "t.png", "render_png"),
    ("report", "-o", "r.html", "assess_trends")])
def test_an_output_made_by_another_process_during_the_run_is_kept(history, capsys,
                                                                  monkeypatch, tmp_path,
                                                                  command, output, name, when):
    # checked before the work, the output was then written with overwrite=True: a file
    # another run (or the user) put under its name meanwhile was replaced without --overwrite
    import cmtool.monitor
    import cmtool.plotting

    target = tmp_path / name
    module = cmtool.plotting if when == "render_png" else cmtool.monitor
    real = getattr(module, when)

    def another_run_writes_meanwhile(*a, **k):
        if not target.exists():
            target.write_bytes(b"another run's")
        return real(*a, **k)

    monkeypatch.setattr(module, when, another_run_writes_meanwhile)
    extra = ["--plots-per-asset", "0"] if command == "report" else ["-q"]
    code, _, err = run(capsys, command, str(history / "fan-1"), output, str(target), *extra,
                       *B)
    assert_one_line_error(code, err, "exists; refusing to overwrite")
    assert target.read_bytes() == b"another run's"
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".part")] == []
    # with --overwrite it is replaced, as asked
    code, _, _ = run(capsys, command, str(history / "fan-1"), output, str(target), *extra,
                     "--overwrite", *B)
    assert code == 0 and target.read_bytes() != b"another run's"


@pytest.mark.parametrize(("args", "match"), [
    (["nowhere"], "No such file or folder"),
    (["{dir}", "--csv", "{dir}/x.json"], "must end in .csv"),
    (["{dir}", "--plot", "{dir}/absent/p.png"], "does not exist"),
    (["{dir}", "--levels", "{dir}/none.toml"], "Cannot read trend configuration"),
    (["{dir}", "--baseline", "0"], "must be an integer >= 1"),
    (["{dir}", "--machine-class", "V"], "invalid choice"),
    (["{dir}", "--bearing", "nosuch"], "nosuch"),
    (["{dir}", "--scheduler", "not-an-address"], "'scheduler'"),
])
def test_bad_input_is_one_line(history, capsys, args, match):
    argv = [a.replace("{dir}", str(history)) for a in args]
    code, _, err = run(capsys, "trend", *argv)
    assert_one_line_error(code, err, match)


def test_unknown_key_in_the_levels_file(history, capsys, tmp_path):
    levels = tmp_path / "levels.toml"
    levels.write_text("baseline_cout = 3\n")
    code, _, err = run(capsys, "trend", str(history), "--levels", str(levels))
    assert_one_line_error(code, err, "Unknown key 'baseline_cout'")


def test_a_step_past_float_in_the_levels_file_is_one_line(history, capsys, tmp_path):
    # a TOML integer past float gave a traceback (OverflowError) and exit code 1
    levels = tmp_path / "levels.toml"
    levels.write_text(f"rise_db = {{ velocity_rms = [{10**400}] }}\n")
    code, _, err = run(capsys, "trend", str(history), "--levels", str(levels))
    assert_one_line_error(code, err, "'rise_db.velocity_rms'")


def test_the_options_override_the_levels_file(history, capsys, tmp_path):
    # zones of 1-3 um/s put every recording in zone D; --machine-class replaces them whole,
    # and --baseline the file's baseline_count
    levels = tmp_path / "levels.toml"
    levels.write_text("baseline_count = 2\nzone_boundaries_mm_s = [0.001, 0.002, 0.003]\n")
    fan = str(history / "fan-1")

    def records(*argv):
        code, out, _ = run(capsys, "trend", fan, "--json", "--jobs", "1", *argv)
        assert code == 0
        return [json.loads(line) for line in out.splitlines()]

    from_file = records("--levels", str(levels))
    assert {r["iso_zone"] for r in from_file} == {"D"}
    assert sum(r["in_baseline"] for r in from_file) == 2
    by_class = records("--machine-class", "IV", "--baseline", "4")
    both = records("--levels", str(levels), "--machine-class", "IV", "--baseline", "4")
    assert "D" not in {r["iso_zone"] for r in by_class}
    assert both == by_class
    assert sum(r["in_baseline"] for r in both) == 4


def test_an_empty_folder_is_bad_input(tmp_path, capsys):
    code, _, err = run(capsys, "trend", str(tmp_path))
    assert_one_line_error(code, err, "No recordings")


def test_a_broken_file_is_reported_and_exits_2(history, capsys):
    (history / "fan-1" / "broken.h5").write_bytes(b"junk")
    code, out, err = run(capsys, "trend", str(history / "fan-1"), *B)
    assert code == 2
    assert "fan-1 / DE: ok" in out and "broken.h5" in err


@pytest.mark.parametrize("command", ["trend", "trend --csv", "report", "diagnose"])
@pytest.mark.parametrize("good", [True, False], ids=["with-a-good-file", "alone"])
def test_an_internal_error_exits_1_whatever_the_outputs(history, capsys, monkeypatch,
                                                        tmp_path, command, good):
    from cmtool.monitor import _jobs

    first, second = sorted((history / "fan-1").glob("*.h5"))[:2]
    diagnose = _jobs._diagnose

    def failing(job):
        if Path(job.path).name == second.name:
            raise ZeroDivisionError("a bug")
        return diagnose(job)

    monkeypatch.setattr(_jobs, "_diagnose", failing)  # --jobs 1 runs the jobs here
    files = [str(first), str(second)] if good else [str(second)]
    outputs = {"trend": [], "trend --csv": ["--csv", str(tmp_path / "t.csv")],
               "report": ["-o", str(tmp_path / "r.html"), "--plots-per-asset", "0"],
               "diagnose": []}[command]
    extra = [] if command == "diagnose" else ["--no-index"]
    code, _, err = run(capsys, command.split()[0], *files, *outputs, *extra, "--jobs", "1")
    assert code == 1, err
    assert f"{second}: ZeroDivisionError: a bug" in err


def test_a_name_that_is_not_utf8_is_written_escaped_in_the_csv_and_the_report(
        history, capsys, tmp_path):
    # byte 0xff of a file name or of --title is a lone surrogate in Python: written escaped,
    # as stdout and stderr show it, so the CSV and the report stay UTF-8 and complete
    folder = tmp_path / "odd"
    folder.mkdir()
    odd = folder / os.fsdecode(b"r\xff.h5")
    shutil.copy(sorted((history / "fan-1").glob("*.h5"))[0], odd)
    table, page = tmp_path / "t.csv", tmp_path / "r.html"
    code, _, err = run(capsys, "trend", str(folder), "--csv", str(table), "--jobs", "1")
    assert code == 0, err
    shown = f"{folder}/r\\udcff.h5"
    rows = list(csv.DictReader(table.read_text(encoding="utf-8").splitlines()))
    assert [r["file"] for r in rows] == [shown]
    code, _, err = run(capsys, "report", str(folder), "-o", str(page), "--plots-per-asset",
                       "0", "--title", os.fsdecode(b"pumps \xff"), "--jobs", "1")
    assert code == 0, err
    html = page.read_text(encoding="utf-8")
    assert "<title>pumps \\udcff</title>" in html and "r\\udcff.h5" in html


def test_a_file_being_written_is_a_warning_not_bad_input(history, capsys):
    busy = new_recording(history / "fan-1")
    with held_open_for_writing(busy):
        code, out, err = run(capsys, "trend", str(history / "fan-1"), *B)
    assert code == 0
    assert "fan-1 / DE: ok" in out and "(8 recording(s)" in out
    line, = err.splitlines()
    assert line.startswith("cmtool trend: warning: ") and line.count(busy.name) == 1
    assert "skipped in this run" in line and "locked by another process" in line
    assert "corrupt" not in err
    code, out, err = run(capsys, "trend", str(history / "fan-1"), *B)
    assert code == 0 and "(9 recording(s)" in out and not err


def test_a_copied_recording_is_counted_once(history, capsys):
    first = sorted((history / "fan-1").glob("*.h5"))[0]
    copy = history / "fan-1" / "zz-copy.h5"
    shutil.copy(first, copy)
    code, out, _ = run(capsys, "trend", str(history / "fan-1"), *B)
    assert code == 0 and "(8 recording(s)" in out
    assert (f"duplicate recording {copy} (same start_time 2026-03-01T06:00:00+00:00 as "
            f"{first}, identical values): not counted") in out


def test_notes_about_the_asset_are_not_reasons_of_its_recordings(history, capsys, tmp_path):
    # a copy left out and a short baseline concern the asset: the summary says so once, the
    # JSON and CSV rows of the recordings keep only the reasons of their own state
    first = sorted((history / "fan-1").glob("*.h5"))[0]
    shutil.copy(first, history / "fan-1" / "zz-copy.h5")
    table = tmp_path / "t.csv"
    argv = ["trend", str(history / "fan-1"), "--baseline", "20", "--jobs", "1"]
    code, out, _ = run(capsys, *argv, "--json", "--csv", str(table))
    assert code == 0
    records = [json.loads(line) for line in out.splitlines()]
    with open(table, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(records) == len(rows) == 8
    assert [r["reasons"] for r in records] == [[]] * 8  # all ok: nothing raised a state
    assert [r["reasons"] for r in rows] == [""] * 8
    code, text, _ = run(capsys, *argv)
    assert "  - duplicate recording " in text
    assert "  - baseline of 8 recording(s), fewer than the 20 asked for" in text


def test_an_unreachable_scheduler_fails_at_once(history, capsys):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    for command in ("trend", "report", "diagnose"):
        argv = [command, str(sorted(history.rglob("*.h5"))[0]), "--scheduler",
                f"127.0.0.1:{port}"]
        if command == "report":
            argv += ["-o", str(history / "r.html")]
        start = time.perf_counter()
        code, _, err = run(capsys, *argv)
        assert time.perf_counter() - start < 2.0
        assert_one_line_error(code, err, f"Cannot reach the Dask scheduler at "
                                         f"'tcp://127.0.0.1:{port}'")


def test_diagnose_fail_on(history, capsys):
    healthy = str(sorted((history / "fan-1").glob("*.h5"))[0])
    faulty = str(sorted((history / "fan-2").glob("*.h5"))[-1])
    code, out, _ = run(capsys, "diagnose", healthy, "--fail-on", "warning", "--json")
    assert code == 0 and json.loads(out)["state"] == "ok"
    code, out, _ = run(capsys, "diagnose", healthy, faulty, "--fail-on", "alarm", "--json",
                       "--jobs", "1", "--in-order")
    states = [json.loads(line)["state"] for line in out.splitlines()]
    assert code == 1 and states == ["ok", "alarm"]
    assert main(["diagnose", healthy, faulty, "--jobs", "1"]) == 0  # no --fail-on: 0
    capsys.readouterr()
    (history / "bad.h5").write_bytes(b"junk")
    code, _, _ = run(capsys, "diagnose", faulty, str(history / "bad.h5"), "--fail-on",
                     "alarm", "--jobs", "1")
    assert code == 2  # bad input wins over the state


def test_report_is_written_and_exit_codes_follow_fail_on(history, capsys, tmp_path):
    out = tmp_path / "report.html"
    code, text, _ = run(capsys, "report", str(history), "-o", str(out), "--fail-on", "alarm",
                        "--plots-per-asset", "2", *B)
    assert code == 1 and "2 asset(s), 16 recording(s), overall state alarm" in text
    html = out.read_text()
    assert html.startswith("<!DOCTYPE html>") and html.count('id="asset-') == 2
    code, _, err = run(capsys, "report", str(history), "-o", str(out), *B)
    assert_one_line_error(code, err, "exists; refusing to overwrite")
    code, _, err = run(capsys, "report", str(history), "-o", str(tmp_path / "r.pdf"))
    assert_one_line_error(code, err, "must end in .html")


def test_assets_whose_names_differ_only_in_unsafe_characters_get_their_own_plots():
    from cmtool.cli.trend_cmd import plot_paths

    names = [("p/1", "DE"), ("p 1", "DE"), ("p:1", "DE"), ("p_1", "DE"), ("x" * 300, "")]
    paths = plot_paths("cp.png", names)
    assert len(set(paths)) == len(paths)
    assert paths[3].name == "cp_p_1_DE.png"  # a safe name is kept as it is
    assert paths[0].name.startswith("cp_p-1-") and paths[0].name.endswith("_DE.png")
    assert max(len(p.name) for p in paths) <= 80  # a file name has a length limit
    # a name's file does not depend on the other assets of the run
    assert plot_paths("cp.png", names[:1] + names[3:4])[0] == paths[0]


def test_assets_equal_but_for_case_are_refused_rather_than_one_plot_lost():
    from cmtool.cli.trend_cmd import plot_paths
    from cmtool.exceptions import InvalidParameterError

    with pytest.raises(InvalidParameterError, match="asset 'Pump' at 'DE' and asset 'pump' at "
                                                    "'DE' would write one file"):
        plot_paths("cp.png", [("Pump", "DE"), ("pump", "DE")])


def test_a_plot_name_collision_is_refused_before_anything_is_written(history, capsys,
                                                                     tmp_path):
    import shutil

    from cmtool.io import read_recording, write_recording

    folder = tmp_path / "two"
    folder.mkdir()
    first = sorted((history / "fan-1").glob("*.h5"))[0]
    shutil.copy(first, folder / "a.h5")
    rec = read_recording(first)
    write_recording(dataclasses.replace(rec, asset="FAN-1"), folder / "b.h5")
    table = tmp_path / "t.csv"
    code, out, err = run(capsys, "trend", str(folder), "--csv", str(table), "--plot",
                         str(tmp_path / "t.png"), *B)
    assert_one_line_error(code, err, "would write one file")
    assert not table.exists() and out == ""


def test_a_folder_name_that_would_break_a_line_is_refused_in_one_line(history, capsys,
                                                                       tmp_path):
    from cmtool.io import read_recording, write_recording

    rec = read_recording(sorted((history / "fan-1").glob("*.h5"))[0])
    odd = tmp_path / "pump\r2"
    odd.mkdir()
    write_recording(dataclasses.replace(rec, asset=None), odd / "a.h5")
    code, _, err = run(capsys, "trend", str(odd), "--no-index", *B)
    assert_one_line_error(code, err, "pump\\r2/a.h5: the file names no asset and its "
                                     "folder's name, 'pump\\r2', holds the control character "
                                     "U+000D")


def test_a_dangling_link_given_by_name_is_reported_and_the_others_go_on(history, capsys):
    dangling = history / "fan-1" / "dang.h5"
    dangling.symlink_to(history / "nonexistent.h5")
    code, out, err = run(capsys, "trend", str(dangling), str(history / "fan-1"), *B)
    assert code == 2 and "fan-1 / DE: ok" in out
    line, = [e for e in err.splitlines() if "dang.h5" in e]
    assert line.count("dang.h5") == 1 and "dangling symbolic link" in line


def test_files_are_named_as_given_in_every_output(history, capsys, monkeypatch, caplog):
    # trend and report named every file by its absolute path, though the user typed a
    # relative one; a file given twice (relative and absolute) is still one recording
    monkeypatch.chdir(history.parent)
    shutil.copy(sorted((history / "fan-1").glob("*.h5"))[0], history / "fan-1" / "zz-copy.h5")
    (history / "fan-1" / "broken.h5").write_bytes(b"junk")
    (history / "fan-2" / INDEX_NAME).write_text("{ not json")
    given = ["data/fan-1", "./data/fan-2", str(history / "fan-2")]
    for attempt in ("analysed", "from the index"):
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger="cmtool"):
            code, out, err = run(capsys, "trend", *given, "--json", "--csv", "t.csv",
                                 "--overwrite", *B)
        assert code == 2, attempt  # the broken file
        files = [json.loads(line)["file"] for line in out.splitlines()]
        assert len(files) == 16, attempt
        assert {f.rsplit("/", 1)[0] for f in files} == {"data/fan-1", "./data/fan-2"}, attempt
        with open("t.csv", newline="") as fh:
            assert sorted(r["file"] for r in csv.DictReader(fh)) == sorted(files), attempt
        assert "cmtool trend: error: data/fan-1/broken.h5: " in err, attempt
        assert (f"ignoring the trend index data/fan-2/{INDEX_NAME}: " in caplog.text) \
            == (attempt == "analysed")
        assert str(history) not in caplog.text, attempt
        code, text, _ = run(capsys, "trend", *given, *B)
        assert "duplicate recording data/fan-1/zz-copy.h5 (same start_time" in text
        assert "not used: data/fan-1/broken.h5: " in text
        for output in (out, err, text, Path("t.csv").read_text()):
            assert str(history) not in output, attempt
    code, _, err = run(capsys, "report", *given, "-o", "r.html", "--plots-per-asset", "2", *B)
    assert code == 2 and "cmtool report: error: data/fan-1/broken.h5: " in err
    html = Path("r.html").read_text()
    assert str(history) not in html and str(history) not in err
    # the diagnosis plots of the chosen recordings are there, named as given
    assert html.count('alt="diagnosis of data/fan-1/') == 2
    assert html.count('alt="diagnosis of ./data/fan-2/') == 2


def test_a_plot_name_collision_of_huge_names_is_refused_in_a_bounded_message():
    # the message quoted both labels whole: 100,000 characters for two long names
    from cmtool.cli.trend_cmd import _slug, plot_paths
    from cmtool.exceptions import InvalidParameterError
    from cmtool.plotting._text import drawn_name

    huge = "x" * 50_000
    labels = [("a" * 50_000, huge), ("a" * 50_000, _slug(huge))]  # one file name, cp_a..._x...
    with pytest.raises(InvalidParameterError) as caught:
        plot_paths("cp.png", labels)
    message = str(caught.value)
    assert len(message) < 400 and "would write one file" in message
    assert (f"asset {drawn_name('a' * 50_000)!r} at {drawn_name(huge)!r} and asset "
            f"{drawn_name('a' * 50_000)!r} at {drawn_name(_slug(huge))!r} would write one "
            "file") in message


def test_a_run_that_reads_no_recording_keeps_the_existing_outputs(history, capsys, tmp_path):
    report, table = tmp_path / "good.html", tmp_path / "good.csv"
    report.write_text("<!DOCTYPE html>good")
    table.write_text("good\n")
    bad = tmp_path / "allbad"
    bad.mkdir()
    for name in ("a.h5", "b.h5"):
        (bad / name).write_bytes(b"garbage")
    code, _, err = run(capsys, "report", str(bad), "-o", str(report), "--overwrite", *B)
    assert code == 2 and report.read_text() == "<!DOCTYPE html>good"
    last = err.strip().splitlines()[-1]
    assert "no recording could be read (2 failed)" in last and "not written" in last
    code, out, err = run(capsys, "trend", str(bad), "--csv", str(table), "--overwrite", *B)
    assert code == 2 and table.read_text() == "good\n"
    assert "no recording could be read (2 failed)" in err.strip().splitlines()[-1]
    # each file's error is said once, not again in a summary of no recording
    assert out == "" and err.count("a.h5: not an HDF5 file") == 1
    # with one good recording, the outputs are written as before
    shutil.copy(sorted((history / "fan-1").glob("*.h5"))[0], bad / "c.h5")
    code, _, _ = run(capsys, "trend", str(bad), "--csv", str(table), "--overwrite", *B)
    assert code == 2 and len(table.read_text().splitlines()) == 2


def _deny_new_files_in(monkeypatch, folder):
    """Refuse every new file in ``folder``, as its mode does for anyone but root."""
    real = os.open

    def deny(path, flags, *args, **kwargs):
        if flags & os.O_CREAT and Path(path).parent == folder:
            raise PermissionError(13, "Permission denied")
        return real(path, flags, *args, **kwargs)

    monkeypatch.setattr(os, "open", deny)


@pytest.mark.parametrize("argv", [
    ["trend", "--csv", "{ro}/x.csv"],
    ["trend", "--plot", "{ro}/x.png"],
    ["report", "-o", "{ro}/x.html"],
    ["diagnose", "--json", "--plot", "{ro}/x.png"],
])
def test_an_unwritable_output_folder_is_refused_before_any_work(history, capsys, tmp_path,
                                                                 monkeypatch, argv):
    from cmtool.monitor import _batch

    def never(job):
        raise AssertionError("analysed before checking the outputs")

    ro = tmp_path / "ro"
    ro.mkdir()
    _deny_new_files_in(monkeypatch, ro)
    monkeypatch.setattr(_batch, "run_job", never)
    files = [str(sorted((history / a).glob("*.h5"))[0]) for a in ("fan-1", "fan-2")]
    inputs = files if argv[0] == "diagnose" else [str(history)]
    code, out, err = run(capsys, argv[0], *inputs, *[a.replace("{ro}", str(ro))
                                                     for a in argv[1:]], "--jobs", "1")
    assert_one_line_error(code, err, "Permission denied")
    assert str(ro) in err and not out and not list(ro.iterdir())


def test_a_plot_that_fails_late_loses_no_result(history, capsys, tmp_path, monkeypatch):
    import cmtool._atomic
    from cmtool.exceptions import InvalidParameterError

    files = [str(sorted((history / a).glob("*.h5"))[0]) for a in ("fan-1", "fan-2")]
    real = cmtool._atomic.write_bytes_atomic

    def full_disk(path, data, **kwargs):
        if "fan-2" in str(path):
            raise InvalidParameterError(f"Cannot write {str(path)!r}: No space left on device.")
        return real(path, data, **kwargs)

    monkeypatch.setattr(cmtool._atomic, "write_bytes_atomic", full_disk)
    code, out, err = run(capsys, "diagnose", *files, "--json", "--plot",
                         str(tmp_path / "x.png"), "--jobs", "1", "--in-order")
    records = [json.loads(line) for line in out.splitlines()]
    assert code == 2 and [r["file"] for r in records] == files
    assert "plot" in records[0] and "plot" not in records[1]
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"cmtool diagnose: error: {files[1]}: plot")
    assert "No space left on device" in lines[0]


@pytest.mark.parametrize(("command", "option", "text", "what"), [
    ("diagnose", "--bearing", 'n_elements = 13\nelement_diameter_m = 0.0054\n'
     'pitch_diameter_m = 0.031\nelement_type = "cube"\n', "Bearing file"),
    ("trend", "--bearing", 'n_elements = 13\nelement_diameter_m = 0.0054\n'
     'pitch_diameter_m = 0.031\nelement_type = "cube"\n', "Bearing file"),
    ("diagnose", "--config", "max_memory_samples = -5\n", "Configuration file"),
    ("trend", "--config", "max_memory_samples = -5\n", "Configuration file"),
    ("trend", "--levels", "baseline_count = -1\n", "Trend configuration"),
], ids=["diagnose-bearing", "trend-bearing", "diagnose-config", "trend-config", "levels"])
def test_a_bad_option_file_is_one_error_naming_it_before_any_work(
        history, capsys, tmp_path, monkeypatch, command, option, text, what):
    from cmtool.monitor import _batch

    def never(job):
        raise AssertionError("analysed before reading the option file")

    monkeypatch.setattr(_batch, "run_job", never)
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    files = [str(sorted((history / a).glob("*.h5"))[0]) for a in ("fan-1", "fan-2")]
    inputs = files if command == "diagnose" else [str(history)]
    code, _, err = run(capsys, command, *inputs, option, str(bad), "--jobs", "1")
    assert_one_line_error(code, err, f"{what} '{bad}': Invalid value")


@pytest.mark.parametrize(("argv", "match"), [
    (["trend", "{dir}", "--csv", ""], "The CSV path is empty"),
    (["trend", "{dir}", "--plot", ""], "The plot path is empty"),
    (["report", "{dir}", "-o", ""], "The report path is empty"),
    (["diagnose", "{file}", "--plot", ""], "--plot: The plot path is empty"),
])
def test_an_empty_output_path_is_refused_by_name(history, capsys, argv, match):
    file = str(sorted((history / "fan-1").glob("*.h5"))[0])
    argv = [a.replace("{dir}", str(history)).replace("{file}", file) for a in argv]
    code, _, err = run(capsys, *argv)
    assert_one_line_error(code, err, match)
    assert "'.'" not in err

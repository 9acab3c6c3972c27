"""``cmtool simulate``: flags of the issue, the file it writes, one-line errors."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.io import read_recording

from cli_helpers import assert_one_line_error, run

ISSUE_ARGS = ["simulate", "--bearing", "nu1004", "--inner-rpm", "1000", "--outer-rpm", "-625",
              "--fault", "inner", "--defect-width-mm", "0.5", "--load-n", "300",
              "--duration-s", "0.2", "--fs", "50000", "--seed", "1"]


def test_issue_command_writes_a_recording_with_truth(capsys, tmp_path):
    path = tmp_path / "out.h5"
    code, out, _ = run(capsys, *ISSUE_ARGS, "-o", str(path))
    assert code == 0 and "inner_race" in out
    rec = read_recording(path)
    assert rec.channel_names == ("casing_x", "casing_y")
    assert rec.fs == 50000 and rec.n_samples == 10000
    assert rec.truth["fault"] == "inner_race" and rec.truth["seed"] == 1
    assert_allclose(rec.truth["defect_width_mm"], 0.5)
    assert_allclose(rec.condition.outer_race_rpm, -625)
    assert rec.bearing.designation == "nu1004"
    assert np.isfinite(rec.data).all() and rec.data.std() > 0


def test_refuses_to_overwrite_unless_asked(capsys, tmp_path):
    path = tmp_path / "out.h5"
    path.write_bytes(b"keep me")
    code, _, err = run(capsys, *ISSUE_ARGS, "-o", str(path))
    assert_one_line_error(code, err, "--overwrite")
    assert path.read_bytes() == b"keep me"
    code, _, _ = run(capsys, *ISSUE_ARGS, "-o", str(path), "--overwrite", "--paper")
    assert code == 0
    assert not read_recording(path).truth["transfer_path"]


@pytest.mark.parametrize(("extra", "match"), [
    (["--defect-width-mm", "-0.5"], "argument --defect-width-mm: must be a number > 0"),
    (["--defect-width-mm", "6"], "element diameter"),
    (["--fs", "3000"], "--fs 3000: the highest fault line"),
    (["--duration-s", "0"], "argument --duration-s: must be a number > 0, got '0'"),
    (["--load-n", "0"], "--load-n"),
    (["--slip", "-1"], "argument --slip: must be a number from 0 to 0.5, got '-1'"),
])
def test_bad_flags_give_one_line(capsys, tmp_path, extra, match):
    code, _, err = run(capsys, *ISSUE_ARGS, *extra, "-o", str(tmp_path / "x.h5"))
    assert_one_line_error(code, err, match)
    assert not (tmp_path / "x.h5").exists()


@pytest.mark.parametrize("fault", ["none", "outer", "rolling-element"])
def test_every_fault_choice_runs(capsys, tmp_path, fault):
    args = [a if a != "inner" else fault for a in ISSUE_ARGS]
    code, _, _ = run(capsys, *args, "--duration-s", "0.05", "-o", str(tmp_path / "f.h5"))
    assert code == 0
    expected = {"none": "none", "outer": "outer_race", "rolling-element": "rolling_element"}
    assert read_recording(tmp_path / "f.h5").truth["fault"] == expected[fault]


# -- streaming (issue 14, item 2) ----------------------------------------------------

def test_the_file_holds_what_simulate_gives(capsys, tmp_path):
    # -o streams the recording block by block; the file is the in-memory result bit for
    # bit, noise included (each random input has its own stream).
    from cmtool import OperatingCondition, get_bearing
    from cmtool.model import LocalizedDefect, ModelParameters, simulate

    path = tmp_path / "s.h5"
    code, _, _ = run(capsys, *ISSUE_ARGS, "--snr-db", "10", "-o", str(path))
    assert code == 0
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    res = simulate(get_bearing("nu1004"), cond, LocalizedDefect(location="inner_race",
                                                                 width=0.5e-3),
                   duration=0.2, fs=50000, params=ModelParameters(snr_db=10.0), rng=1)
    rec = read_recording(path)
    assert np.array_equal(rec.data, res.casing_acceleration)
    assert rec.truth == res.truth()


# -- bad input (issue 14, item 4): exit 2 with one line, or a correct result ----------

BASE = ["simulate", "--bearing", "nu1004", "--inner-rpm", "1000", "--outer-rpm", "-625",
        "--load-n", "300", "--duration-s", "0.05", "--fs", "20000"]


@pytest.mark.parametrize(("extra", "match"), [
    (["--seed", "-1"], "seed"),
    (["--seed", str(2**200)], "seed"),
    (["--seed", "1.5"], "seed"),
    (["--fs", "0"], "argument --fs: must be a number > 0, got '0'"),
    (["--fs", "nan"], "--fs"),
    (["--fs", "-5"], "argument --fs: must be a number > 0, got '-5'"),
    (["--fs", "1e300"], "samples"),
    (["--fs", "1", "--duration-s", "10"], "Invalid value for --fs: 1 Hz is "),
    (["--duration-s", "1e-300"], "--duration-s 1e-300 at --fs 20000 holds fewer than two"),
    (["--duration-s", "inf"], "--duration-s"),
    (["--duration-s", "1e30"], "samples"),
    (["--fault", "outer", "--defect-width-mm", "0"], "argument --defect-width-mm: must be"),
    (["--fault", "outer", "--defect-width-mm", "1e300"], "element diameter"),
    (["--fault", "outer", "--defect-depth-mm", "-1"], "argument --defect-depth-mm: must be"),
    (["--fault", "outer", "--fs", "1000"], "--fs 1000: the highest fault line"),
    (["--slip", "1e300"], "argument --slip: must be a number from 0 to 0.5, got '1e300'"),
    (["--transfer-hz", "0"], "argument --transfer-hz: must be a number > 0, got '0'"),
    (["--time-step-us", "3"], "--time-step-us [us]. Allowed values are steps that divide"),
    (["--time-step-us", "1e-300"], "at least 1/10 of the step rule"),
    (["--time-step-us", "1e-3"], "at least 1/10 of the step rule"),
    # 1e9 integrator steps per simulated second: refused at once, not run for minutes
    (["--fs", "1e9"], "10 times finer than the model needs"),
    (["--max-harmonic", "0"], "argument --max-harmonic: must be an integer >= 1, got '0'"),
    (["--max-harmonic", "1.5"], "--max-harmonic"),
    (["--snr-db", "1e400"], "--snr-db"),
    # 10 ** (1e6 / 10) overflowed (a traceback); -1000 dB was accepted
    (["--snr-db", "1e6"], "argument --snr-db: must be a number from -300 to 300, got '1e6'"),
    (["--snr-db", "-1000"], "argument --snr-db: must be a number from -300 to 300"),
    (["--bearing", "no-such-bearing"], "no-such-bearing"),
    (["--load-n", "-300"], "argument --load-n: must be a number >= 0, got '-300'"),
    (["--inner-rpm", "nan"], "--inner-rpm"),
    (["--unbalance-n", "1", "x"], "--unbalance-n"),
    # no relative speed: no element rolls, a fault label would carry a 0 Hz line
    (["--inner-rpm", "0", "--outer-rpm", "0"], "relative speed of the races is zero"),
    (["--outer-rpm", "1000", "--fault", "outer"], "relative speed of the races is zero"),
    # nearly none: the defect would be labelled but never reached (one pass in 31 hours)
    (["--outer-rpm", "999.9999", "--fault", "outer"], "races turn too nearly together"),
    (["--inner-rpm", "1000:1000", "--outer-rpm", "999.9999:999.99", "--fault", "outer"],
     "races turn too nearly together"),
])
def test_hostile_simulate_arguments_give_one_line(capsys, tmp_path, extra, match):
    out = tmp_path / "x.h5"
    code, _, err = run(capsys, *BASE, *extra, "-o", str(out))
    assert_one_line_error(code, err, match)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_an_existing_folder_as_output_is_refused_before_simulating(capsys, tmp_path):
    import time

    t0 = time.perf_counter()
    code, _, err = run(capsys, *BASE, "--duration-s", "600", "-o", str(tmp_path), "--overwrite")
    assert_one_line_error(code, err, "folder")
    assert time.perf_counter() - t0 < 30  # refused at once, not after 600 s of signal
    code, _, err = run(capsys, *BASE, "-o", str(tmp_path / "nodir" / "x.h5"))
    assert_one_line_error(code, err, "does not exist")


@pytest.mark.parametrize(("extra", "check"), [
    (["--fault", "inner", "--defect-position-deg=1e200"],
     lambda rec: rec.truth["fault"] == "inner_race"),  # used to segfault: reduced mod 360
    (["--outer-rpm", "-6.25e2"], lambda rec: rec.condition.outer_race_rpm == -625.0),
    (["--fault", "inner", "--defect-position-deg", "-7200.5"],
     lambda rec: 0.0 <= json.loads(rec.truth["defects"])[0]["position"] < 2 * np.pi),
    (["--seed", str(2**63 - 1)], lambda rec: rec.truth["seed"] == 2**63 - 1),
    (["--unbalance-n", "1e3", "1e3", "--paper"], lambda rec: np.isfinite(rec.data).all()),
])
def test_hostile_but_valid_arguments_give_a_correct_result(capsys, tmp_path, extra, check):
    out = tmp_path / "x.h5"
    code, _, err = run(capsys, *BASE, *extra, "-o", str(out))
    assert code == 0, err
    rec = read_recording(out)
    assert np.isfinite(rec.data).all() and check(rec)


def test_huge_forces_end_in_one_line_and_no_file(capsys, tmp_path):
    out = tmp_path / "x.h5"
    code, _, err = run(capsys, *BASE, "--load-n", "1e300", "-o", str(out))
    assert_one_line_error(code, err, "load")
    code, _, err = run(capsys, *BASE, "--unbalance-n", "1e300", "1e300", "-o", str(out))
    assert_one_line_error(code, err, "unbalance")
    assert list(tmp_path.iterdir()) == []


def _start(tmp_path, out):
    """A long ``cmtool simulate -o out`` in a child process, once its part file exists."""
    import subprocess
    import sys
    import time

    from cmtool._atomic import part_files

    proc = subprocess.Popen([sys.executable, "-m", "cmtool", *BASE, "--duration-s", "600",
                             "-q", "-o", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while not part_files(out):
        assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
        time.sleep(0.05)
    time.sleep(0.5)  # well into the blocks
    return proc


@pytest.mark.parametrize(("signum", "code", "word"), [("SIGINT", 130, "interrupted"),
                                                      ("SIGTERM", 143, "terminated")])
def test_a_signal_during_the_simulation_leaves_no_file(tmp_path, signum, code, word):
    import signal

    from cmtool._atomic import part_files

    out = tmp_path / "long.h5"
    proc = _start(tmp_path, out)
    proc.send_signal(getattr(signal, signum))
    try:
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == code, err.decode()
    assert err.decode().strip() == f"cmtool simulate: {word}"
    assert not out.exists() and part_files(out) == []


def test_kill_9_leaves_no_final_file_and_the_next_run_cleans_up(capsys, tmp_path):
    from cmtool._atomic import part_files

    out = tmp_path / "long.h5"
    proc = _start(tmp_path, out)
    proc.kill()
    proc.communicate(timeout=60)
    assert not out.exists() and len(part_files(out)) == 1
    code, _, _ = run(capsys, *BASE, "-o", str(out))
    assert code == 0 and out.exists() and part_files(out) == []


class _Clock:
    """A clock that tests move by hand (the report measures time; the tests must not)."""

    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_a_long_run_tells_its_run_time_and_progress():
    # 3600 s at 1000 Hz passed every check and would run for hours, printing nothing
    import io

    from cmtool.cli.simulate_cmd import RunTimeReport

    clock, err = _Clock(), io.StringIO()
    report = RunTimeReport(694_801_737, 1, 5.18e-6, 3600.0, clock=clock,
                           write=lambda line: print(line, file=err))
    assert err.getvalue() == (
        "cmtool simulate: 3600 s simulated is 6.95e8 integrator steps of 5.18 us, with the "
        "run-in before t = 0; estimating "
        "the run time from the first few seconds (Ctrl-C stops the run)\n")
    total = 3_600_000
    clock.now += 4.0  # set-up and the first block, slower: not measured
    report.progress(700, total)
    clock.now += 1.0
    report.progress(1400, total)  # within the warm-up: nothing yet
    clock.now += 1.0
    report.progress(2100, total)  # 1400 samples in 2 s: 700 per second
    lines = err.getvalue().splitlines()
    assert lines[1:] == ["cmtool simulate: about 1 h 26 min in all, 1 h 26 min from now "
                         "(measured on the first 2 s)"]
    clock.now += 30.0
    report.progress(23100, total)  # before the next minute: quiet
    assert len(err.getvalue().splitlines()) == 2
    clock.now += 30.0
    report.progress(44100, total)
    assert err.getvalue().splitlines()[2:] == ["cmtool simulate: 1 % done, about 1 h 25 min left"]


def test_a_long_run_reports_both_passes_of_a_noisy_run_and_no_lines_under_a_bar():
    from cmtool.cli.simulate_cmd import RunTimeReport

    clock, written = _Clock(), []
    report = RunTimeReport(2 * 10**8, 2, 5e-6, 500.0, clock=clock, write=written.append,
                           lines=False)
    assert ("2e8 integrator steps of 5 us, with the run-in before t = 0 (twice: sensor noise"
            in written[0])
    for k in range(1, 200):
        report.progress(1000 * k, 2 * 25_000_000)
        clock.now += 1.0
    assert len(written) == 2 and "in all" in written[1]  # the bar shows the progress


@pytest.mark.parametrize("quiet", [False, True])
def test_the_cli_announces_a_long_run_unless_quiet(capsys, tmp_path, monkeypatch, quiet):
    import cmtool.cli.simulate_cmd as cmd

    monkeypatch.setattr(cmd, "LONG_RUN_STEPS", 1000)  # this short run counts as long
    args = [*ISSUE_ARGS, "--duration-s", "0.05", "-o", str(tmp_path / "x.h5")]
    code, _, err = run(capsys, *args, *(["-q"] if quiet else []))
    assert code == 0
    if quiet:
        assert err == ""
    else:
        # 1e4 steps of the 0.05 s asked for and as many of the run-in before t = 0
        assert err.startswith("cmtool simulate: 0.05 s simulated is 2e4 integrator steps of "
                              "5 us, with the run-in before t = 0; estimating the run time")


@pytest.mark.parametrize(("seconds", "text"), [
    (40.4, "40 s"), (250, "4 min 10 s"), (2700, "45 min"), (3585, "1 h 00 min"),
    (7540, "2 h 06 min")])
def test_run_times_are_told_without_false_precision(seconds, text):
    from cmtool.cli.simulate_cmd import _duration

    assert _duration(seconds) == text  # 59 min 45 s read "60 min"


def test_a_long_run_under_a_progress_bar_keeps_stdout_for_the_result(capsys, tmp_path,
                                                                     monkeypatch):
    # with a bar drawn the announcement went through tqdm.write, to stdout
    pytest.importorskip("tqdm")
    import sys

    import cmtool.cli.simulate_cmd as cmd

    monkeypatch.setattr(cmd, "LONG_RUN_STEPS", 1000)
    monkeypatch.setattr(cmd, "show_progress", lambda args: True)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    args = [*ISSUE_ARGS, "--duration-s", "0.05", "-o", str(tmp_path / "x.h5")]
    code, out, err = run(capsys, *args)
    assert code == 0
    assert "integrator steps" not in out and len(out.splitlines()) == 1
    assert "cmtool simulate: 0.05 s simulated is 2e4 integrator steps" in err


@pytest.mark.parametrize("name", ["x.csv", "x", "x.h5.part"])
def test_a_recording_name_that_is_not_hdf5_is_refused(capsys, tmp_path, name):
    # simulate wrote HDF5 under any name, which trend and report then never found in a folder
    code, _, err = run(capsys, *BASE, "-o", str(tmp_path / name))
    assert_one_line_error(code, err, "must end in .h5 or .hdf5")
    assert list(tmp_path.iterdir()) == []


def test_the_summary_keeps_a_path_with_a_newline_on_one_line(capsys, tmp_path):
    folder = tmp_path / "run\n2"
    folder.mkdir()
    code, out, _ = run(capsys, *ISSUE_ARGS, "--duration-s", "0.05", "-o", str(folder / "x.h5"))
    assert code == 0 and len(out.splitlines()) == 1 and "run\\n2" in out


@pytest.mark.parametrize(("extra", "match"), [
    # said "the 'fs' parameter" and "raise fs", which the command line does not have
    (["--fs", "1e9"], "Invalid value for --fs: 1e+09 Hz needs integrator steps of at most "
                      "1/fs = 1e-09 s"),
    (["--fs", "1", "--duration-s", "10"], "about 523 MB (at most 256 MB); raise --fs to at "
                                          "least 2.11 Hz."),
    # blamed fs, and printed the buffer as a 300-digit number of MB
    (["--transfer-hz", "1e300"], "Invalid value for --transfer-hz: 1e+300 Hz sets the "
                                 "integrator step: at --fs 20000 Hz that is 1.25e+297 "
                                 "integrator steps"),
])
def test_a_rate_the_step_rule_refuses_is_said_in_the_options_names(capsys, tmp_path, extra,
                                                                     match):
    code, _, err = run(capsys, *BASE, *extra, "-o", str(tmp_path / "x.h5"))
    assert_one_line_error(code, err, match)
    assert "'fs'" not in err and "transfer_frequency" not in err and " fs " not in err
    assert len(err) < 400, err


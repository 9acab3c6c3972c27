"""``cmtool simulate``: flags of the issue, the file it writes, one-line errors."""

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
    (["--defect-width-mm", "-0.5"], "'width'"),
    (["--defect-width-mm", "6"], "element diameter"),
    (["--fs", "3000"], "'fs'"),
    (["--duration-s", "0"], "'duration'"),
    (["--load-n", "0"], "--load-n"),
    (["--slip", "-1"], "'slip'"),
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

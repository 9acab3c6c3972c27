"""The diagnosis configuration of ``--config``: a value it cannot use is refused at once."""

from __future__ import annotations

import json

import pytest

from cli_helpers import assert_one_line_error, run


@pytest.mark.parametrize("seconds", ["1e-9", "0.0009"])
def test_a_config_segment_too_short_to_resolve_a_line_is_refused(capsys, tmp_path, sample_dir,
                                                                 seconds):
    # segment_seconds = 1e-9 was taken, and every file came out inconclusive
    cfg = tmp_path / "cfg.toml"
    cfg.write_text(f"segment_seconds = {seconds}\n")
    code, out, err = run(capsys, "diagnose", str(sample_dir / "outer_race_co_rotation.h5"),
                         "--config", str(cfg), "--jobs", "1")
    assert_one_line_error(code, err, "'segment_seconds' parameter. Allowed values are segments "
                                     "from 0.001 s")
    assert f"got {float(seconds)!r}" in err and out == ""


def test_the_shortest_segment_is_taken(capsys, tmp_path, sample_dir):
    cfg = tmp_path / "cfg.toml"
    cfg.write_text("segment_seconds = 0.001\n")
    code, out, _ = run(capsys, "diagnose", str(sample_dir / "outer_race_co_rotation.h5"),
                       "--config", str(cfg), "--jobs", "1", "--json")
    assert code == 0 and json.loads(out)["fault"] in ("inconclusive", "outer_race")

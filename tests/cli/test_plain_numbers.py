"""Numeric options take plain numbers only: not all that float() and int() accept."""

from __future__ import annotations

import json

import pytest

from cli_helpers import assert_one_line_error, run


@pytest.mark.parametrize("text", ["1_000", " 1000", "1000 ", "\uff11\uff10\uff10\uff10",
                                  "1e400", "-1e400", "inf", "nan", "0x10", ""])
def test_a_float_option_takes_a_plain_number_only(capsys, text):
    # float() takes '1_000', ' 1000' and fullwidth digits, and '1e400' is inf
    code, _, err = run(capsys, "frequencies", "--bearing", "nu1004", "--inner-rpm", text)
    assert_one_line_error(code, err, "argument --inner-rpm: not a")
    assert repr(text) in err


@pytest.mark.parametrize(("argv", "option"), [
    (["simulate", "--bearing", "nu1004", "--inner-rpm", "1000", "--load-n", "500", "-o", "x.h5",
      "--max-harmonic", "1_0"], "--max-harmonic"),
    (["simulate", "--bearing", "nu1004", "--inner-rpm", "1000", "--load-n", "500", "-o", "x.h5",
      "--seed", "1_0"], "--seed"),
    (["diagnose", "x.h5", "--jobs", "1_0"], "--jobs"),
    (["trend", "x", "--baseline", " 3"], "--baseline"),
    (["report", "x", "-o", "r.html", "--plots-per-asset", "\uff13"], "--plots-per-asset"),
    (["dataset", "spec.toml", "-o", "out", "--jobs", "2_0"], "--jobs"),
    (["reproduce", "--workers", "1_0"], "--workers"),
], ids=lambda v: v[-1] if isinstance(v, list) else None)
def test_an_integer_option_takes_plain_digits_only(capsys, tmp_path, monkeypatch, argv, option):
    # int() takes '1_0', ' 3' and fullwidth digits
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, *argv)
    assert_one_line_error(code, err, f"argument {option}: not an integer: {argv[-1]!r}")


@pytest.mark.parametrize("text", ["1000", "-625", "+1.5e3", ".5", "5.", "1E3", "-0"])
def test_plain_numbers_are_still_taken(capsys, text):
    code, out, _ = run(capsys, "frequencies", "--bearing", "nu1004", "--inner-rpm", "1000",
                       "--outer-rpm", text, "--json")
    assert code == 0 and json.loads(out)["outer_race_rpm"] == float(text)


@pytest.mark.parametrize("text", ["-0", "-0.0", "-0e5", "-.0"])
def test_minus_zero_is_zero_and_printed_without_its_sign(capsys, text):
    # it printed "inner -0 rpm" and "inner_race_rpm": -0.0
    code, out, _ = run(capsys, "frequencies", "--bearing", "nu1004", "--inner-rpm", text,
                       "--outer-rpm", "100")
    assert code == 0 and out.startswith("nu1004: inner 0 rpm, outer 100 rpm (stationary inner ")
    code, out, _ = run(capsys, "frequencies", "--bearing", "nu1004", "--inner-rpm", "100",
                       "--outer-rpm", text, "--json")
    assert code == 0 and '"outer_race_rpm": 0.0,' in out and "-0.0" not in out

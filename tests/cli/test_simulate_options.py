"""Every option of ``cmtool simulate`` is refused in its own name, with the value as typed."""

from __future__ import annotations

import json

import pytest

from cmtool.bearing import get_bearing

from cli_helpers import assert_one_line_error, run

_SIMULATE = ["simulate", "--bearing", "nu1004", "--inner-rpm", "1000", "--duration-s", "0.05"]

# The model's names of these parameters (in SI units): a refusal must not say them.
_MODEL_NAMES = ("transfer_frequency", "radial_load", "'slip'", "snr_db", "time_step",
                "max_harmonic", "'unbalance", "'fs'", "'duration'", "'width'", "'depth'")


@pytest.mark.parametrize(("options", "said"), [
    (["--load-n", "500", "--transfer-hz", "0"], "argument --transfer-hz: must be a number > 0, "
                                                "got '0'"),
    (["--load-n", "-300"], "argument --load-n: must be a number >= 0, got '-300'"),
    (["--load-n", "500", "--slip", "0.9"], "argument --slip: must be a number from 0 to 0.5, "
                                           "got '0.9'"),
    (["--load-n", "500", "--slip", "-0.1"], "argument --slip: must be a number from 0 to 0.5, "
                                            "got '-0.1'"),
    (["--load-n", "500", "--snr-db", "400"], "argument --snr-db: must be a number from -300 to "
                                             "300, got '400'"),
    (["--load-n", "500", "--time-step-us", "-1"], "argument --time-step-us: must be a number > "
                                                  "0, got '-1'"),
    (["--load-n", "500", "--max-harmonic", "0"], "argument --max-harmonic: must be an integer "
                                                 ">= 1, got '0'"),
    (["--load-n", "500", "--unbalance-n", "-1", "0"], "argument --unbalance-n: must be a number "
                                                      ">= 0, got '-1'"),
    (["--load-n", "500", "--fs", "0"], "argument --fs: must be a number > 0, got '0'"),
    (["--load-n", "500", "--duration-s", "-1"], "argument --duration-s: must be a number > 0, "
                                                "got '-1'"),
    (["--load-n", "500", "--fault", "inner", "--defect-width-mm", "0"],
     "argument --defect-width-mm: must be a number > 0, got '0'"),
    (["--load-n", "500", "--fault", "inner", "--defect-depth-mm", "-1"],
     "argument --defect-depth-mm: must be a number > 0, got '-1'"),
    (["--load-n", "500", "--fault", "rolling-element", "--defect-width-mm", "6"],
     "--defect-width-mm 6: the defect must be narrower than the element diameter of the "
     "bearing (5.4 mm)"),
    (["--load-n", "1e12"], "--load-n: 1e+12 N would compress one element by"),
    (["--load-n", "500", "--fault", "inner", "--fs", "100"],
     "--fs 100: the highest fault line is 127.2 Hz, and 10 harmonics of it (--max-harmonic) "
     "need --fs above 2544.09 Hz"),
    (["--load-n", "500", "--duration-s", "1e12"], "--duration-s 1e+12 at --fs 50000 is 5e+16 "
                                                  "samples per channel"),
    (["--load-n", "500", "--duration-s", "1e-6"], "--duration-s 1e-06 at --fs 50000 holds "
                                                  "fewer than two samples"),
    (["--load-n", "500", "--unbalance-n", "1e12", "0"],
     "--load-n and --unbalance-n: 1e+12 N would compress one element by"),
], ids=lambda v: " ".join(v) if isinstance(v, list) else None)
def test_simulate_names_the_option_and_the_value_typed(capsys, tmp_path, options, said):
    # they named the model's parameters: 'transfer_frequency', 'radial_load', 'slip', ...
    out = tmp_path / "x.h5"
    code, _, err = run(capsys, *_SIMULATE, *options, "-o", str(out))
    assert_one_line_error(code, err, said)
    assert not any(name in err for name in _MODEL_NAMES), err
    assert not out.exists()


def _crowded_bearing(tmp_path):
    # 17 elements: 21.2 deg apart, less than a 5.3 mm defect spans of the inner race
    path = tmp_path / "crowded.json"
    path.write_text(json.dumps({**get_bearing("nu1004").to_dict(), "n_elements": 17,
                                "designation": None}))
    return path


def test_simulate_names_a_defect_wider_than_the_element_spacing(capsys, tmp_path):
    out = tmp_path / "x.h5"
    code, _, err = run(capsys, "simulate", "--bearing", str(_crowded_bearing(tmp_path)),
                       "--inner-rpm", "1000", "--duration-s", "0.05", "--load-n", "500",
                       "--fault", "inner", "--defect-width-mm", "5.3", "-o", str(out))
    assert_one_line_error(code, err, "--defect-width-mm 5.3: the defect spans 23.7 deg of the "
                                     "inner race, more than the element spacing (21.2 deg)")
    assert "'width'" not in err and not out.exists()


def test_the_width_checks_of_the_command_line_are_those_of_the_model(tmp_path):
    # the command line says them with its options; the model must refuse the same widths
    from cmtool.exceptions import InvalidParameterError
    from cmtool.model._defects import LocalizedDefect

    for bearing, location, width_mm in (
            (get_bearing("nu1004"), "rolling_element", 6.0),
            (get_bearing(str(_crowded_bearing(tmp_path))), "inner_race", 5.3)):
        with pytest.raises(InvalidParameterError, match="'width' parameter"):
            LocalizedDefect(location=location, width=width_mm * 1e-3).check(bearing)
    LocalizedDefect(location="inner_race", width=5e-3).check(get_bearing("nu1004"))


def test_a_valid_simulation_is_still_written(capsys, tmp_path):
    out = tmp_path / "x.h5"
    code, stdout, err = run(capsys, *_SIMULATE, "--load-n", "500", "--slip", "0.5",
                            "--snr-db", "-300", "--fault", "inner", "--defect-width-mm", "5",
                            "--unbalance-n", "0", "0", "-o", str(out))
    assert code == 0 and err == "" and out.exists() and "inner_race" in stdout

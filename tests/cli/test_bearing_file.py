"""A JSON bearing file given with ``--bearing``: a repeated key is refused, naming it."""

from __future__ import annotations

import json

from cmtool.bearing import get_bearing

from cli_helpers import assert_one_line_error, run


def test_a_json_bearing_file_with_a_repeated_key_is_refused(capsys, tmp_path):
    # json.loads keeps the last value of a repeated key: 13 elements became 99 without a word
    values = get_bearing("nu1004").to_dict()
    text = json.dumps(values)[:-1] + ', "n_elements": 99}'
    path = tmp_path / "b.json"
    path.write_text(text)
    code, _, err = run(capsys, "frequencies", "--bearing", str(path), "--inner-rpm", "1000")
    assert_one_line_error(code, err, f"Bearing file {str(path)!r} gives the key 'n_elements' "
                                     "more than once")


def test_a_repeated_key_in_the_bearing_table_of_a_json_file_is_refused(capsys, tmp_path):
    path = tmp_path / "b.json"
    body = json.dumps(get_bearing("nu1004").to_dict())
    path.write_text('{"bearing": ' + body[:-1] + ', "pitch_diameter_m": 0.05}}')
    code, _, err = run(capsys, "frequencies", "--bearing", str(path), "--inner-rpm", "1000")
    assert_one_line_error(code, err, "gives the key 'pitch_diameter_m' more than once")


def test_a_json_bearing_file_without_repeats_is_read_as_before(tmp_path):
    path = tmp_path / "b.json"
    path.write_text(json.dumps({"bearing": get_bearing("nu1004").to_dict()}))
    assert get_bearing(str(path)) == get_bearing("nu1004")

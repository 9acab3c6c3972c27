"""``cmtool dataset``: runs, progress, one-line errors with exit code 2, --resume."""

from __future__ import annotations

import json
import tomllib

import pytest

from cmtool.cli import main
from cmtool.dataset import read_labels, verify_dataset

from dataset_helpers import REPO, SMALL_SPEC


def _toml(spec: dict) -> str:
    """A tiny TOML writer for the spec tables (numbers, strings, lists, inline tables)."""
    def value(v):
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, bool):
            return "true" if v else "false"
        return repr(v)

    lines = []
    for table, keys in spec.items():
        lines.append(f"[{table}]")
        lines.extend(f"{k} = {value(v)}" for k, v in keys.items())
    text = "\n".join(lines) + "\n"
    assert tomllib.loads(text) == spec
    return text


@pytest.fixture
def spec_file(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(_toml(SMALL_SPEC))
    return path


def test_cli_generates_and_summarises(spec_file, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["dataset", str(spec_file), "-o", str(out), "--jobs", "1"]) == 0
    captured = capsys.readouterr()
    assert "10 samples in 5 shards" in captured.out and "serial engine" in captured.out
    assert verify_dataset(out) == ()
    assert len(read_labels(out)) == 10


def test_cli_summary_keeps_a_folder_with_a_newline_on_one_line(spec_file, tmp_path, capsys):
    out = tmp_path / "run\n2"
    assert main(["dataset", str(spec_file), "-o", str(out), "--jobs", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1 and "run\\n2" in lines[0]


def test_cli_an_empty_output_name_is_refused(spec_file, tmp_path, capsys, monkeypatch):
    # "" was the working folder
    monkeypatch.chdir(tmp_path)
    assert main(["dataset", str(spec_file), "-o", "", "--jobs", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "The output folder is" in err and "name a folder" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["small.toml"]


def test_cli_quiet_prints_nothing(spec_file, tmp_path, capsys):
    assert main(["dataset", str(spec_file), "-o", str(tmp_path / "out"), "--jobs", "1",
                 "-q"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_cli_progress_bar_shows_rate_and_eta(spec_file, tmp_path, capsys, monkeypatch):
    import cmtool.cli.dataset_cmd as cmd

    monkeypatch.setattr(cmd, "show_progress", lambda args: not args.quiet)
    assert main(["dataset", str(spec_file), "-o", str(tmp_path / "out"), "--jobs", "1"]) == 0
    err = capsys.readouterr().err
    assert "10/10" in err and "rec/s" in err and "<00:00" in err


def test_cli_bad_spec_is_one_line_and_exit_2(spec_file, tmp_path, capsys):
    spec_file.write_text(spec_file.read_text().replace("load_n =", "lod_n ="))
    out = tmp_path / "out"
    assert main(["dataset", str(spec_file), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "Unknown key 'parameters.lod_n'" in err
    assert not out.exists()


@pytest.mark.parametrize("args", [["--jobs", "0"], ["--jobs", "two"]])
def test_cli_bad_jobs_is_a_usage_error(spec_file, tmp_path, capsys, args):
    assert main(["dataset", str(spec_file), "-o", str(tmp_path / "out"), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "argument --jobs" in err
    assert not (tmp_path / "out").exists()


def test_cli_missing_spec_file(tmp_path, capsys):
    assert main(["dataset", str(tmp_path / "nope.toml"), "-o", str(tmp_path / "out")]) == 2
    assert "Cannot read dataset spec" in capsys.readouterr().err


def test_cli_resume(spec_file, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["dataset", str(spec_file), "-o", str(out), "--jobs", "1", "-q"]) == 0
    assert main(["dataset", str(spec_file), "-o", str(out), "--jobs", "1"]) == 2
    assert "pass --resume" in capsys.readouterr().err
    (out / "shard-00004.h5").unlink()
    assert main(["dataset", str(spec_file), "-o", str(out), "--jobs", "1", "--resume"]) == 0
    assert "1 computed, 4 kept from the earlier run" in capsys.readouterr().out
    assert verify_dataset(out) == ()


def test_cli_resume_of_a_malformed_manifest_is_one_line_naming_file_and_field(
        spec_file, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["dataset", str(spec_file), "-o", str(out), "--jobs", "1", "-q"]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["shards"]["shard-00002.h5"] = 5  # was AttributeError: 'int' object has no 'get'
    (out / "manifest.json").write_text(json.dumps(manifest))
    assert main(["dataset", str(spec_file), "-o", str(out), "--jobs", "1", "--resume"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert str(out / "manifest.json") in err
    assert 'field shards["shard-00002.h5"] is the JSON number 5, not an object' in err


def test_example_spec_runs(tmp_path, capsys):
    # its run time is measured by bench/bench_dataset.py, not asserted here
    code = main(["dataset", str(REPO / "examples" / "dataset.toml"), "-o", str(tmp_path / "ex"),
                 "--jobs", "2"])
    assert code == 0
    labels = read_labels(tmp_path / "ex")
    assert len(labels) == 36
    assert {row["split"] for row in labels} == {"train", "validation", "test"}
    assert verify_dataset(tmp_path / "ex") == ()

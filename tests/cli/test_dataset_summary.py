"""CLI: the line ``cmtool dataset`` prints when it is done."""

from cli_helpers import run

SPEC = """
[dataset]
name = "tiny"
seed = 1
sampling = "lhs"
count = 2
duration_s = 0.02
fs_hz = 20000
samples_per_shard = 1

[parameters]
fault_type = ["none"]
inner_rpm = 1200
outer_rpm = 0
rotation = ["stationary outer race"]
load_n = 200

[split]
train = 1.0
"""


def test_dataset_echoes_its_folder_as_typed_and_says_when_nothing_was_left(
        capsys, tmp_path, monkeypatch):
    # "... in /abs/path/my_dataset", where the other commands echo a path as typed; and a
    # --resume that found every shard kept said "0.0 samples/s, serial engine"
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tiny.toml").write_text(SPEC)
    code, out, _ = run(capsys, "dataset", "tiny.toml", "-o", "my_dataset", "--jobs", "1")
    assert code == 0
    assert out.startswith("2 samples in 2 shards in my_dataset (2 computed; ")
    assert str(tmp_path) not in out
    code, out, _ = run(capsys, "dataset", "tiny.toml", "-o", "my_dataset", "--jobs", "1",
                       "--resume")
    assert code == 0
    assert out == ("2 samples in 2 shards in my_dataset: nothing left to do, every shard was "
                   "kept from the earlier run\n")

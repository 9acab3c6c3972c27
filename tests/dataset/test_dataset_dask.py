"""The Dask engine on a real cluster (a scheduler and two worker processes on 127.0.0.1)."""

from __future__ import annotations

import json
import time

from cmtool.dataset import generate_dataset, verify_dataset

from dataset_helpers import folder_digest


def test_dask_cluster_gives_the_local_result_bit_for_bit(dask_scheduler, small_spec, tmp_path):
    local = generate_dataset(small_spec, tmp_path / "local", jobs=2)
    assert local.engine == "local"
    calls = []
    remote = generate_dataset(small_spec, tmp_path / "dask", scheduler=dask_scheduler,
                              progress=lambda done, total: calls.append(done))
    assert remote.engine == "dask"
    assert remote.computed_shards == local.computed_shards
    assert verify_dataset(tmp_path / "dask") == ()
    assert folder_digest(tmp_path / "dask") == folder_digest(tmp_path / "local")
    assert calls[-1] == 10 and sorted(calls) == calls


def test_dask_resume_computes_only_the_missing_shard(dask_scheduler, small_spec, tmp_path):
    out = tmp_path / "out"
    generate_dataset(small_spec, out, jobs=1)
    reference = folder_digest(out)
    (out / "shard-00002.h5").unlink()
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["complete"] = False
    (out / "manifest.json").write_text(json.dumps(manifest))
    result = generate_dataset(small_spec, out, scheduler=dask_scheduler, resume=True)
    assert result.computed_shards == ("shard-00002.h5",)
    assert len(result.reused_shards) == 4
    assert folder_digest(out) == reference


def test_an_existing_client_is_used_and_left_open(dask_scheduler, small_spec, tmp_path):
    import distributed

    with distributed.Client(dask_scheduler, set_as_default=False) as client:
        result = generate_dataset(small_spec, tmp_path / "out", scheduler=client)
        assert result.engine == "dask" and result.n_workers == 2
        assert client.status == "running"
        assert client.submit(sum, [1, 2], pure=False).result() == 3
    assert verify_dataset(tmp_path / "out") == ()


def test_a_stopped_dask_run_leaves_no_part_file(dask_scheduler, tmp_path):
    # a cancelled task that was running went on, its .part file in the folder; it stayed
    # there for as long as the task ran, for good if its worker was ended meanwhile
    import distributed
    import pytest

    spec = {"dataset": {"seed": 1, "sampling": "grid", "duration_s": 0.5,
                        "samples_per_shard": 1},
            "parameters": {"fault_type": ["none", "outer_race", "inner_race",
                                          "rolling_element"], "inner_rpm": 1000}}
    out = tmp_path / "out"

    def parts():
        return sorted(p.name for p in out.iterdir() if p.name.endswith(".part"))

    def stop_while_writing(done, total):
        deadline = time.monotonic() + 120
        while not parts() and time.monotonic() < deadline:
            time.sleep(0.01)
        assert parts(), "no worker started a shard"
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        generate_dataset(spec, out, scheduler=dask_scheduler, progress=stop_while_writing)
    assert parts() == []
    with distributed.Client(dask_scheduler, set_as_default=False) as client:
        deadline = time.monotonic() + 300  # the cancelled tasks end: their rename fails
        while any(client.processing().values()) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not any(client.processing().values())
    assert parts() == []
    result = generate_dataset(spec, out, scheduler=dask_scheduler, resume=True)
    assert result.n_samples == 4 and verify_dataset(out) == ()


def test_a_stopped_dask_history_run_publishes_no_recording_afterwards(dask_scheduler, tmp_path):
    # a cancelled batch task went on to its next recordings and published them after the
    # run had stopped: files no manifest records appeared in the asset folders
    import distributed
    import pytest

    spec = {"dataset": {"name": "h", "seed": 11, "duration_s": 0.5, "fs_hz": 25600,
                        "samples_per_shard": 4},
            "parameters": {"inner_rpm": 1000, "outer_rpm": -625, "load_n": 300},
            "history": {"start": "2026-04-01T06:00:00+02:00", "interval_h": 12, "count": 4,
                        "noise_rms_m_s2": 0.5,
                        "assets": [{"name": "m1", "measurement_point": "DE"},
                                   {"name": "m2", "measurement_point": "DE"}]}}
    out = tmp_path / "out"

    def files(suffix):
        return sorted(str(p.relative_to(out)) for p in out.rglob(f"*{suffix}"))

    def stop_within_a_batch(done, total):
        # a batch's first recording is written: its task simulates the next one now
        deadline = time.monotonic() + 120
        while not files(".h5") and time.monotonic() < deadline:
            time.sleep(0.01)
        assert files(".h5"), "no worker wrote a recording"
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        generate_dataset(spec, out, scheduler=dask_scheduler, progress=stop_within_a_batch)
    left = files(".h5")

    def running(dask_worker):  # a cancelled task is still executing on its worker
        return len(dask_worker.state.executing) + len(dask_worker.state.long_running)

    with distributed.Client(dask_scheduler, set_as_default=False) as client:
        deadline = time.monotonic() + 300  # the cancelled tasks end
        while any(client.run(running).values()) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not any(client.run(running).values())
    assert files(".h5") == left and files(".part") == []
    result = generate_dataset(spec, out, scheduler=dask_scheduler, resume=True)
    assert result.n_samples == 8 and verify_dataset(out) == ()

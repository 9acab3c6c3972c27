"""Every record of ../shared/data/real/MANIFEST.json reads through the importer.

CWRU and MFPT files have their own readers; the HIT-SM and UESTC files are
plain .mat files with one data variable, read by :func:`cmtool.io.read_mat`.
The folder is outside the repository; without it every case skips, saying so.
"""

import json

import numpy as np
import pytest

from cmtool.cli import main
from cmtool.io import detect_format, read_recording

import real_data


def _manifest_files():
    try:
        return [e["file"] for e in
                json.loads((real_data.ROOT / "MANIFEST.json").read_text())["files"]]
    except (OSError, ValueError, KeyError):
        return ["(manifest absent)"]


def _options(entry):
    """What the user must give for this record: what the file itself does not store."""
    name = entry["file"]
    if name.startswith("cwru"):
        no_rpm = "no RPM variable" in entry.get("shaft_speed_source", "")
        return {"fs": entry["sampling_rate_hz"],
                **({"rpm": entry["shaft_speed_rpm"]} if no_rpm else {})}
    if name.startswith("hitsm"):
        return {"fs": entry["sampling_rate_hz"]}
    return {}  # MFPT and UESTC files store their sample rate


FORMAT = {"cwru": "cwru-mat", "mfpt": "mfpt-mat", "hitsm": "mat", "uestc": "mat"}


def test_the_manifest_lists_57_records_from_all_four_sources(real_manifest, pinned_manifest):
    assert len(real_manifest) == 57
    assert {name.split("_")[0] for name in real_manifest} == set(FORMAT)


def test_every_record_comes_from_a_known_source(real_manifest):
    assert {name.split("_")[0] for name in real_manifest} <= set(FORMAT)


@pytest.mark.parametrize("name", _manifest_files())
def test_every_manifest_record_is_read(name, real_data_dir, real_manifest):
    entry = real_manifest[name]
    path = real_data_dir / name
    assert detect_format(path) == FORMAT[name.split("_")[0]]
    rec = read_recording(path, **_options(entry))
    assert rec.fs == entry["sampling_rate_hz"]
    first = entry["channels"][0]
    assert rec.n_samples == first["n_samples"]
    assert np.isfinite(rec.data).all() and rec.data.std() > 0
    if name.startswith(("hitsm", "uestc")):
        assert rec.channel_names == (first["variable"],)
    if "rms" in first:  # the manifest's rms is taken about the mean
        np.testing.assert_allclose(rec.data[0].std(), first["rms"], rtol=1e-5)


@pytest.mark.parametrize("name, extra", [
    ("hitsm_spectraquest_IR2_600.mat", ["--fs", "51200", "--variable", "z10_1"]),
    ("uestc_I_800_1.mat", ["--variable", "Data"]),
])
def test_convert_reads_a_named_variable(name, extra, real_file, tmp_path, capsys):
    out = tmp_path / "r.h5"
    code = main(["convert", str(real_file(name)), "-o", str(out), "--bearing", "skf-6205",
                 "--inner-rpm", "600", *extra])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    rec = read_recording(out)
    assert rec.n_samples == 262144 and rec.condition.inner_race_rpm == 600
    assert rec.bearing.designation == "skf-6205"

import dataclasses

import pytest

from cmtool.diagnose import DiagnosisConfig
from cmtool.exceptions import InvalidParameterError


def test_replace_keeps_frozen_and_validates():
    cfg = dataclasses.replace(DiagnosisConfig(), tolerance=0.03)
    assert cfg.tolerance == 0.03
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.tolerance = 0.1  # type: ignore[misc]
    with pytest.raises(InvalidParameterError, match="'tolerance'"):
        dataclasses.replace(cfg, tolerance=0.5)


@pytest.mark.parametrize(("key", "value", "match"), [
    ("min_harmonics", 2, "'min_harmonics'"),
    ("preprocess", ("prewhiten", "fft"), "'preprocess'"),
    ("bands", (), "'bands'"),
    ("severity", "exact", "'severity'"),
    ("level_thresholds_mm", (1.0, 0.3), "'level_thresholds_mm'"),
])
def test_bad_values_are_rejected(key, value, match):
    with pytest.raises(InvalidParameterError, match=match):
        DiagnosisConfig(**{key: value})


def test_from_toml_round_trip_and_unknown_keys(tmp_path):
    good = tmp_path / "cfg.toml"
    good.write_text("[diagnose]\ntolerance = 0.025\nbands = ['full']\n")
    cfg = DiagnosisConfig.from_toml(good)
    assert cfg.tolerance == 0.025 and cfg.bands == ("full",)
    assert DiagnosisConfig.from_dict(cfg.to_dict()) == cfg
    bad = tmp_path / "bad.toml"
    bad.write_text("tolerence = 0.02\n")
    with pytest.raises(InvalidParameterError, match="Unknown diagnosis configuration key"):
        DiagnosisConfig.from_toml(bad)
    with pytest.raises(InvalidParameterError, match="not valid TOML"):
        (tmp_path / "broken.toml").write_text("tolerance = = 1")
        DiagnosisConfig.from_toml(tmp_path / "broken.toml")

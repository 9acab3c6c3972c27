import numpy as np
import pytest

from cmtool.diagnose import FaultClassifier, classifier_features, diagnose
from cmtool.diagnose._classifier import FEATURE_NAMES
from cmtool.exceptions import InvalidParameterError

from .conftest import TEST_SEED


def test_features_are_machine_independent_and_finite(sim):
    res = diagnose(sim("inner_race", "stationary", 0.5, 300.0, 10.0, TEST_SEED + 21))
    f = classifier_features(res)
    assert f.shape == (len(FEATURE_NAMES),)
    assert np.all(np.isfinite(f))
    # scaling the signal (another sensor gain) leaves the features unchanged
    rec = sim("inner_race", "stationary", 0.5, 300.0, 10.0, TEST_SEED + 21)
    scaled = rec.with_data(np.asarray(rec.data) * 7.0, "gain 7")
    g = classifier_features(diagnose(scaled))
    # ratios of the spectrum only; the tolerance covers float32 rounding of the data
    np.testing.assert_allclose(f, g, rtol=5e-3, atol=0.05)


def test_fit_predict_save_load(tmp_path, rng):
    X = np.r_[rng.normal(0, 1, (30, 4)), rng.normal(4, 1, (30, 4)), rng.normal(-4, 1, (30, 4))]
    y = np.array(["healthy"] * 30 + ["outer_race"] * 30 + ["inner_race"] * 30)
    clf = FaultClassifier(C=2.0).fit(X, y)
    assert clf.get_params()["C"] == 2.0
    assert (clf.predict(X) == y).mean() > 0.95
    np.testing.assert_allclose(clf.predict_proba(X).sum(axis=1), 1.0, rtol=1e-12, atol=0)
    clf.save(tmp_path / "c.json")
    again = FaultClassifier.load(tmp_path / "c.json")
    np.testing.assert_allclose(again.predict_proba(X), clf.predict_proba(X), rtol=1e-12,
                               atol=1e-12)


def test_bad_parameters_and_files(tmp_path, rng):
    with pytest.raises(InvalidParameterError, match="'C' parameter"):
        FaultClassifier(C=-1).fit(rng.normal(size=(4, 2)), ["a", "b", "a", "b"])
    (tmp_path / "x.json").write_text("{}")
    with pytest.raises(InvalidParameterError, match="not a cmtool fault classifier"):
        FaultClassifier.load(tmp_path / "x.json")


def test_shipped_classifier_is_optional_and_reports_both(sim):
    from cmtool.diagnose import DiagnosisConfig

    rec = sim("outer_race", "stationary", 1.0, 300.0, 10.0, TEST_SEED + 22)
    default = diagnose(rec)
    learned = diagnose(rec, config=DiagnosisConfig(classifier="builtin"))
    assert default.fault == "outer_race"
    assert learned.fault in ("healthy", "inner_race", "outer_race", "rolling_element")
    assert any("learned classifier" in n and "rule-based verdict was outer_race" in n
               for n in learned.notes)

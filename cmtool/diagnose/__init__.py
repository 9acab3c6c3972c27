"""Fault diagnosis of rolling bearings, referenced to the dynamic model.

Public API
----------
diagnose
    Recording -> :class:`DiagnosisResult`: fault type, evidence and severity.
DiagnosisConfig
    Frozen configuration (vary with ``dataclasses.replace``; ``from_toml``).
DiagnosisResult, FaultEvidence, LineMatch, SeverityEstimate, ModelPrediction
    Frozen results (``summary()``, ``to_dict()``, ``plot()``).
Verdict, SeverityLevel
    The classes (healthy, inner_race, outer_race, rolling_element,
    inconclusive) and the severity levels (none, incipient, moderate, severe).
FaultClassifier, classifier_features, FEATURE_NAMES
    Optional learned classifier (scikit-learn), trained on simulations only,
    and its machine-independent features.
"""

from typing import Any

from ._classifier import FEATURE_NAMES, classifier_features
from ._config import DiagnosisConfig
from ._pipeline import diagnose
from ._results import (
    DiagnosisResult,
    FaultEvidence,
    LineMatch,
    ModelPrediction,
    SeverityEstimate,
    SeverityLevel,
    Verdict,
)

__all__ = [
    "FEATURE_NAMES",
    "DiagnosisConfig",
    "DiagnosisResult",
    "FaultClassifier",
    "FaultEvidence",
    "LineMatch",
    "ModelPrediction",
    "SeverityEstimate",
    "SeverityLevel",
    "Verdict",
    "classifier_features",
    "diagnose",
]


def __getattr__(name: str) -> Any:
    # FaultClassifier needs scikit-learn: import it only when asked for
    if name == "FaultClassifier":
        from ._learned import FaultClassifier

        return FaultClassifier
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

"""Fault diagnosis of rolling bearings with both races turning.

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
diagnosis_features, FEATURE_NAMES
    The diagnosis as a scale-free feature vector (for learning experiments).
order_map, OrderMap
    The order of the fault phase against time, at varying speed
    (``cmtool.plotting.plot_order_map`` draws it).
"""

from typing import TYPE_CHECKING, Any

from ._config import PREPROCESS_CHAINS, DiagnosisConfig
from ._features import FEATURE_NAMES, diagnosis_features
from ._results import (
    DiagnosisResult,
    FaultEvidence,
    LineMatch,
    ModelPrediction,
    SeverityEstimate,
    SeverityLevel,
    Verdict,
)

if TYPE_CHECKING:
    from ._order_map import OrderMap, order_map
    from ._pipeline import diagnose

__all__ = [
    "FEATURE_NAMES",
    "PREPROCESS_CHAINS",
    "DiagnosisConfig",
    "DiagnosisResult",
    "FaultEvidence",
    "LineMatch",
    "ModelPrediction",
    "OrderMap",
    "SeverityEstimate",
    "SeverityLevel",
    "Verdict",
    "diagnose",
    "diagnosis_features",
    "order_map",
]

# the analysis and the order map load cmtool.dsp, hence scipy.signal (about a second): the
# configuration and the results (read by the command line and the monitor) come without it
_LAZY = {"diagnose": "._pipeline", "order_map": "._order_map", "OrderMap": "._order_map"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

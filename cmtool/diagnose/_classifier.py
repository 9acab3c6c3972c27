"""Machine-independent features of a diagnosis, for the optional learned classifier.

The features do not depend on the machine: for each fault family the number
of harmonics found, its strength (line-to-noise-floor ratios, dB), the
line-to-floor ratios of its first two harmonics and of its strongest sideband,
and the impulsiveness of the band. Amplitudes in
physical units never enter, so a classifier trained on the model transfers to
real bearings. It is never required: the default result is rule-based.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ._results import DiagnosisResult

__all__ = ["FEATURE_NAMES", "classifier_features"]

_FAMILIES = ("inner_race", "outer_race", "rolling_element")
FEATURE_NAMES = tuple(
    f"{fam}_{what}" for fam in _FAMILIES
    for what in ("n_detected", "strength_db", "h1_db", "h2_db", "sideband_db")
) + ("impulsiveness", "load_zone_strength_db")


def classifier_features(result: DiagnosisResult) -> np.ndarray:
    """Return the machine-independent feature vector of a diagnosis, shape (17,).

    Examples
    --------
    >>> print(len(FEATURE_NAMES))
    17
    """
    out = []
    imp = 0.0
    for fam in _FAMILIES:
        ev = result.evidence_for(fam)
        if ev is None:
            out.extend([0.0] * 5)
            continue
        imp = ev.impulsiveness
        h = ev.harmonics
        sb = max((s.snr_db for s in ev.sidebands), default=0.0)
        out.extend([float(ev.n_detected), ev.strength_db, max(h[0].snr_db, 0.0),
                    max(h[1].snr_db, 0.0), max(sb, 0.0)])
    lz = result.evidence_for("load_zone")
    out.extend([float(np.clip(imp, -3.0, 50.0)), lz.strength_db if lz is not None else 0.0])
    return np.asarray(out, dtype=np.float64)

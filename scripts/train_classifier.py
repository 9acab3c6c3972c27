"""Train the optional FaultClassifier on simulated recordings only.

Usage (from the repository root)::

    python scripts/train_classifier.py [--n 240] [--out cmtool/diagnose/data/fault_classifier.json]

Recordings come from :func:`cmtool.model.simulate` with seeds 1_000_000 to
1_999_999 (the tests and benchmarks use seeds from 20_261_213 on, so they never
see a training recording). Each is diagnosed with the default rule-based
pipeline; the classifier learns from :func:`cmtool.diagnose.classifier_features`
(line-to-floor ratios in dB, harmonic counts, impulsiveness), which do not
depend on the machine's scale or sensor gain. The fitted model is a small JSON
file (a few kB). It is never used unless ``DiagnosisConfig(classifier=...)``
asks for it.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

FAULTS = ("healthy", "inner_race", "outer_race", "rolling_element")
SPEEDS = {"co": (1000.0, 625.0), "counter": (1000.0, -625.0), "stationary": (1000.0, 0.0),
          "fast": (1500.0, 0.0)}
SEED0 = 1_000_000


def _one(i: int) -> tuple[np.ndarray, str]:
    from cmtool import OperatingCondition, example_bearing
    from cmtool.diagnose import DiagnosisConfig, classifier_features, diagnose
    from cmtool.model import LocalizedDefect, ModelParameters, simulate

    rng = np.random.default_rng(SEED0 + i)
    fault = FAULTS[i % 4]
    inner, outer = SPEEDS[list(SPEEDS)[(i // 4) % len(SPEEDS)]]
    cond = OperatingCondition.from_rpm(inner, outer, radial_load=float(rng.uniform(100, 500)))
    width = float(rng.uniform(0.1, 2.0))
    defect = None if fault == "healthy" else LocalizedDefect(location=fault, width=width * 1e-3)
    rec = simulate(example_bearing(), cond, defect, duration=2.0, fs=51_200.0,
                   params=ModelParameters(snr_db=float(rng.uniform(-5, 10))),
                   rng=SEED0 + i).to_recording()
    # rule-based evidence only: the features must not depend on the model path
    res = diagnose(rec, config=DiagnosisConfig(severity="relative", prediction=False))
    return classifier_features(res), fault


def main(argv: list[str] | None = None) -> int:
    """Simulate, diagnose, fit and save; return the exit code."""
    ap = argparse.ArgumentParser(description="Train the optional fault classifier.")
    ap.add_argument("--n", type=int, default=240, help="simulated recordings")
    ap.add_argument("--out", default=str(REPO / "cmtool" / "diagnose" / "data" /
                                         "fault_classifier.json"))
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args(argv)
    from cmtool.diagnose import FaultClassifier

    with ProcessPoolExecutor(a.jobs) as pool:
        rows = list(pool.map(_one, range(a.n), chunksize=4))
    X = np.array([r[0] for r in rows])
    y = np.array([r[1] for r in rows])
    n_train = int(0.75 * len(y))
    clf = FaultClassifier(C=1.0).fit(X[:n_train], y[:n_train])
    held = float((clf.predict(X[n_train:]) == y[n_train:]).mean())
    clf = FaultClassifier(C=1.0).fit(X, y)
    clf.save(a.out)
    print(f"trained on {len(y)} simulated recordings; held-out accuracy (last 25 %) "
          f"{held * 100:.1f} %; written to {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

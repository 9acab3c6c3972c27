"""Fixtures shared by the whole test suite."""

from __future__ import annotations

import json
import os
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

REPO_ROOT = Path(__file__).resolve().parents[1]
SAMPLE_DATA = REPO_ROOT / "sample_data"
# Real third-party recordings live beside the checkout, never inside it.
REAL_DATA = Path(os.environ.get("CMTOOL_REAL_DATA", REPO_ROOT.parent / "shared" / "data" / "real"))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


@pytest.fixture(scope="session")
def real_data_dir() -> Path:
    """Folder of the real CWRU/MFPT recordings; skips the test when it is absent."""
    if not (REAL_DATA / "MANIFEST.json").is_file():
        pytest.skip("real CWRU/MFPT recordings not found in ../shared/data/real beside the "
                    "checkout (set CMTOOL_REAL_DATA to their folder)")
    return REAL_DATA


@pytest.fixture(scope="session")
def real_manifest(real_data_dir: Path) -> dict:
    """MANIFEST.json of the real recordings, entries keyed by file name."""
    manifest = json.loads((real_data_dir / "MANIFEST.json").read_text())
    return {entry["file"]: entry for entry in manifest["files"]}


@pytest.fixture(scope="session")
def sample_dir() -> Path:
    return SAMPLE_DATA

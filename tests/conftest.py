"""Fixtures shared by the whole test suite."""

from __future__ import annotations

import hashlib
import signal
from pathlib import Path

import matplotlib
import numpy as np
import pytest

import real_data  # bench/: where the real recordings are (pythonpath in pyproject.toml)

matplotlib.use("Agg")

REPO_ROOT = Path(__file__).resolve().parents[1]
SAMPLE_DATA = REPO_ROOT / "sample_data"


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


@pytest.fixture(scope="session")
def real_data_dir() -> Path:
    """Folder of the real recordings; skips the test when it is absent.

    A folder named by ``CMTOOL_REAL_DATA`` must be there: a mistyped name
    fails rather than skipping every real-data test.
    """
    if not real_data.available():
        if real_data.EXPLICIT:
            pytest.fail(f"CMTOOL_REAL_DATA={real_data.ROOT} holds no MANIFEST.json")
        pytest.skip("real recordings not found in ../shared/data/real beside the checkout "
                    "(set CMTOOL_REAL_DATA to their folder)")
    try:
        real_data.manifest_entries()
    except real_data.ManifestError as exc:  # the whole set is unreadable: every test says so
        pytest.fail(str(exc))
    return real_data.ROOT


@pytest.fixture(scope="session")
def real_manifest(real_data_dir: Path) -> dict:
    """MANIFEST.json of the real recordings, entries keyed by file name."""
    return {entry["file"]: entry for entry in real_data.manifest_entries(real_data_dir)
            if isinstance(entry, dict) and "file" in entry}


@pytest.fixture(scope="session")
def real_file(real_data_dir: Path, real_manifest: dict):
    """``real_file(name)``: a named record's path; skips where the manifest does not list it."""
    def path(name: str) -> Path:
        if name not in real_manifest:
            pytest.skip(f"{name} is not among the records of {real_data_dir}")
        assert (real_data_dir / name).is_file(), f"the manifest lists {name}, the folder lacks it"
        return real_data_dir / name
    return path


# The 57 records of ../shared/data/real that the real-data counts are pinned on: the first
# 16 hex digits of the SHA-256 of their sorted file names, one per line.
PINNED_MANIFEST = "501c892d94668412"


@pytest.fixture(scope="session")
def pinned_manifest(real_manifest: dict) -> None:
    """Skips a test of counts pinned on the shared manifest where the folder holds another set.

    The checks that hold for any set of records (every entry read and given a
    verdict, no fault claimed on a healthy record) do not use this fixture.
    """
    names = "\n".join(sorted(real_manifest)).encode()
    if hashlib.sha256(names).hexdigest()[:16] != PINNED_MANIFEST:
        pytest.skip(f"counts pinned on the 57 shared records; this manifest lists "
                    f"{len(real_manifest)} records, a different set")


@pytest.fixture(scope="session")
def sample_dir() -> Path:
    return SAMPLE_DATA


@pytest.fixture
def no_hang():
    """Fail, instead of blocking the suite, if the test waits on a FIFO (SIGALRM after 120 s)."""
    def fail(signum, frame):
        raise AssertionError("blocked on a FIFO")

    old = signal.signal(signal.SIGALRM, fail)
    signal.alarm(120)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)

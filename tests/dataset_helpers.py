"""Helpers shared by the dataset tests (imported by name: this folder is on sys.path)."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

# 10 short samples of the real model in 5 shards: every fault type and rotation sense,
# with noise and slip so that the seeds matter.
SMALL_SPEC = {
    "dataset": {"name": "small", "seed": 424242, "sampling": "lhs", "count": 10,
                "duration_s": 0.05, "fs_hz": 50_000, "samples_per_shard": 2},
    "parameters": {
        "fault_type": ["none", "inner_race", "outer_race", "rolling_element"],
        "fault_size_mm": {"min": 0.3, "max": 1.0},
        "inner_rpm": {"min": 900, "max": 1500},
        "outer_rpm": {"min": 300, "max": 600},
        "rotation": ["co-rotation", "counter-rotation", "stationary outer race"],
        "load_n": {"min": 150, "max": 400},
        "slip": 0.01,
        "snr_db": 20.0,
    },
    "split": {"train": 0.6, "validation": 0.2, "test": 0.2},
}


def subprocess_env() -> dict[str, str]:
    """Environment in which a child process imports this checkout's cmtool."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
    return env


def folder_digest(folder: Path, pattern: str = "*") -> dict[str, str]:
    """SHA-256 of every file of ``folder`` that matches ``pattern``, by name."""
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.glob(pattern)) if p.is_file()}

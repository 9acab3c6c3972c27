"""What importing cmtool's packages costs a service that never plots or generates datasets."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]


def test_import_of_synth_leaves_scipy_signal_unloaded():
    # scipy.signal takes about a second to import; only MeasurementChain.apply needs it
    code = ("import sys, cmtool.synth, cmtool.model; "
            "print(sorted(m for m in ('scipy.signal', 'matplotlib', 'dask') if m in sys.modules))")
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, cwd=REPO_ROOT, timeout=60, check=True)
    assert out.stdout.strip() == "[]"
    assert out.stderr == ""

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


def test_import_in_a_host_without_argv():
    # an embedding host may leave sys.argv empty or unset: import cmtool raised
    # IndexError / AttributeError reading sys.argv[0]
    code = ("import sys\n"
            "sys.argv = []\nimport cmtool\n"
            "del sys.modules['cmtool'], sys.argv\nimport cmtool\n"
            "import signal\n"
            "print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)")
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, cwd=REPO_ROOT, timeout=60, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "True"

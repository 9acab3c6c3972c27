"""What ``import cmtool.diagnose`` loads: the results and the configuration without the DSP."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def _run(code: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, timeout=120, check=True)
    return proc.stdout.strip()


def test_importing_the_diagnosis_does_not_load_the_dsp():
    # the configuration and the results (the command line, the monitor) took scipy.signal,
    # numba and cmtool.dsp too: a second more before any of them was used
    out = _run("import sys, cmtool.diagnose as d\n"
               "d.DiagnosisConfig(); d.Verdict('healthy')\n"
               "print(sorted(m for m in ('cmtool.dsp', 'scipy.signal', 'numba',\n"
               "                         'cmtool.diagnose._pipeline') if m in sys.modules))")
    assert out == "[]"


def test_the_lazy_names_are_the_functions_and_listed():
    out = _run("import cmtool.diagnose as d\n"
               "from cmtool.diagnose import diagnose, order_map, OrderMap\n"
               "from cmtool.diagnose._pipeline import diagnose as f\n"
               "from cmtool.diagnose._order_map import order_map as g, OrderMap as h\n"
               "print(diagnose is f and order_map is g and OrderMap is h and d.diagnose is f,\n"
               "      set(d.__all__) <= set(dir(d)))\n"
               "try:\n"
               "    d.no_such_name\n"
               "except AttributeError as exc:\n"
               "    print(exc)")
    assert out.splitlines() == ["True True",
                                "module 'cmtool.diagnose' has no attribute 'no_such_name'"]

"""numba's compile cache goes to NUMBA_CACHE_DIR or a user cache folder, never into the package.

A cache inside an installed package survives ``pip uninstall`` and then
shadows an editable install (issue 14 item 1); see ``cmtool/_numba.py``.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "cmtool"

# compiles cached kernels of the dsp package (the model's use the same decorator); the
# order tracking's kernel was cached by numba itself, beside its source
_COMPILE = """
import numpy as np
from cmtool.dsp import angular_resample, erosion
import cmtool.model
erosion(np.arange(64.0), 5)
angular_resample(np.sin(np.arange(2000.0)), 1000.0, lambda t: 10.0 * t, samples_per_cycle=16)
"""


def _cache_files(folder):
    return sorted(p for p in Path(folder).rglob("*") if p.suffix in (".nbi", ".nbc"))


def _run(env_changes):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(env_changes)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(PACKAGE.parent),
                                                      env.get("PYTHONPATH")]))
    proc = subprocess.run([sys.executable, "-c", _COMPILE], env=env, capture_output=True,
                          text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    return proc


def _package_stamp():
    return {p: p.stat().st_mtime_ns for p in _cache_files(PACKAGE)}


@pytest.mark.parametrize("variable", ["NUMBA_CACHE_DIR", "XDG_CACHE_HOME"])
def test_the_cache_is_written_outside_the_package(tmp_path, variable):
    before = _package_stamp()
    _run({variable: str(tmp_path), "HOME": str(tmp_path)})
    written = _cache_files(tmp_path)
    assert any(p.name.startswith("_morphology.") for p in written), written
    assert any(p.name.startswith("_angular.") for p in written), written
    if variable == "XDG_CACHE_HOME":
        assert all(p.is_relative_to(tmp_path / "numba") for p in written)
    assert _package_stamp() == before  # nothing new or rewritten beside the sources


def test_an_unwritable_cache_folder_only_costs_the_cache(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache folder would go")
    before = _package_stamp()
    _run({"NUMBA_CACHE_DIR": str(blocker / "sub"), "XDG_CACHE_HOME": str(blocker / "sub"),
          "HOME": str(blocker)})
    assert _package_stamp() == before

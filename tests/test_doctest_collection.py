"""The doctests of any subset of modules run, whatever the order they are named in."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_doctests_of_a_module_named_before_the_package_was_imported():
    # with --import-mode=importlib, collecting cmtool/bearing.py first made a second
    # cmtool.bearing: "bearing must be a BearingGeometry, got BearingGeometry"
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", "",
         "cmtool/bearing.py", "cmtool/synth/_impulses.py"],
        cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:]

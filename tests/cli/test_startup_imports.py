"""The parser and the light subcommands import none of the heavy libraries.

``cmtool --help`` builds every subcommand's parser; each subcommand imports
its readers, the diagnosis or the model when it runs. Checked in a fresh
interpreter, where nothing is imported yet (the figures: bench/bench_cli_startup.py).
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from dataset_helpers import subprocess_env

HEAVY = ("h5py", "scipy", "numba", "matplotlib", "pywt")


@pytest.mark.parametrize("argv", [
    ["--help"],
    ["frequencies", "--bearing", "nu1004", "--inner-rpm", "1000", "--outer-rpm", "-625"],
])
def test_light_commands_import_no_heavy_library(tmp_path, argv):
    code = textwrap.dedent(f"""
        import contextlib, io, sys
        from cmtool.cli import main
        with contextlib.redirect_stdout(io.StringIO()):
            try:
                code = main({argv!r})
            except SystemExit as stop:
                code = stop.code
        assert code == 0, code
        print(sorted({{m.split(".")[0] for m in sys.modules}} & set({HEAVY!r})))
    """)
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=subprocess_env(),
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "[]", proc.stdout

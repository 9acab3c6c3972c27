"""CI runs the README's set-up commands as written, in order (issue 14 item 1)."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands():
    text = (ROOT / "README.md").read_text()
    setup = text.split("## Set-up", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```bash\n(.+?)\n```", setup, flags=re.S)


def test_ci_runs_both_readme_commands_in_order_then_the_checks():
    first, second = _readme_commands()
    install, tests = (part.strip() for part in second.split("&&"))
    lines = [ln.strip() for ln in (ROOT / ".ci" / "run").read_text().splitlines()
             if ln.strip() and not ln.lstrip().startswith("#")]
    order = [first, install, "cmtool --version", first.split("&&")[1].strip(), tests]
    positions = [lines.index(step) for step in order]
    assert positions == sorted(positions), positions
    assert lines.index("python3 -m venv .ci-venv") < positions[0]


def test_the_license_is_an_spdx_expression_with_a_setuptools_that_reads_it():
    # the TOML table form {text = ...} made every `pip install .` warn (setuptools
    # deprecates it; builds refuse it from 2027); the string form needs setuptools >= 77
    import tomllib

    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert meta["project"]["license"] == "BSD-3-Clause"
    assert not any(c.startswith("License ::") for c in meta["project"].get("classifiers", []))
    (req,) = [r for r in meta["build-system"]["requires"] if r.startswith("setuptools")]
    lower = re.fullmatch(r"setuptools>=(\d+)(\.\d+)*", req)
    assert lower and int(lower.group(1)) >= 77, req

"""The README's library example runs and prints what its comments say."""

import contextlib
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# ``print(...)  # expected`` : the comment is the line the call prints
_PRINT_WITH_OUTPUT = re.compile(r"^print\(.*\)\s+#\s*(?P<expected>\S.*?)\s*$")


def _python_blocks():
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def test_readme_has_a_library_example():
    blocks = _python_blocks()
    assert blocks
    assert any(_PRINT_WITH_OUTPUT.match(line) for line in blocks[0].splitlines())


@pytest.mark.parametrize("block", _python_blocks())
def test_readme_example_prints_what_it_says(block, monkeypatch):
    monkeypatch.chdir(ROOT)  # the example reads sample_data/ from the repository root
    expected = [m["expected"] for m in map(_PRINT_WITH_OUTPUT.match, block.splitlines()) if m]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(block, "README.md", "exec"), {"__name__": "readme_example"})
    printed = out.getvalue().splitlines()
    for line in expected:
        assert line in printed, f"README says {line!r}; printed {printed}"

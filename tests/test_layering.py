"""The architecture, checked: which cmtool modules may import which."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "cmtool"

# layer -> cmtool layers it may import ("core" = the top-level modules)
ALLOWED = {
    "exceptions": set(),
    "_validation": {"exceptions"},
    "_atomic": {"exceptions"},
    "_numba": set(),
    "_json": set(),
    "_frozen": set(),
    "_units": set(),
    "speed": {"exceptions", "_validation", "_frozen"},
    "bearing": {"exceptions", "_validation", "_frozen", "_units", "speed"},
    "recording": {"exceptions", "_validation", "_frozen", "bearing", "speed"},
    "_engines": {"exceptions"},
    "io": {"core"},
    "dsp": {"core", "plotting"},  # plotting only lazily, inside Spectrum/Kurtogram.plot()
    "model": {"core"},
    "synth": {"core"},  # an independent signal generator: it must not use the model
    "plotting": {"core"},
    "diagnose": {"core", "io", "dsp", "model", "plotting"},
    "dataset": {"core", "io", "model", "diagnose"},
    "reproduce": {"core", "io", "dsp", "model", "plotting", "dataset"},
    "monitor": {"core", "io", "dsp", "diagnose", "plotting"},
}
SUBPACKAGES = {"io", "dsp", "model", "synth", "plotting", "diagnose", "dataset", "reproduce",
               "monitor", "cli"}


def layer_of(path: Path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0].removesuffix(".py")


def imported_layers(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    found = set()
    depth = len(path.relative_to(PACKAGE).parts) - 1
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                if node.level <= depth:
                    continue  # within the same subpackage
                target = (node.module or "").split(".")[0]
                names = [target] if target else [a.name for a in node.names]
            elif (node.module or "").startswith("cmtool"):
                parts = node.module.split(".")
                names = [parts[1]] if len(parts) > 1 else [a.name for a in node.names]
            else:
                continue
            found.update(names)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "cmtool" and len(parts) > 1:
                    found.add(parts[1])
    return found


def modules():
    return [p for p in PACKAGE.rglob("*.py")
            if layer_of(p) not in ("cli", "__init__", "__main__")]


@pytest.mark.parametrize("path", modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_follow_layers(path):
    layer = layer_of(path)
    allowed = ALLOWED[layer]
    for name in imported_layers(path) - {layer}:
        # anything that is not a subpackage is a core module or a name of cmtool/__init__
        kind = name if name in SUBPACKAGES else "core"
        ok = name in allowed or kind in allowed
        assert ok, f"{path.relative_to(PACKAGE)} ({layer}) must not import cmtool.{name}"


def test_nothing_imports_the_cli():
    for path in modules():
        assert "cli" not in imported_layers(path), path


def test_only_plotting_and_dataset_engines_import_heavy_optional_modules():
    for path in modules():
        tree = ast.parse(path.read_text())
        top = {n.names[0].name.split(".")[0] for n in ast.walk(tree)
               if isinstance(n, ast.Import)} | {
            (n.module or "").split(".")[0] for n in ast.walk(tree)
            if isinstance(n, ast.ImportFrom) and not n.level}
        if "matplotlib" in top:
            assert layer_of(path) == "plotting", f"{path} imports matplotlib"
        if "h5py" in top:
            assert layer_of(path) in ("io", "dataset"), f"{path} imports h5py"

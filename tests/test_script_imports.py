"""The scripts outside the package (benchmarks/, docs/*.py) import only names the package has.

They run rarely (some take minutes), so a module moved inside ``kns_ompl`` would break them unseen;
this resolves every ``kns_ompl`` import they make, at module level or inside a function.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPTS = sorted([*(REPO / "benchmarks").rglob("*.py"), *(REPO / "docs").glob("*.py")])


def kns_imports(path: Path) -> list[tuple[str, str | None]]:
    """[(module, name or None)] of every ``kns_ompl`` import in ``path``."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("kns_ompl"):
            out += [(node.module, alias.name) for alias in node.names]
        elif isinstance(node, ast.Import):
            out += [(alias.name, None) for alias in node.names if alias.name.startswith("kns_ompl")]
    return out


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: str(p.relative_to(REPO)))
def test_every_kns_ompl_import_of_a_script_resolves(script):
    missing = []
    for module_name, name in kns_imports(script):
        module = importlib.import_module(module_name)
        if name is None or hasattr(module, name):
            continue
        try:
            importlib.import_module(f"{module_name}.{name}")
        except ImportError:
            missing.append(f"{module_name}.{name}")
    assert not missing, f"{script.name} imports names kns_ompl no longer has: {missing}"

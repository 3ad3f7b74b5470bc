"""Layers import downwards only: experiments → agents, placement → envs.

Checked on the source (every import statement, also those inside functions), so a lazy
import of a higher layer fails here rather than surfacing as an import cycle for a user.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# Which top-level packages each layer may import from this project.
ALLOWED = {
    "envs": {"envs"},
    "agents": {"envs", "agents"},
    "placement": {"envs", "placement"},
    "experiments": {"envs", "agents", "placement", "experiments"},
}


def imported_packages(path: Path) -> set[str]:
    """Top-level names of every absolute import in ``path``."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_layer_imports_only_lower_layers(layer: str) -> None:
    forbidden = set(ALLOWED) - ALLOWED[layer]
    offenders = {
        str(path.relative_to(ROOT)): sorted(imported_packages(path) & forbidden)
        for path in sorted((ROOT / layer).rglob("*.py"))
    }
    assert {k: v for k, v in offenders.items() if v} == {}


def test_checker_sees_lazy_imports(tmp_path: Path) -> None:
    source = tmp_path / "m.py"
    source.write_text(
        "def f():\n    from experiments.harness import run_all\n    import agents.som\n"
    )
    assert imported_packages(source) == {"experiments", "agents"}

"""Lower layers never import higher ones: the spatial algebra, the model and the compiled
dynamics know nothing of beams' discretizations, loads, integrators, files or applications.
Read from the sources (every import statement, those inside functions included), so a lazy
import that would re-create a cycle fails here too."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2] / "src" / "softloco"
HIGHER = ("bodies", "loads", "integrate", "io", "scenarios", "viz", "cli")
#: package (or module) -> the packages of softloco it may import
ALLOWED = {
    "spatial": set(),
    "model": {"errors", "validation", "spatial"},
    "state": {"errors", "validation", "model"},
    "dynamics/kernels.py": {"errors", "model", "spatial"},
    "dynamics/kinematics.py": {"errors", "spatial", "state", "dynamics"},
    "dynamics/modal.py": {"spatial"},
    "dynamics/mixed.py": {"errors", "state", "validation", "dynamics"},
    "dynamics/points.py": {"spatial", "dynamics"},
    "dynamics/external.py": {"errors"},
    "dynamics/statics.py": {"errors", "model", "spatial", "state", "validation", "dynamics"},
    "dynamics/workspace.py": {"errors", "model"},
    "model/points.py": {"errors", "validation"},
}


def softloco_imports(path):
    """The softloco packages a module imports (second component of each dotted name)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = ([node.module] if isinstance(node, ast.ImportFrom) and node.module
                 else [alias.name for alias in node.names] if isinstance(node, ast.Import) else [])
        found.update(name.split(".")[1] for name in names
                     if name.startswith("softloco.") and name.count(".") >= 1)
    return found


@pytest.mark.parametrize("unit", sorted(ALLOWED))
def test_lower_layers_import_no_higher_one(unit):
    paths = [ROOT / unit] if unit.endswith(".py") else sorted((ROOT / unit).rglob("*.py"))
    if (ROOT / f"{unit}.py").exists():
        paths = [ROOT / f"{unit}.py"]
    assert paths and all(path.exists() for path in paths)
    for path in paths:
        imported = softloco_imports(path) - {path.relative_to(ROOT).parts[0].removesuffix(".py")}
        assert imported <= ALLOWED[unit], (path.name, sorted(imported - ALLOWED[unit]))
        assert not imported & set(HIGHER), path.name

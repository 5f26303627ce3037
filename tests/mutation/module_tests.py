"""Which fast tests exercise a module: its mirror test, then the tests that import it, then the
tests that import its importers, found from the import statements (ast) of the package and of
``tests/test_*.py``. GUI, packaging, fuzz and kill tests are left out (slow, or need a display).
"""

from __future__ import annotations

import ast
from pathlib import Path

EXCLUDED_PREFIXES = ("test_gui_", "test_viewer3d", "test_fuzz_", "test_session_windows")
EXCLUDED = {
    "test_compare",
    "test_core_has_no_qt",
    "test_packaging",
    "test_palette",
    "test_parameters_pane",
    "test_scene",
    "test_skeleton_actors",
    "test_video",
    "test_view_state",
    "test_classifier",
}
MOST_FILES = 6


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path, name: str, is_package: bool) -> set[str]:
    """Every mocap_studio module a file names in an import (``from .x import y`` → x and x.y)."""
    found = set()
    base = name.split(".") if is_package else name.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_bytes())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            prefix = base[: len(base) - node.level + 1] if node.level else []
            module = ".".join([*prefix, *(node.module.split(".") if node.module else [])])
            found.add(module)
            found |= {f"{module}.{a.name}" for a in node.names}
    return {m for m in found if m.startswith("mocap_studio")}


def import_graph(repo: Path) -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(package module → modules it imports, test name → package modules it imports)."""
    package = {}
    for path in (repo / "mocap_studio").rglob("*.py"):
        name = _module_name(path, repo)
        package[name] = _imports(path, name, path.name == "__init__.py")
    tests = {}
    for path in sorted((repo / "tests").glob("test_*.py")):
        if path.stem in EXCLUDED or path.stem.startswith(EXCLUDED_PREFIXES):
            continue
        tests[path.stem] = _imports(path, "tests." + path.stem, False)
    return package, tests


def tests_for(module: str, repo: Path, graph=None) -> list[str]:
    """Test names (without .py) for a module given as a path inside the package, e.g. "core/la.py"."""
    package, tests = graph or import_graph(repo)
    target = "mocap_studio." + module[: -len(".py")].replace("/", ".").removesuffix(".__init__")
    mirror = "test_" + Path(module).stem
    chosen = [mirror] if mirror in tests else []
    level, seen = {target}, {target}
    while level and len(chosen) < MOST_FILES:
        chosen += [t for t, imported in tests.items() if imported & level and t not in chosen]
        level = {m for m, imported in package.items() if imported & level} - seen
        seen |= level
    return chosen[:MOST_FILES]

"""The shape the code keeps (issue 10): no module over 500 lines, no function over 60 lines.

numba kernels are the exception: a kernel's loop body reads better in one piece than split over
helpers that numba would have to inline; each long kernel says why in its docstring or a comment.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
FOLDERS = ("mocap_studio", "tests", "benchmarks", "packaging", "docs")
MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 60


def python_files() -> list[Path]:
    return sorted(p for folder in FOLDERS for p in (REPO / folder).rglob("*.py") if "__pycache__" not in p.parts)


def is_numba_kernel(node: ast.FunctionDef) -> bool:
    return any("jit" in ast.unparse(d) for d in node.decorator_list)


def long_functions(tree: ast.AST):
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not is_numba_kernel(node):
            length = node.end_lineno - node.lineno + 1
            if length > MAX_FUNCTION_LINES:
                yield node.name, node.lineno, length


@pytest.mark.parametrize("path", python_files(), ids=lambda p: str(p.relative_to(REPO)))
def test_module_and_function_sizes(path):
    source = path.read_text(encoding="utf-8")
    lines = source.count("\n")
    assert lines <= MAX_MODULE_LINES, f"{path.name} has {lines} lines (at most {MAX_MODULE_LINES}): split it by concept"
    too_long = [f"{name} (line {line}: {length} lines)" for name, line, length in long_functions(ast.parse(source))]
    assert not too_long, f"functions over {MAX_FUNCTION_LINES} lines: {', '.join(too_long)}"


def test_long_kernels_say_why():
    undocumented = []
    for path in (REPO / "mocap_studio" / "kernels").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef) and is_numba_kernel(node):
                if node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES and not ast.get_docstring(node):
                    undocumented.append(f"{path.name}:{node.name}")
    assert not undocumented, f"long kernels without a docstring that says why: {undocumented}"

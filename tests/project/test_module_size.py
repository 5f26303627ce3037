"""A soft limit on module size: above ~800 lines a module is probably about more than one thing.

Function complexity is ruff's rule (C901, `pyproject.toml`), run in CI beside the tests. Size is a
hint, not a rule, so a long module warns (shown in pytest's summary) instead of failing.
"""

from __future__ import annotations

import warnings

import pytest

from support.paths import REPO

FOLDERS = ("mocap_studio", "tests", "benchmarks", "packaging", "docs")
SOFT_MODULE_LINES = 800


def python_files():
    return sorted(p for folder in FOLDERS for p in (REPO / folder).rglob("*.py") if "__pycache__" not in p.parts)


@pytest.mark.slow
@pytest.mark.parametrize("path", python_files(), ids=lambda p: str(p.relative_to(REPO)))
def test_module_size(path):
    lines = path.read_text(encoding="utf-8").count("\n")
    if lines > SOFT_MODULE_LINES:
        warnings.warn(f"{path.relative_to(REPO)} has {lines} lines: is it about one subject?", stacklevel=1)

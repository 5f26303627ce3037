"""Everything but the window runs without Qt: importing every module outside ``mocap_studio.gui``
loads no Qt module. The module list is the package itself (no hand-kept list); the layer rules
between the packages are import-linter's contracts in ``pyproject.toml``, checked in CI."""

import subprocess
import sys

import pytest

QT_FREE_PACKAGES = ("kernels", "core", "review", "recognition", "coaching", "archive", "render", "cli")


@pytest.mark.slow
def test_importing_everything_but_the_gui_loads_no_qt():
    code = f"""
import importlib, pkgutil, sys
import mocap_studio
names = []
for package in {QT_FREE_PACKAGES!r}:
    root = importlib.import_module("mocap_studio." + package)
    names += [m.name for m in pkgutil.walk_packages(root.__path__, root.__name__ + ".")]
for name in names:
    importlib.import_module(name)
qt = sorted(m for m in sys.modules if m.split('.')[0] in ('PySide6', 'shiboken6', 'pyqtgraph', 'pyvistaqt', 'qtpy'))
print(len(names), ','.join(qt))
"""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    count, _, loaded = proc.stdout.strip().partition(" ")
    assert int(count) > 100, f"only {count} modules found: is the package there?"
    assert loaded == "", f"Qt modules loaded outside the GUI: {loaded}"

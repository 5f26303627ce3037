"""A view with a 3D canvas that goes away must not take another window's rendering with it.

Found as a segfault inside Mesa (``vtkOpenGLRenderer::Clear`` drawing the gradient background of
a *new* view) after an earlier test's view had been deleted: VTK freed the old render window's
GL objects only when its widget was destroyed, when its own context was already gone, so they
were freed in whatever context was current, another window's. The owner's ``shutdown()`` now
releases them while the context lives. A crash ends the process, so the tests that met it run
in a child pytest (``gl_teardown_scenario.py``).
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from support.paths import REPO, has_display

pytestmark = [pytest.mark.gui, pytest.mark.skipif(not has_display(), reason="needs a display (run under xvfb-run)")]


def test_a_deleted_compare_view_leaves_the_next_window_rendering():
    command = [
        sys.executable,
        "-m",
        "pytest",
        "-q",
        "-p",
        "no:cacheprovider",
        "-p",
        "no:randomly",
        str(REPO / "tests" / "gui" / "gl_teardown_scenario.py"),
    ]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=900, cwd=REPO / "tests")
    assert proc.returncode == 0, f"exit {proc.returncode}\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}"
    assert "3 passed" in proc.stdout

"""Off screen without a display: VTK's EGL window from the start (render/offscreen.py), so no X
warning is printed."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from mocap_studio.render.offscreen import VTK_WINDOW, prefer_headless_gl


def test_egl_is_chosen_only_where_nothing_could_be_displayed(monkeypatch):
    for name in ("DISPLAY", "WAYLAND_DISPLAY", VTK_WINDOW):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr("ctypes.util.find_library", lambda name: "libEGL.so.1")
    prefer_headless_gl()
    assert os.environ[VTK_WINDOW] == "vtkEGLRenderWindow"
    for name, value in (("DISPLAY", ":1"), ("WAYLAND_DISPLAY", "wayland-0"), (VTK_WINDOW, "mine")):
        monkeypatch.delenv(VTK_WINDOW, raising=False)
        monkeypatch.setenv(name, value)
        prefer_headless_gl()
        assert os.environ.get(VTK_WINDOW) == (value if name == VTK_WINDOW else None)
        monkeypatch.delenv(name)


@pytest.mark.slow
def test_a_still_without_a_display_prints_nothing(tmp_path):
    """The report's still rendered in a child with no DISPLAY: a PNG, and not a word on stderr."""
    script = (
        "from support.synthetic import synthetic_group\n"
        "from mocap_studio.core.engine import average_group\n"
        "from mocap_studio.core.parameters import AveragingParameters\n"
        "from mocap_studio.render.report_still import template_still_png\n"
        "result = average_group(synthetic_group(3), AveragingParameters(methods=('la',)), group_path='g')\n"
        "png = template_still_png(result, size=(200, 120))\n"
        "print(png[:4] == b'\\x89PNG')\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "VTK_DEFAULT_OPENGL_WINDOW")}
    tests = os.path.dirname(os.path.dirname(__file__))
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [tests, env.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "True"
    assert done.stderr == ""

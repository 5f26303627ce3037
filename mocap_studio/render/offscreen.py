"""Off-screen pictures on a machine without a screen: VTK's default render window talks to an X
server first, and without one it prints "bad X server connection" before falling back. Where
there is no display and EGL is installed, the EGL window is asked for directly, so a report or
a still made on a server prints nothing of VTK's."""

from __future__ import annotations

import ctypes.util
import os

VTK_WINDOW = "VTK_DEFAULT_OPENGL_WINDOW"


def prefer_headless_gl() -> None:
    """Ask VTK for its EGL render window when there is no display (and nobody chose a window)."""
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or os.environ.get(VTK_WINDOW):
        return
    if ctypes.util.find_library("EGL"):
        os.environ[VTK_WINDOW] = "vtkEGLRenderWindow"

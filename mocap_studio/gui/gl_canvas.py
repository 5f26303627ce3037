"""A VTK render area in a Qt pane, or, where no OpenGL context can exist (``offscreen`` Qt, a
broken driver), a message that says so while the rest of the window keeps working."""

from __future__ import annotations

from PySide6.QtCore import QEvent, QObject, Qt
from PySide6.QtGui import QGuiApplication
from PySide6.QtWidgets import QLabel, QSizePolicy, QVBoxLayout, QWidget

from ..render.palette import BACKGROUND_BOTTOM, BACKGROUND_FLAT, BACKGROUND_TOP, MESSAGE_BACKGROUND, TEXT_COLOR

NO_GL_PLATFORMS = {"offscreen", "minimal", "vnc"}  # Qt platforms that cannot host a VTK render window
SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swiftshader", "software rasterizer", "gdi generic")


def probe_opengl() -> tuple[str | None, str]:
    """(why a 3D view cannot start here or None, the OpenGL renderer's name)."""
    platform = QGuiApplication.platformName()
    if platform in NO_GL_PLATFORMS:
        return f"no OpenGL context (Qt platform '{platform}')", ""
    try:
        from PySide6.QtGui import QOffscreenSurface, QOpenGLContext
    except ImportError:
        return "no OpenGL context (Qt was built without OpenGL)", ""
    context = QOpenGLContext()
    if not context.create():
        return "no OpenGL context (the graphics driver refused one)", ""
    surface = QOffscreenSurface()
    surface.create()
    if not (surface.isValid() and context.makeCurrent(surface)):
        return "no OpenGL context (cannot make one current)", ""
    try:
        name = str(context.functions().glGetString(0x1F01) or "")  # GL_RENDERER
    finally:
        context.doneCurrent()
    return None, name


def is_software_renderer(name: str) -> bool:
    return any(s in name.lower() for s in SOFTWARE_RENDERERS)


def keep_opengl_to_itself(widget: QWidget) -> None:
    """Give a pane that holds an OpenGL widget a native window of its own.

    A QOpenGLWidget anywhere in a window of plain widgets, even on a hidden tab, makes Qt compose
    the whole window through OpenGL on every repaint: 15-80 ms per progress-bar step under Mesa,
    long enough to stall the GUI thread. In a native child window only that pane composes so.
    """
    widget.setAttribute(Qt.WA_DontCreateNativeAncestors)
    widget.setAttribute(Qt.WA_NativeWindow)


class _KeysToQt(QObject):
    """VTK's and pyvista's one-letter keys (q quits the render window, w turns every mesh into
    wireframe, arrows zoom) would fight the window's shortcuts: keys go on to Qt instead."""

    def __init__(self, plotter, target: QWidget):
        super().__init__(target)
        self._plotter, self._target = plotter, target
        plotter.iren.clear_key_event_callbacks()
        plotter.installEventFilter(self)

    def eventFilter(self, watched, event) -> bool:
        if watched is self._plotter and event.type() in (QEvent.KeyPress, QEvent.KeyRelease):
            event.ignore()  # not consumed by VTK: it travels on to the pane and the window
            if event.type() == QEvent.KeyPress:
                self._target.keyPressEvent(event)
            return True
        return False


def make_canvas(owner: QWidget, *, multi_samples: int | None = None, native: bool = True):
    """(widget to lay out, pyvista plotter or None, why there is none, OpenGL renderer name).

    ``native``: the render area gets a native window of its own (``keep_opengl_to_itself``). A
    pane that the window makes native as a whole (the recognition and compare tabs) asks for
    none: a second native GL window nested in it kept the review's 3D view from showing under
    Mesa/Xvfb. Anti-aliasing on a software renderer (Mesa llvmpipe) costs 4× (MSAA) to 6× (FXAA)
    the whole frame: there the view plays smoothly without it, elsewhere it gets 4× MSAA."""
    reason, gl_renderer = probe_opengl()
    if reason is None:
        try:
            from pyvistaqt import QtInteractor

            container = QWidget(owner)
            if native:
                keep_opengl_to_itself(container)
            samples = multi_samples if multi_samples is not None else 0 if is_software_renderer(gl_renderer) else 4
            plotter = QtInteractor(container, auto_update=False, multi_samples=samples)
            if is_software_renderer(gl_renderer):
                plotter.set_background(BACKGROUND_FLAT)
            else:
                plotter.set_background(BACKGROUND_BOTTOM, top=BACKGROUND_TOP)
            _KeysToQt(plotter, owner)
            box = QVBoxLayout(container)
            box.setContentsMargins(0, 0, 0, 0)
            box.addWidget(plotter)
            return container, plotter, None, gl_renderer
        except Exception as exc:  # any VTK/GL failure must leave a usable window behind
            reason = f"no OpenGL context ({type(exc).__name__}: {exc})"
    message = QLabel(f"3D view unavailable: {reason}.\nThe plots, flags and exports still work.")
    message.setObjectName("viewer3dUnavailable")
    message.setAlignment(Qt.AlignCenter)
    message.setWordWrap(True)
    message.setStyleSheet(
        f"QLabel {{ background: {MESSAGE_BACKGROUND}; color: {TEXT_COLOR}; padding: 24px; font-size: 13px; }}"
    )
    message.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Expanding)
    return message, None, reason, gl_renderer


def release_canvas(plotter) -> None:
    """Free a canvas's VTK GL objects now, while its own GL context lives. Every owner calls it
    from its shutdown: a main window closes its panes without their closeEvent, and objects left
    to the widget's deletion were freed in another window's context, whose next render crashed
    in Mesa."""
    plotter.close()

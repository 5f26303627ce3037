"""The main window on any screen down to a 1366×768 laptop: panes that scroll, docks that collapse.

A docked pane whose controls need more room than the dock has (the parameters, the flags and
their LCAC form, the review note) sits in a scroll area: it keeps its own minimum size inside and
scrolls, instead of pushing the window past the screen. The recognition and compare pages are
native windows (their OpenGL views) and one in a scroll area is never painted again: they are
kept small enough to fit instead. On a short screen the log joins the
tabs of the left column instead of taking a strip off the bottom, so the plots and the 3D view
keep their height; on a tall one it stays the strip under them.
"""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication, QFrame, QScrollArea, QWidget

SHORT_WINDOW = (
    900  # pixels of height (the first window fills the screen) below which the log is a tab of the left column
)
LEFT_COLUMN_WIDTH = 330  # default width of the left docks (they can be narrower: their panes scroll)
LEFT_COLUMN_MINIMUM = 240


def scrolling(widget: QWidget, *, name: str = "") -> QScrollArea:
    """``widget`` in a frameless scroll area that resizes it to fit when there is room."""
    area = QScrollArea()
    area.setObjectName(name or f"{widget.objectName() or type(widget).__name__}Scroll")
    area.setWidgetResizable(True)
    area.setFrameShape(QFrame.NoFrame)
    area.setWidget(widget)
    return area


def initial_size(window: QWidget) -> tuple[int, int]:
    """The first-start size: most of the screen, never more than it has."""
    screen = window.screen() or QApplication.primaryScreen()
    room = screen.availableGeometry() if screen is not None else None
    return min(1800, room.width() if room else 1800), min(1100, room.height() - 40 if room else 1100)


def place_log(window) -> None:
    """First start (no saved layout), before the window is shown: on a short window the log is
    one more tab of the left column. Done later, the strip under the plots would already have
    made the window taller than the screen."""
    if window.height() < SHORT_WINDOW and window.dockWidgetArea(window.log_dock) != Qt.LeftDockWidgetArea:
        window.addDockWidget(Qt.LeftDockWidgetArea, window.log_dock)
        window.tabifyDockWidget(window.parameters_dock, window.log_dock)
        window.flags_dock.raise_()


def arrange_docks(window) -> None:
    """First start (no saved layout): the tree above the flags, review note and parameters as tabs,
    the log a strip at the bottom (or one more tab there, ``place_log``); the rest of the width for
    the plots and the 3D view."""
    short = window.height() < SHORT_WINDOW
    window.resizeDocks([window.tree_dock], [LEFT_COLUMN_WIDTH], Qt.Horizontal)
    window.resizeDocks([window.tree_dock, window.flags_dock], [2, 5] if short else [300, 600], Qt.Vertical)
    if not short:
        window.resizeDocks([window.log_dock], [90], Qt.Vertical)
    if window.viewer is not None:
        height = window.review_splitter.height() or 900
        share = 0.56 if short else 0.62  # on a laptop the 3D view gets nearly half the height
        window.review_splitter.setSizes([int(height * share), int(height * (1 - share))])

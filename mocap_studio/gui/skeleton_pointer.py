"""Pointing at a source skeleton in the 3D view focuses its recording (``ReviewView.focus``).

Hovering focuses the skeleton under the pointer for as long as it is there, then the focus goes
back to what it was (chosen here or in another view); a click (a press and release without a
drag, which would orbit) sets the focus to stay, on another skeleton or, on empty floor, to none.
The mouse events travel on to VTK, so orbiting works as before.
"""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtCore import QEvent, QObject, Qt

CLICK_SLOP_PIXELS = 4  # a press and release closer than this is a click, not an orbit


class SkeletonPointer(QObject):
    def __init__(self, plotter, renderer: Callable, view, parent: QObject):
        super().__init__(parent)
        self._plotter, self._renderer, self._view = plotter, renderer, view
        self.hovered: int | None = None
        self._resting: int | None = None  # the focus before the hover, to go back to
        self._pressed_at = None
        plotter.setMouseTracking(True)
        plotter.installEventFilter(self)

    def source_at(self, x: float, y: float) -> int | None:
        """The recording under widget point (x, y) (Qt's logical pixels, origin top left)."""
        renderer = self._renderer()
        if renderer is None:
            return None
        ratio = self._plotter.devicePixelRatioF()
        height = renderer.plotter.window_size[1]
        return renderer.source_at(x * ratio, height - 1 - y * ratio)

    def eventFilter(self, watched, event) -> bool:
        kind = event.type()
        if kind == QEvent.MouseMove and event.buttons() == Qt.NoButton:
            self._hover(self.source_at(event.position().x(), event.position().y()))
        elif kind == QEvent.MouseButtonPress and event.button() == Qt.LeftButton:
            self._pressed_at = event.position()
        elif kind == QEvent.MouseButtonRelease and event.button() == Qt.LeftButton and self._pressed_at is not None:
            moved = (event.position() - self._pressed_at).manhattanLength()
            self._pressed_at = None
            if moved <= CLICK_SLOP_PIXELS:
                picked = self.source_at(event.position().x(), event.position().y())
                self.hovered = self._resting = picked
                self._view.focus_recording(picked)
        elif kind == QEvent.Leave:
            self._hover(None)
        return False  # VTK gets every event too

    def _hover(self, index: int | None) -> None:
        if index == self.hovered:
            return
        if self.hovered is None:
            self._resting = self._view.focus
        self.hovered = index
        self._view.focus_recording(index if index is not None else self._resting)

    def forget(self) -> None:
        """Another group: its recordings are others."""
        self.hovered = self._resting = None

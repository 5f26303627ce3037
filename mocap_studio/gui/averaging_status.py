"""The status bar's averaging progress: which group runs, how far it is, and Cancel."""

from __future__ import annotations

from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QLabel, QProgressBar, QPushButton, QStatusBar

from .averaging_queue import AveragingController

# with the 3D view's OpenGL widget in the window every repaint composes the whole window (tens of
# ms under Mesa), so the bar moves at most a few times a second
PROGRESS_INTERVAL_MS = 250


class AveragingStatus:
    def __init__(self, controller: AveragingController, bar: QStatusBar):
        self._controller = controller
        self.progress = QProgressBar()
        self.progress.setMaximumWidth(320)
        self.progress.setTextVisible(True)
        self.progress.setVisible(False)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setVisible(False)
        self.cancel_button.clicked.connect(controller.cancel)
        self.label = QLabel("")
        self._pending = None
        self._timer = QTimer(bar, singleShot=True, interval=PROGRESS_INTERVAL_MS)
        self._timer.timeout.connect(self._show_progress)
        for widget in (self.label, self.progress, self.cancel_button):
            bar.addPermanentWidget(widget)
        controller.busy_changed.connect(self._busy_changed)
        controller.progress.connect(self._progress)
        controller.queue_changed.connect(self._queue_changed)

    def _busy_changed(self, busy: bool) -> None:
        self.progress.setVisible(busy)
        self.cancel_button.setVisible(busy)
        if not busy:
            self.label.setText("")

    def _progress(self, group: str, done: int, total: int, message: str) -> None:
        self._pending = (group, done, total, message)
        if not self._timer.isActive():
            self._timer.start()

    def _show_progress(self) -> None:
        if self._pending is None:
            return
        group, done, total, message = self._pending
        self._pending = None
        self.progress.setMaximum(max(total, 1))
        self.progress.setValue(done)
        self.progress.setFormat(f"{group}: %p%")
        self.progress.setToolTip(message)

    def _queue_changed(self, done: int, total: int) -> None:
        running = self._controller.running_group
        text = f"averaging {running}" if running else ""
        if total > 1:
            text += f"  (group {min(done + 1, total)} of {total})"
        self.label.setText(text)

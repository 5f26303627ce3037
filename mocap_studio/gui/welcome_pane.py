"""What an empty window shows: open a folder, a recent dataset, or the demo dataset."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (
    QHBoxLayout,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QProgressBar,
    QPushButton,
    QVBoxLayout,
    QWidget,
)

PREPARING = "Preparing the averaging engine (first run only)"


class WelcomePane(QWidget):
    openFolderRequested = Signal()
    openDemoRequested = Signal()
    openPathRequested = Signal(str)

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        title = QLabel("<h1>MoCap Studio</h1>")
        blurb = QLabel(
            "Average repeated motion-capture recordings of a technique into full-body templates "
            "(LA: Kalman-filter averaging, NA: DTW barycenter averaging), find the channels where "
            "the angle unwrapping went wrong and repair them with the last-chance angle correction."
            "<br><br>Open a dataset folder: every folder holding BVH recordings is a technique group. "
            "You can also drop a folder on this window."
        )
        blurb.setWordWrap(True)
        blurb.setMaximumWidth(620)
        self.open_button = QPushButton("Open folder…")
        self.demo_button = QPushButton("Open demo dataset")
        for button in (self.open_button, self.demo_button):
            button.setMinimumHeight(34)
            button.setMinimumWidth(180)
        buttons = QHBoxLayout()
        buttons.addWidget(self.open_button)
        buttons.addWidget(self.demo_button)
        buttons.addStretch(1)
        self.recent = QListWidget()
        self.recent.setMaximumWidth(620)
        self.recent.setMaximumHeight(220)
        self.recent.setToolTip("double-click to open")
        self.recent_label = QLabel("<b>Recent datasets</b>")
        self.preparing_label = QLabel(PREPARING)
        self.preparing_bar = QProgressBar()
        self.preparing_label.setWordWrap(True)
        self.preparing_label.setMaximumWidth(620)
        self.preparing_bar.setRange(0, 100)
        self.preparing_bar.setMaximumWidth(620)

        column = QVBoxLayout()
        column.addStretch(1)
        column.addWidget(title)
        column.addWidget(blurb)
        column.addSpacing(12)
        column.addLayout(buttons)
        column.addSpacing(10)
        column.addWidget(self.preparing_label)
        column.addWidget(self.preparing_bar)
        column.addSpacing(18)
        column.addWidget(self.recent_label)
        column.addWidget(self.recent)
        column.addStretch(2)
        outer = QHBoxLayout(self)
        outer.addStretch(1)
        outer.addLayout(column, 3)
        outer.addStretch(1)

        self.open_button.clicked.connect(self.openFolderRequested)
        self.demo_button.clicked.connect(self.openDemoRequested)
        self.recent.itemActivated.connect(lambda item: self.openPathRequested.emit(item.data(Qt.UserRole)))
        self._progress: tuple[int, str] | None = None
        self.set_preparing(False)

    def set_preparing(self, preparing: bool) -> None:
        """The numba kernels compile (first start after an install); a dataset can be opened meanwhile."""
        self.preparing_label.setVisible(preparing)
        self.preparing_bar.setVisible(preparing)

    def set_progress(self, percent: int, text: str) -> None:
        """How far the warm-up is (review/warm_up.py): its steps done and the time left. Shown
        only while the pane is: a new line of text in a hidden page would lay the window out
        again under the review's plots."""
        self._progress = (percent, text)
        if self.isVisible():
            self._show_progress()

    def _show_progress(self) -> None:
        percent, text = self._progress
        self.preparing_bar.setValue(percent)
        self.preparing_label.setText(f"{PREPARING}: {text}.")

    def showEvent(self, event) -> None:  # noqa: N802 - Qt's name
        super().showEvent(event)
        if self._progress is not None:
            self._show_progress()

    def set_recent(self, paths: list[str]) -> None:
        self.recent.clear()
        for path in paths:
            item = QListWidgetItem(f"{Path(path).name}   —   {path}")
            item.setData(Qt.UserRole, path)
            if not Path(path).is_dir():
                item.setToolTip("this folder is not there any more")
                item.setForeground(Qt.gray)
            self.recent.addItem(item)
        visible = bool(paths)
        self.recent.setVisible(visible)
        self.recent_label.setVisible(visible)

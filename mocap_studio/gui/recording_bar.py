"""The recording in focus, above the channel plots: choose one (or all), play it solo, or leave
it out of the average with a reason. It shows the view model's ``focus`` and ``solo`` and asks
for changes by signals, like every pane."""

from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtWidgets import QCheckBox, QComboBox, QHBoxLayout, QLabel, QPushButton, QWidget

from .observe import quietly

NO_FOCUS = -1  # the combo's "all recordings" (no None through a signal: see flags_pane)


class RecordingBar(QWidget):
    focusChosen = Signal(int)  # recording index, or NO_FOCUS
    soloToggled = Signal(bool)
    excludeRequested = Signal(int)  # leave this recording out of the average (the window asks why)

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self.combo = QComboBox()
        self.combo.setMinimumContentsLength(8)
        self.combo.setSizeAdjustPolicy(QComboBox.AdjustToMinimumContentsLengthWithIcon)  # shrinks on a small screen
        self.combo.setToolTip("bring one recording forward in the plots and the 3D view (or click its curve)")
        self.solo = QCheckBox("Solo")
        self.solo.setToolTip("draw only the recording in focus")
        self.exclude_button = QPushButton("Exclude…")
        self.exclude_button.setToolTip(
            "leave the recording in focus out of the average, with a reason (undo in the edits)"
        )
        row = QHBoxLayout(self)
        row.setContentsMargins(0, 0, 0, 0)
        row.addWidget(QLabel("Recording"))
        row.addWidget(self.combo)
        row.addWidget(self.solo)
        row.addWidget(self.exclude_button)
        self.combo.currentIndexChanged.connect(lambda i: self.focusChosen.emit(i - 1 if i > 0 else NO_FOCUS))
        self.solo.toggled.connect(self.soloToggled)
        self.exclude_button.clicked.connect(self._exclude)
        self.set_recordings([])

    def set_recordings(self, titles: list[str]) -> None:
        def fill():
            self.combo.clear()
            self.combo.addItem("all recordings")
            self.combo.addItems(titles)

        quietly(self.combo, fill)
        self.setEnabled(bool(titles))
        self.set_focus(None, False)

    def set_focus(self, focus: int | None, solo: bool) -> None:
        index = focus + 1 if focus is not None and focus + 1 < self.combo.count() else 0
        quietly(self.combo, lambda: self.combo.setCurrentIndex(index))
        quietly(self.solo, lambda: self.solo.setChecked(bool(solo) and index > 0))
        self.solo.setEnabled(index > 0)
        self.exclude_button.setEnabled(index > 0)

    def focused(self) -> int | None:
        return self.combo.currentIndex() - 1 if self.combo.currentIndex() > 0 else None

    def _exclude(self) -> None:
        if self.focused() is not None:
            self.excludeRequested.emit(self.focused())

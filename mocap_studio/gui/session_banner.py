"""A strip above the review saying what happened to the session: opened read-only because another
window has it (with "Edit here" for when that window is closed), a file that could not be read
and the copy used instead, a save that went to the fallback place, edits merged from another
window. It observes the workspace's session events; the log keeps every line too."""

from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import QFrame, QHBoxLayout, QLabel, QPushButton

from ..render.palette import BANNER_COLORS
from ..review.log import LogLevel
from .observe import observe


class SessionBanner(QFrame):
    takeOverRequested = Signal()
    readOnlyChanged = Signal(object)  # the reason, or None

    def __init__(self, workspace, parent=None):
        super().__init__(parent)
        self._workspace = workspace
        self.text = QLabel()
        self.text.setWordWrap(True)
        self.text.setTextFormat(Qt.PlainText)  # a file name is never markup
        self.edit_here = QPushButton("Edit here")
        self.edit_here.setToolTip("Open the session for editing in this window (once the other window is closed)")
        self.dismiss = QPushButton("Dismiss")
        layout = QHBoxLayout(self)
        layout.setContentsMargins(8, 4, 8, 4)
        layout.addWidget(self.text, 1)
        layout.addWidget(self.edit_here)
        layout.addWidget(self.dismiss)
        self.edit_here.clicked.connect(self.takeOverRequested)
        self.dismiss.clicked.connect(self._dismiss)
        self._lines: list[tuple[str, str]] = []
        observe(self, workspace.events.dataset_opened, self._new_session)
        observe(self, workspace.events.read_only_changed, self._new_session)
        observe(self, workspace.events.session_notice, self._notice)
        self._show()

    def _new_session(self) -> None:
        """A dataset opened, or the session taken over: its notices."""
        read_only = self._workspace.read_only
        self._lines = [(n.level, n.message) for n in self._workspace.session_notices if n.message != read_only]
        self._show()
        self.readOnlyChanged.emit(read_only)

    def _notice(self, level: LogLevel, message: str) -> None:
        if message != self._workspace.read_only:
            self._lines.append((level, message))
            self._show()

    def lines(self) -> list[str]:
        """What the banner says, one line per notice (the read-only state first)."""
        read_only = self._workspace.read_only
        return ([read_only[0].upper() + read_only[1:]] if read_only else []) + [m for _, m in self._lines]

    def _show(self) -> None:
        read_only = self._workspace.read_only
        lines = self.lines()
        self.setVisible(bool(lines))
        if not lines:
            return
        level = (
            "read-only" if read_only else ("error" if any(lv == LogLevel.ERROR for lv, _ in self._lines) else "warning")
        )
        background, text = BANNER_COLORS[level]
        style = f"background: {background}; color: {text};"
        self.setStyleSheet(f"SessionBanner {{ {style} }} QLabel {{ {style} }}")
        self.text.setText("\n".join(lines))
        self.edit_here.setVisible(bool(read_only))
        self.dismiss.setVisible(not read_only)

    def _dismiss(self) -> None:
        self._lines = []
        self._show()

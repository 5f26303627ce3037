"""A group's review status (to review, approved, needs work) and the expert's free-text note.

Typing is handed to the workspace (which saves the session) a moment after the last key, on
leaving the field, and before the pane shows anything else. Until then the typing is *pending*:
showing the same group again (its result arrived) keeps what is typed instead of the text the
window read before the hand-over. A read-only window (another window has the session) shows
the note but takes no typing.
"""

from __future__ import annotations

from PySide6.QtCore import QTimer, Signal
from PySide6.QtWidgets import QButtonGroup, QHBoxLayout, QLabel, QPlainTextEdit, QRadioButton, QVBoxLayout, QWidget

from ..review.folding import SHOWN_WHEN_FOLDED, fold_explanation, is_folded, shown_start
from ..review.session import ReviewStatus

NOTE_SAVE_DELAY_MS = 400  # typing is saved this long after the last key, and on leaving the field


class ReviewNotesPane(QWidget):
    # with the group they belong to: typing saved late lands on its own group after a switch
    statusChosen = Signal(str, object)  # group, the ReviewStatus
    noteEdited = Signal(str, str)  # group, note

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self.group_label = QLabel("No group selected")
        self.buttons = QButtonGroup(self)
        row = QHBoxLayout()
        self.status_buttons: dict[ReviewStatus, QRadioButton] = {}
        for status in ReviewStatus:
            button = QRadioButton(status)
            self.buttons.addButton(button)
            self.status_buttons[status] = button
            row.addWidget(button)
        row.addStretch(1)
        self.note = QPlainTextEdit()
        self.note.setPlaceholderText(
            "Remarks on this technique: what looks wrong, what was repaired, what to re-record…"
        )
        layout = QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.addWidget(self.group_label)
        layout.addLayout(row)
        layout.addWidget(self.note, 1)
        self.fold_label = QLabel()  # a note too long to show whole (review/folding.py)
        self.fold_label.setWordWrap(True)
        self.fold_label.hide()
        layout.addWidget(self.fold_label)
        self._folded = False
        self._timer = QTimer(self, singleShot=True, interval=NOTE_SAVE_DELAY_MS)
        self._timer.timeout.connect(self.flush)
        self._loading = False
        self._pending = False  # typed and not handed over yet
        self._read_only: str | None = None
        self._group: str | None = None
        self.buttons.buttonClicked.connect(self._status_clicked)
        self.note.textChanged.connect(self._typed)
        self.note.installEventFilter(self)
        self.setEnabled(False)

    def set_review(self, group: str | None, status: ReviewStatus | None, note: str) -> None:
        typed = self._pending and group == self._group  # ``note`` was read before this typing was handed over
        self.flush()
        self._loading = True
        self._group = group
        self.setEnabled(group is not None)
        self.group_label.setText(f"<b>{group}</b>" if group else "No group selected")
        button = self.status_buttons.get(status)
        if button is not None:
            button.setChecked(True)
        self._folded = is_folded(note)
        self.fold_label.setVisible(self._folded)
        self.fold_label.setText(fold_explanation(note) if self._folded else "")
        if self._folded:
            self.note.setPlainText(shown_start(note, SHOWN_WHEN_FOLDED))
        elif not typed and self.note.toPlainText() != note:
            self.note.setPlainText(note)
        self.note.setReadOnly(self._read_only is not None or self._folded)
        self._loading = False

    def set_read_only(self, reason: str | None) -> None:
        """Show the note without taking typing (``reason``: why), or take it again (None)."""
        self._read_only = reason
        self.note.setReadOnly(reason is not None or self._folded)
        self.note.setToolTip(reason or "")
        for button in self.status_buttons.values():
            button.setEnabled(reason is None)

    def _status_clicked(self, button) -> None:
        if self._group is not None:
            self.statusChosen.emit(self._group, ReviewStatus(button.text()))

    def _typed(self) -> None:
        if not self._loading:
            self._pending = True
            self._timer.start()

    def flush(self) -> None:
        """Hand pending typing to the workspace now (it saves the session). Also the timer's
        timeout: the timer is no longer active then, so the pending flag, not the timer, says."""
        self._timer.stop()
        if self._pending:
            self._pending = False
            if self._group is not None:
                self.noteEdited.emit(self._group, self.note.toPlainText())

    def eventFilter(self, watched, event):
        if watched is self.note and event.type() == event.Type.FocusOut:
            self.flush()
        return super().eventFilter(watched, event)

"""Closing the window never drops an edit silently: the session is saved first, and when no place
takes it (the dataset's disk and the config folder's both full) while the window holds edits no
file has, the window asks — Save elsewhere… (a file the user chooses), Keep open, or Discard."""

from __future__ import annotations

from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QFileDialog, QMessageBox

from ..core.errors import MocapInputError, printable
from ..review.session import SESSION_FILENAME

SAVE_ELSEWHERE, KEEP_OPEN, DISCARD = "Save elsewhere…", "Keep open", "Discard"


class CloseGuard:
    def __init__(self, window):
        self._window = window
        self._let_go = False  # the user answered: close without saving again
        self.question: QMessageBox | None = None  # the question waiting for an answer

    def may_close(self) -> bool:
        """Save the session; True when the window may close now, False when it asked."""
        workspace = self._window.workspace
        if self._let_go or workspace.session is None or workspace.read_only:
            return True
        try:
            workspace.save_session()
            return True
        except MocapInputError as exc:
            problem = exc.message
        if not workspace.unsaved_changes:
            self._window.log(f"closed without a last save ({problem}); every edit was saved before", "warning")
            return True
        self._ask(problem)
        return False

    def _ask(self, problem: str) -> None:
        dataset = self._window.workspace.dataset
        target = printable(dataset.root / SESSION_FILENAME) if dataset is not None else SESSION_FILENAME
        box = QMessageBox(
            QMessageBox.Warning,
            "MoCap Studio",
            f"{problem[:1].upper()}{problem[1:]}. Closing now loses the review edits made since the last "
            f"save.\n\nSave elsewhere… writes the session to a file you choose: copy it to {target} "
            "once there is room, and the dataset opens with it.",
            parent=self._window,
        )
        buttons = {
            box.addButton(SAVE_ELSEWHERE, QMessageBox.AcceptRole): self._save_elsewhere,
            box.addButton(KEEP_OPEN, QMessageBox.RejectRole): lambda: None,
            box.addButton(DISCARD, QMessageBox.DestructiveRole): self._discard,
        }
        box.setDefaultButton(next(iter(buttons)))
        box.setEscapeButton(list(buttons)[1])
        box.setWindowModality(Qt.WindowModal)
        box.buttonClicked.connect(lambda button: self._answered(box, buttons[button]))
        self.question = box
        box.open()

    def _answered(self, box: QMessageBox, answer) -> None:
        # after the box has gone: the answer may close the window or ask again
        self.question = None
        box.deleteLater()
        QTimer.singleShot(0, self._window, answer)

    def _save_elsewhere(self) -> None:
        window = self._window
        path, _ = QFileDialog.getSaveFileName(window, "Save the review session elsewhere", "", "Session (*.json)")
        if not path:
            self._ask_again()
            return
        try:
            window.workspace.save_session(path)
        except MocapInputError as exc:
            window.show_message(exc.describe())
            self._ask_again()
            return
        self._close_anyway()

    def _discard(self) -> None:
        self._window.log("closed without saving the edits made since the last save (Discard)", "warning")
        self._close_anyway()

    def _ask_again(self) -> None:
        try:
            self._window.workspace.save_session()
        except MocapInputError as exc:
            self._ask(exc.message)
            return
        self._close_anyway()  # room again meanwhile: saved in its place

    def _close_anyway(self) -> None:
        self._let_go = True
        self._window.close()

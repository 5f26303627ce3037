"""Closing the window when the session cannot be saved anywhere (the dataset's disk and the config
folder's both full): the window asks — Save elsewhere… / Keep open / Discard — and never says a
save worked that did not. Driven as a user does: type a note, the disk fills, close the window,
click an answer."""

from __future__ import annotations

from pathlib import Path

import pytest

from mocap_studio.review.session import SESSION_FILENAME
from mocap_studio.review.session_reader import load_session
from support.gui_support import make_window
from support.mount_support import fill, tmpfs

pytestmark = [pytest.mark.gui, pytest.mark.usefixtures("private_window_config")]

GROUP = "session1/kick_left"


@pytest.fixture
def full_disk(tmp_path, monkeypatch):
    """(dataset, fill_up): the dataset and the config folder on one small disk."""
    from support.review_datasets import write_small_dataset

    mount = tmp_path / "mount"
    with tmpfs(mount, size_kb=1024):
        monkeypatch.setenv("XDG_CONFIG_HOME", str(mount / "config"))
        dataset = write_small_dataset(mount / "ds")
        yield dataset, lambda: fill(mount)


def type_note(qtbot, window, text: str) -> None:
    from PySide6.QtCore import Qt

    window.view.select_group(GROUP)
    window.notes_dock.raise_()
    note = window.notes_pane.note
    qtbot.waitExposed(note)
    qtbot.mouseClick(note.viewport(), Qt.LeftButton)
    note.moveCursor(note.textCursor().MoveOperation.End)
    qtbot.keyClicks(note, text)


def close_and_get_question(qtbot, window):
    window.close()
    qtbot.waitUntil(lambda: window.close_guard.question is not None and window.close_guard.question.isVisible())
    return window.close_guard.question


def click(qtbot, question, label: str) -> None:
    from PySide6.QtCore import Qt

    (button,) = [b for b in question.buttons() if b.text() == label]
    qtbot.mouseClick(button, Qt.LeftButton)


def banner_text(window) -> str:
    return "\n".join(window.session_banner.lines())


def test_a_close_that_cannot_save_asks_and_keep_open_keeps_the_edit(qtbot, tmp_path, full_disk):
    dataset, fill_up = full_disk
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    type_note(qtbot, window, "saved before the disk filled")
    window.notes_pane.flush()
    fill_up()
    type_note(qtbot, window, "; typed on a full disk")
    question = close_and_get_question(qtbot, window)
    assert {b.text() for b in question.buttons()} == {"Save elsewhere…", "Keep open", "Discard"}
    assert "Could not save the session: No space left on device." in question.text()
    # the banner never claims a save that failed: neither beside the dataset nor in the config folder
    assert "is saved in" not in banner_text(window) and "could not be saved" in banner_text(window)
    assert "session saved" not in window.statusBar().currentMessage()
    click(qtbot, question, "Keep open")
    assert window.isVisible() and window.workspace.session is not None
    assert window.notes_pane.note.toPlainText() == "saved before the disk filled; typed on a full disk"
    assert window.workspace.read_only is None  # still this window's session: the lock is held
    assert load_session(dataset / SESSION_FILENAME).review(GROUP).note == "saved before the disk filled"


def test_save_elsewhere_writes_the_session_where_the_user_says_then_closes(qtbot, tmp_path, full_disk, monkeypatch):
    dataset, fill_up = full_disk
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    fill_up()
    type_note(qtbot, window, "only in this window")
    question = close_and_get_question(qtbot, window)
    elsewhere = tmp_path / "elsewhere" / "session.json"
    elsewhere.parent.mkdir()
    monkeypatch.setattr("PySide6.QtWidgets.QFileDialog.getSaveFileName", lambda *a, **k: (str(elsewhere), ""))
    click(qtbot, question, "Save elsewhere…")
    qtbot.waitUntil(lambda: not window.isVisible())
    assert load_session(elsewhere).review(GROUP).note == "only in this window"


def test_save_elsewhere_that_fails_too_keeps_the_window_open(qtbot, tmp_path, full_disk, monkeypatch):
    dataset, fill_up = full_disk
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    fill_up()
    type_note(qtbot, window, "only in this window")
    question = close_and_get_question(qtbot, window)
    full = Path(dataset) / "no-room.json"
    monkeypatch.setattr("PySide6.QtWidgets.QFileDialog.getSaveFileName", lambda *a, **k: (str(full), ""))
    click(qtbot, question, "Save elsewhere…")
    qtbot.waitUntil(lambda: window.close_guard.question is not None and window.close_guard.question.isVisible())
    assert window.isVisible() and "no-room.json" in window.last_message
    click(qtbot, window.close_guard.question, "Keep open")
    assert window.isVisible() and window.notes_pane.note.toPlainText() == "only in this window"


def test_discard_closes_without_the_edit(qtbot, tmp_path, full_disk):
    dataset, fill_up = full_disk
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    fill_up()
    type_note(qtbot, window, "thrown away")
    click(qtbot, close_and_get_question(qtbot, window), "Discard")
    qtbot.waitUntil(lambda: not window.isVisible())
    assert (
        not (dataset / SESSION_FILENAME).exists() or load_session(dataset / SESSION_FILENAME).review(GROUP).note == ""
    )


def test_a_close_with_nothing_unsaved_does_not_ask_on_a_full_disk(qtbot, tmp_path, full_disk):
    dataset, fill_up = full_disk
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    type_note(qtbot, window, "saved")
    window.notes_pane.flush()
    fill_up()
    window.close()
    assert not window.isVisible() and window.close_guard.question is None

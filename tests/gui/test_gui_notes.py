"""Review notes are never lost, driven as a user does: type, pause,
click another group; type while the group averages; kill the window and open it again. And
the window says what happened to the session: read-only beside another window, a broken file."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from mocap_studio.review.session import SESSION_FILENAME
from mocap_studio.review.session_reader import load_session
from support.fuzz_support import count, fuzz_counts, fuzz_examples  # noqa: F401
from support.gui_support import make_window

pytestmark = [pytest.mark.gui, pytest.mark.usefixtures("private_window_config", "fuzz_counts")]

GROUP, OTHER = "session1/kick_left", "session2/punch"
REPO = Path(__file__).resolve().parents[2]


def click_group(qtbot, window, group: str) -> None:
    from PySide6.QtCore import Qt

    tree = window.tree
    item = tree.group_items[group]
    tree.scrollToItem(item)
    qtbot.mouseClick(tree.viewport(), Qt.LeftButton, pos=tree.visualItemRect(item).center())
    assert window.view.group == group


def start_typing(qtbot, window):
    from PySide6.QtCore import Qt

    window.notes_dock.raise_()  # the "Review" tab of the left column
    note = window.notes_pane.note
    qtbot.waitExposed(note)
    qtbot.mouseClick(note.viewport(), Qt.LeftButton)
    return note


def saved_note(dataset, group=GROUP) -> str:
    return load_session(dataset / SESSION_FILENAME).review(group).note


def screenshot(window, name: str) -> None:
    """For a look with one's own eyes: MOCAP_SCREENSHOTS=folder."""
    if os.environ.get("MOCAP_SCREENSHOTS"):
        from mocap_studio.gui.window_files import save_window_png

        save_window_png(window, Path(os.environ["MOCAP_SCREENSHOTS"]) / name)


def pause_past_the_debounce(qtbot) -> None:
    from mocap_studio.gui.review_notes_pane import NOTE_SAVE_DELAY_MS

    qtbot.wait(NOTE_SAVE_DELAY_MS + 400)


def test_a_note_typed_then_a_pause_then_another_group_clicked_is_saved(qtbot, tmp_path, dataset):
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    click_group(qtbot, window, GROUP)
    qtbot.keyClicks(start_typing(qtbot, window), "hips jerky at 0.4 s")
    pause_past_the_debounce(qtbot)
    assert saved_note(dataset) == "hips jerky at 0.4 s"  # item 1: the pause itself saves it
    click_group(qtbot, window, OTHER)
    assert window.notes_pane.note.toPlainText() == ""
    assert saved_note(dataset) == "hips jerky at 0.4 s"
    click_group(qtbot, window, GROUP)
    assert window.notes_pane.note.toPlainText() == "hips jerky at 0.4 s"


def test_typing_while_the_group_averages_keeps_every_key(qtbot, tmp_path, dataset):
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    click_group(qtbot, window, GROUP)
    note = start_typing(qtbot, window)
    window.average_current()
    typed = ""
    words = iter("the left knee drifts in every repetition after the turn and the chest too ".split(" ") * 50)
    while window.controller.busy or len(typed) < 20:  # item 2: the result arrives while keys come in
        word = next(words) + " "
        qtbot.keyClicks(note, word)
        typed += word
        qtbot.wait(30)
    qtbot.keyClicks(note, "END")
    typed += "END"
    assert window.workspace.result(GROUP) is not None
    assert note.toPlainText() == typed
    click_group(qtbot, window, OTHER)
    assert saved_note(dataset) == typed


KILLED_WHILE_TYPING = textwrap.dedent("""
    import sys, time
    from PySide6.QtCore import QSettings, Qt
    from PySide6.QtTest import QTest
    from mocap_studio.gui.app import application
    app = application()
    from mocap_studio.gui.main_window import MainWindow
    from mocap_studio.gui.smoke_test import pump
    window = MainWindow(settings=QSettings(sys.argv[2], QSettings.IniFormat), auto_average=False, optional_views=())
    window.quiet = True
    window.show()
    window.open_dataset(sys.argv[1])
    window.view.select_group("session1/kick_left")
    window.notes_dock.raise_()
    pump(0.3)
    QTest.mouseClick(window.notes_pane.note.viewport(), Qt.LeftButton)
    QTest.keyClick(window.notes_pane.note, Qt.Key_A, Qt.ControlModifier)  # the earlier run's note: typed over
    QTest.keyClicks(window.notes_pane.note, sys.argv[3])
    pump(float(sys.argv[4]))  # the pause before the kill
    print("typed", flush=True)
    while True:
        pump(0.1)
""")


def test_a_window_killed_after_a_pause_in_typing_keeps_the_note(qtbot, tmp_path, dataset):
    from mocap_studio.gui.review_notes_pane import NOTE_SAVE_DELAY_MS

    script = tmp_path / "typing.py"
    script.write_text(KILLED_WHILE_TYPING)
    env = {
        **os.environ,
        "XDG_CONFIG_HOME": str(tmp_path / "config"),
        "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""),
    }
    runs = max(3, fuzz_examples(300) // 100)
    for run in range(runs):
        text = f"run {run}: the hips turn late"
        pause = (NOTE_SAVE_DELAY_MS + 200 + 150 * run) / 1000
        proc = subprocess.Popen(
            [sys.executable, str(script), str(dataset), str(tmp_path / "k.ini"), text, str(pause)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        try:
            assert proc.stdout.readline().strip() == "typed", proc.stderr.read()
        finally:
            proc.send_signal(signal.SIGKILL)  # no close event, no last save
            proc.wait()
        count("kill -9 of a window after typing", "kills")
        assert saved_note(dataset) == text
        count("kill -9 of a window after typing", "notes kept")
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)  # the killed windows' locks do not block
    assert window.workspace.read_only is None
    window.view.select_group(GROUP)
    assert window.notes_pane.note.toPlainText() == f"run {runs - 1}: the hips turn late"


def test_a_second_window_is_read_only_says_so_and_takes_over_when_the_first_closes(qtbot, tmp_path, dataset):
    first = make_window(qtbot, tmp_path, name="first.ini")
    first.open_dataset(dataset)
    first.workspace.set_note("the first window's note", GROUP)
    second = make_window(qtbot, tmp_path, name="second.ini")
    second.open_dataset(dataset)
    banner = second.session_banner
    assert banner.isVisible() and banner.edit_here.isVisible()
    assert banner.lines()[0].startswith("Read-only: the session of this dataset is open in another window")
    second.view.select_group(GROUP)
    note = start_typing(qtbot, second)
    assert note.isReadOnly() and note.toPlainText() == "the first window's note"
    qtbot.keyClicks(note, " more")
    assert note.toPlainText() == "the first window's note"  # a read-only field takes no typing to lose
    screenshot(second, "session_read_only.png")
    banner.edit_here.click()  # the first window is still open
    assert second.workspace.read_only and "still open in the other window" in second.last_message
    first.close()
    banner.edit_here.click()
    assert second.workspace.read_only is None and not note.isReadOnly()
    assert not banner.isVisible(), banner.lines()
    qtbot.keyClicks(note, ", and the second's")
    pause_past_the_debounce(qtbot)
    assert saved_note(dataset) == "the first window's note, and the second's"


def test_a_broken_session_file_is_said_in_the_window(qtbot, tmp_path, dataset):
    (dataset / SESSION_FILENAME).write_text('{"format": "mocap-studio-session", "version": 2, "groups": {')
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    banner = window.session_banner
    assert banner.isVisible() and not banner.edit_here.isVisible()
    (line,) = banner.lines()
    assert "not valid JSON" in line and "kept aside as .mocap-studio-session.json.unreadable-" in line
    screenshot(window, "session_unreadable.png")
    banner.dismiss.click()
    assert not banner.isVisible()


def test_a_megabyte_one_line_note_is_kept_whole_and_shown_folded(qtbot, tmp_path, dataset):
    """A note pasted by accident (1 MB on one line) would freeze the note field for minutes: it
    is shown folded and read-only, and the session keeps every character of it."""
    import json

    from mocap_studio.review.folding import NOTE_FOLD_CHARACTERS

    huge = "x" * 2**20
    session = {"format": "mocap-studio-session", "version": 2, "groups": {GROUP: {"note": huge}}}
    (dataset / SESSION_FILENAME).write_text(json.dumps(session))
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    click_group(qtbot, window, GROUP)
    pane = window.notes_pane
    assert len(pane.note.toPlainText()) <= NOTE_FOLD_CHARACTERS and pane.note.isReadOnly()
    assert pane.fold_label.isVisible() and "1,048,576 characters" in pane.fold_label.text()
    assert len(window.tree.group_items[GROUP].toolTip(3)) < 1000
    qtbot.keyClicks(start_typing(qtbot, window), "typed")
    window.notes_pane.status_buttons["approved"].click()
    assert load_session(dataset / SESSION_FILENAME).review(GROUP).note == huge  # kept whole
    click_group(qtbot, window, OTHER)
    assert not pane.fold_label.isVisible() and not pane.note.isReadOnly()


def test_an_lcac_window_beyond_reason_in_the_session_does_not_empty_the_window(qtbot, tmp_path, dataset):
    import json

    edit = {
        "kind": "lcac",
        "channel": "Chest.Rz",
        "companion": "Chest.Ry",
        "targets": ["la"],
        "median_window": 10**9 + 1,
    }
    session = {"format": "mocap-studio-session", "version": 2, "groups": {GROUP: {"edits": [edit]}}}
    (dataset / SESSION_FILENAME).write_text(json.dumps(session))
    window = make_window(qtbot, tmp_path, auto_average=True)
    window.open_dataset(dataset)
    (line,) = window.session_banner.lines()
    assert str(dataset / SESSION_FILENAME) in line and "median window must be an odd number from 1 to 99" in line
    click_group(qtbot, window, GROUP)
    qtbot.waitUntil(lambda: window.workspace.result(GROUP) is not None, timeout=60000)

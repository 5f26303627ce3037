"""Two windows on one dataset: the second is read-only and says so; a dead
window's lock never blocks; where locks do not work, saves merge instead of discarding."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from mocap_studio.core.errors import MocapInputError
from mocap_studio.review import session_store
from mocap_studio.review.log import LogLevel
from mocap_studio.review.session import SESSION_FILENAME
from mocap_studio.review.session_lock import LockRefused
from mocap_studio.review.session_merge import NOTE_SEPARATOR
from mocap_studio.review.session_reader import load_session
from mocap_studio.review.workspace import Workspace
from support.review_datasets import write_small_dataset

GROUP, OTHER = "session1/kick_left", "session2/punch"
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def private_config(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))


@pytest.fixture
def dataset(tmp_path):
    return write_small_dataset(tmp_path / "ds")


def window(dataset) -> tuple[Workspace, list]:
    workspace = Workspace()
    said = []  # (the event's signal, its arguments)
    workspace.events.all.connect(lambda change: said.append((change.signal, change.args)))
    workspace.open_dataset(dataset)
    return workspace, said


def test_a_second_window_opens_read_only_says_so_and_refuses_edits(dataset):
    first, _ = window(dataset)
    first.set_note("the first window's note", GROUP)
    second, said = window(dataset)
    assert second.read_only and "another window" in second.read_only and f"process {os.getpid()}" in second.read_only
    events = second.events
    assert any(e is events.session_notice and "read-only" in message for e, (_, message) in said)
    assert any(e is events.log and level is LogLevel.WARNING and "read-only" in message for e, (level, message) in said)
    assert second.note(GROUP) == "the first window's note"
    for edit in (
        lambda: second.set_note("lost?", GROUP),
        lambda: second.set_status("approved", GROUP),
        lambda: second.set_manual_flag("Chest.Rz", True, GROUP),
    ):
        with pytest.raises(MocapInputError, match="read-only"):
            edit()
    second.view.select_group(OTHER)  # looking around is fine, and writes nothing
    first.set_status("approved", GROUP)
    assert load_session(dataset / SESSION_FILENAME).review(GROUP).note == "the first window's note"
    assert not second.take_over()  # the first window still has it
    first.close_session()
    assert second.take_over() and second.read_only is None
    assert second.status(GROUP) == "approved"  # read again: the first window's last edit is there
    second.set_note("now the second window edits", GROUP)
    assert load_session(dataset / SESSION_FILENAME).review(GROUP).note == "now the second window edits"


HOLDER = textwrap.dedent("""
    import sys
    from mocap_studio.review.workspace import Workspace
    workspace = Workspace()
    workspace.open_dataset(sys.argv[1])
    workspace.set_note("written by the other process", sys.argv[2])
    print("ready", flush=True)
    sys.stdin.readline()
""")


@pytest.mark.slow
def test_another_process_holds_the_lock_until_it_is_killed(dataset, tmp_path):
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLDER, str(dataset), GROUP],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        assert holder.stdout.readline().strip() == "ready"
        second, _ = window(dataset)
        assert second.read_only and f"process {holder.pid}" in second.read_only
        assert second.note(GROUP) == "written by the other process"
    finally:
        holder.send_signal(signal.SIGKILL)  # a crash: the lock file stays, the lock does not
        holder.wait()
    assert (dataset / ".mocap-studio-session.lock").exists()
    third, _ = window(dataset)
    assert third.read_only is None  # the dead process's lock does not block
    assert second.take_over() is False  # the third window has it now
    third.set_status("approved", GROUP)
    assert load_session(dataset / SESSION_FILENAME).review(GROUP).status == "approved"


@pytest.fixture
def no_locks(monkeypatch):
    """As on a network folder where flock does not reach the other machine."""
    monkeypatch.setattr(
        session_store.SessionLock,
        "acquire",
        classmethod(lambda cls, path: LockRefused(Path(path), None, "no locks on this share")),
    )


def test_without_locks_two_windows_merge_instead_of_discarding_edits(dataset, no_locks):
    first, _ = window(dataset)
    second, said = window(dataset)
    assert first.read_only is None and second.read_only is None
    first.average_now(GROUP)
    second.average_now(GROUP)
    first.set_note("first: hips", GROUP)
    first.set_manual_flag("Chest.Rz", True, GROUP)
    second.set_status("approved", OTHER)  # finds the first window's saves: merges them in
    assert second.note(GROUP) == "first: hips" and "Chest.Rz" in second.flagged_channels(GROUP)
    assert any(e is second.events.session_notice and "saved this session too" in args[1] for e, args in said)
    second.set_manual_flag("Head.Rx", True, GROUP)
    first.set_note("first: hips, and the arm", GROUP)  # both changed the group: nothing is dropped
    saved = load_session(dataset / SESSION_FILENAME)
    assert saved.review(OTHER).status == "approved"
    assert saved.review(GROUP).note == "first: hips, and the arm"
    flags = [(e.channel, e.choice.value) for e in saved.review(GROUP).edits]
    assert flags == [("Chest.Rz", "flagged"), ("Head.Rx", "flagged")]
    assert "Head.Rx" in first.flagged_channels(GROUP)  # the first window's result took it too


def test_without_locks_both_windows_typing_one_note_keep_both_texts(dataset, no_locks):
    first, _ = window(dataset)
    second, _ = window(dataset)
    first.set_note("typed in the first window", GROUP)
    second.set_note("typed in the second window", GROUP)
    note = load_session(dataset / SESSION_FILENAME).review(GROUP).note
    assert note == "typed in the second window" + NOTE_SEPARATOR + "typed in the first window"


def test_an_undo_in_the_other_window_is_honoured_when_its_base_is_known(dataset, no_locks):
    first, _ = window(dataset)
    first.average_now(GROUP)
    first.set_manual_flag("Chest.Rz", True, GROUP)
    second, _ = window(dataset)  # opens the first window's save: its base is known
    second.average_now(GROUP)
    second.undo_edit(group_path=GROUP)
    first.set_status("needs work", GROUP)
    saved = load_session(dataset / SESSION_FILENAME).review(GROUP)
    assert saved.status == "needs work" and saved.edits == []

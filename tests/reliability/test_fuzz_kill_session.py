"""Kill a window's autosave with SIGKILL at random moments: the session file is always
a complete, readable version, the last one saved or the one being saved; no edit reported as
saved is lost; the next window opens it without a word of trouble, and the lock of the killed
process never blocks it."""

from __future__ import annotations

import os
import queue
import random
import signal
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import pytest

from mocap_studio.review.session import SESSION_FILENAME
from mocap_studio.review.session_places import backup_paths
from mocap_studio.review.session_reader import read_session_file
from mocap_studio.review.session_store import SessionStore
from support.fuzz_support import count, fuzz_counts, fuzz_examples  # noqa: F401
from support.review_datasets import write_small_dataset

pytestmark = pytest.mark.usefixtures("fuzz_counts")
SUITE = "kill -9 of the autosave"
REPO = Path(__file__).resolve().parents[2]

EDITOR = textwrap.dedent("""
    import sys
    from mocap_studio.review.workspace import Workspace
    run, group = sys.argv[2], sys.argv[3]
    workspace = Workspace()
    workspace.open_dataset(sys.argv[1])
    assert workspace.read_only is None, workspace.read_only
    print("ready", flush=True)
    i = 0
    while True:
        i += 1
        workspace.set_note(f"run {run} note {i}", group)  # autosaved before it returns
        workspace.set_manual_flag("Chest.Rz", i % 2 == 0, group)
        print(i, flush=True)
""")


def _lines(stream, into: queue.Queue) -> None:
    for line in stream:
        into.put(line.strip())


def kill_while_saving(dataset: Path, env: dict, run: int, after: float) -> int:
    """Start an editor, kill it ``after`` seconds into its saves; the last save it reported done."""
    proc = subprocess.Popen(
        [sys.executable, "-c", EDITOR, str(dataset), str(run), "session1/kick_left"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=_lines, args=(proc.stdout, lines), daemon=True).start()
    try:
        assert lines.get(timeout=120) == "ready", proc.stderr.read()
        try:
            proc.wait(timeout=after)
        except subprocess.TimeoutExpired:
            pass
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read()
    done = 0
    while not lines.empty():
        line = lines.get()
        done = int(line) if line.isdigit() else done
    return done


def test_the_autosave_killed_at_random_moments_keeps_every_saved_edit(tmp_path):
    dataset = write_small_dataset(tmp_path / "ds")
    env = {
        **os.environ,
        "XDG_CONFIG_HOME": str(tmp_path / "config"),
        "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""),
    }
    rng = random.Random(int(os.environ.get("MOCAP_FUZZ_SEED", "14")))
    for run in range(max(3, fuzz_examples(300) // 100)):
        done = kill_while_saving(dataset, env, run, rng.uniform(0.0, 0.6))
        count(SUITE, "kills")
        read = read_session_file(dataset / SESSION_FILENAME)  # complete and readable, never a half
        assert read.set_aside == []
        note = read.session.groups["session1/kick_left"].note
        number = int(note.rsplit(" ", 1)[1]) if note.startswith(f"run {run} ") else 0
        assert number in (done, done + 1), f"{note!r} after {done} reported saves"  # the last one, or the next
        count(SUITE, "saves reported before the kill", done)
        for backup in backup_paths(dataset / SESSION_FILENAME):
            if backup.exists():
                read_session_file(backup)
        store = SessionStore(dataset.resolve())
        session = store.open()
        trouble = [n.message for n in store.take_notices() if n.level != "info"]
        assert trouble == [] and session.groups["session1/kick_left"].note == note
        store.close()
        count(SUITE, "complete session files")
    assert not [p for p in dataset.iterdir() if ".unreadable-" in p.name or ".set-aside-" in p.name]
    count(SUITE, "edits lost", 0)

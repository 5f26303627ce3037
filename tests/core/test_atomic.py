"""Atomic writes: temporary files of killed writers are cleaned, nobody else's file ever is."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from mocap_studio.core.atomic import STALE_AFTER_SECONDS, atomic_write_text

WRITER = """
import os, sys, time
from mocap_studio.core.atomic import atomic_open
with atomic_open(sys.argv[1]) as fh:
    fh.write("half of it")
    fh.flush()
    print("writing", flush=True)
    if sys.argv[2] == "die":
        os.kill(os.getpid(), 9)
    time.sleep(600)
"""


def start_writer(target, mode):
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(target), mode], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "writing"
    return proc


def temporaries(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".part"))


def backdate(path, seconds):
    then = time.time() - seconds
    os.utime(path, (then, then))


def test_a_killed_writers_temporary_is_removed_by_the_next_write(tmp_path):
    target = tmp_path / "template_la.bvh"
    proc = start_writer(target, "die")
    assert proc.wait() == -signal.SIGKILL
    (left,) = temporaries(tmp_path)
    assert left.startswith(".template_la.bvh.") and f"-{proc.pid}-" in left
    atomic_write_text(target, "new")  # too fresh to judge: a writer in another pid namespace?
    assert temporaries(tmp_path) == [left]
    backdate(tmp_path / left, STALE_AFTER_SECONDS + 1)
    atomic_write_text(target, "newer")
    assert temporaries(tmp_path) == [] and target.read_text() == "newer"


def test_a_live_writers_temporary_is_never_removed_however_old(tmp_path):
    target = tmp_path / "report.json"
    proc = start_writer(target, "live")
    try:
        (live,) = temporaries(tmp_path)
        backdate(tmp_path / live, 3 * 86400)
        atomic_write_text(target, "{}")
        assert temporaries(tmp_path) == [live]
    finally:
        proc.kill()
        proc.wait()


def test_only_our_naming_is_touched_and_other_hosts_get_a_day(tmp_path):
    target = tmp_path / "a.txt"
    week = 7 * 86400
    kept = {
        "a.txt.part": week,  # a user's file: not our naming
        ".a.txt.part": week,
        ".a.txt.my notes.part": week,
        ".b.txt.0123abcd-1-x7y8z9q1.part": week,  # another target's: cleaned when b.txt is written
        ".a.txt.0123abcd-1-x7y8z9q1.part": 3600,  # another host's, an hour old
        ".a.txt.k3j4h5g6.part": 3600,  # an older version's naming (no pid), an hour old
    }
    removed = {".a.txt.0123abcd-2-x7y8z9q1.part": 2 * 86400, ".a.txt.k3j4h5g7.part": 2 * 86400}
    for name, age in {**kept, **removed}.items():
        (tmp_path / name).write_text("x")
        backdate(tmp_path / name, age)
    (tmp_path / ".a.txt.0123abcd-3-folder00.part").mkdir()
    (tmp_path / ".a.txt.0123abcd-4-linklink.part").symlink_to(tmp_path / "a.txt.part")
    backdate(tmp_path / ".a.txt.0123abcd-3-folder00.part", week)
    atomic_write_text(target, "x")
    assert set(temporaries(tmp_path)) == set(kept) | {
        ".a.txt.0123abcd-3-folder00.part",
        ".a.txt.0123abcd-4-linklink.part",
    }


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to give a file to another user")
def test_another_users_temporary_is_left_alone(tmp_path):
    name = ".a.txt.k3j4h5g6.part"
    (tmp_path / name).write_text("x")
    os.chown(tmp_path / name, 65534, 65534)
    backdate(tmp_path / name, 7 * 86400)
    atomic_write_text(tmp_path / "a.txt", "x")
    assert temporaries(tmp_path) == [name]

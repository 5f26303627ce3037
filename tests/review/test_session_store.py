"""Session safety: broken, stale and fallback copies, backups, renamed datasets.

Tests run as root here, where a folder without write permission is still writable: a folder
"turning read-only" or a full disk is simulated by making the write to one place raise
(PermissionError, OSError(ENOSPC)); a folder marked read-only at opening is a real chmod, which
the session respects even as root (``folder_is_writable``).
"""

from __future__ import annotations

import errno
import json
import os
import stat
from pathlib import Path

import pytest

from mocap_studio.core.errors import MocapInputError
from mocap_studio.review import session_store
from mocap_studio.review.session import SESSION_FILENAME, Session
from mocap_studio.review.session_places import BACKUPS, backup_paths, config_session_path, stale_note_path
from mocap_studio.review.session_reader import load_session
from mocap_studio.review.session_store import SessionStore


@pytest.fixture(autouse=True)
def private_config(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))


@pytest.fixture
def dataset(tmp_path) -> Path:
    folder = tmp_path / "data"
    folder.mkdir()
    return folder


def opened(dataset, fingerprint=""):
    store = SessionStore(Path(dataset).resolve(), fingerprint)
    return store, store.open()


def messages(store) -> list[str]:
    return [n.message for n in store.take_notices()]


def write_note(dataset, note, group="g", fingerprint=""):
    store, session = opened(dataset, fingerprint)
    session.review(group).note = note
    path = store.save(session)
    store.close()
    return path


def failing_writes_to(monkeypatch, folder: Path, error: OSError):
    """Writes of session files into ``folder`` raise ``error`` (a full disk, a folder turned read-only)."""
    real = session_store.atomic_write_text

    def write(path, text):
        if Path(path).parent == folder:
            raise error
        return real(path, text)

    monkeypatch.setattr(session_store, "atomic_write_text", write)


# ---- item 3: an unreadable file -----------------------------------------------------------------


def test_an_unreadable_session_is_kept_aside_and_the_last_good_copy_used(dataset):
    write_note(dataset, "first")
    write_note(dataset, "second")  # the first version is now the newest backup
    path = dataset / SESSION_FILENAME
    broken = b'{"format": "mocap-studio-session", "version": 2, "groups": {'
    path.write_bytes(broken)
    store, session = opened(dataset)
    said = messages(store)
    assert session.review("g").note == "first"
    kept = [p for p in dataset.iterdir() if ".unreadable-" in p.name]
    assert len(kept) == 1 and kept[0].read_bytes() == broken
    assert any("not valid JSON" in m and kept[0].name in m and "last good copy" in m for m in said), said
    # item 3: the next run's work goes to the session file itself and survives the run after
    session.review("g").note = "work after the breakage"
    store.save(session)
    store.close()
    assert opened(dataset)[1].review("g").note == "work after the breakage"


def test_work_saved_by_an_older_version_beside_a_broken_file_is_restored(dataset):
    """Versions before the save counters saved to ….json.new after finding an unreadable file, and lost it next time."""
    (dataset / SESSION_FILENAME).write_text("{broken")
    older = Session(dataset=str(dataset))
    older.review("g").note = "work of the run after the breakage"
    older.save(dataset / (SESSION_FILENAME + ".new"))
    store, session = opened(dataset)
    assert session.review("g").note == "work of the run after the breakage"
    session.review("g").status = "approved"
    store.save(session)
    store.close()
    assert load_session(dataset / SESSION_FILENAME).review("g").note == "work of the run after the breakage"


def test_backups_keep_the_last_good_versions_that_changed_a_decision(dataset):
    store, session = opened(dataset)
    for i in range(BACKUPS + 3):
        session.review("g").note = f"note {i}"
        store.save(session)
        session.ui["channel"] = f"C{i}.Rz"  # a selection alone makes no backup
        store.save(session)
    store.close()
    notes = [load_session(p).review("g").note for p in backup_paths(dataset / SESSION_FILENAME)]
    assert notes == [f"note {i}" for i in range(BACKUPS + 1, 1, -1)]


def test_a_file_corrupted_while_open_is_kept_aside_before_the_save_replaces_it(dataset):
    store, session = opened(dataset)
    session.review("g").note = "mine"
    store.save(session)
    (dataset / SESSION_FILENAME).write_text("garbage from a crashed editor")
    session.review("g").status = "approved"
    store.save(session)
    assert [p.read_text() for p in dataset.iterdir() if ".unreadable-" in p.name] == ["garbage from a crashed editor"]
    assert load_session(dataset / SESSION_FILENAME).review("g").status == "approved"


def test_a_hand_edited_file_opens_without_its_bad_parts_and_keeps_the_original(dataset):
    text = json.dumps(
        {
            "format": "mocap-studio-session",
            "version": 1,
            "groups": {"bad": "abc", "good": {"note": "kept", "manual_flags": "Hips.Rz"}},
        }
    )
    (dataset / SESSION_FILENAME).write_text(text)
    store, session = opened(dataset)
    said = messages(store)
    assert session.review("good").note == "kept" and session.review("good").edits == []
    assert any("2 part(s)" in m and "group 'bad'" in m and "manual_flags" in m for m in said), said
    originals = [p for p in dataset.iterdir() if ".set-aside-" in p.name]
    assert [p.read_text() for p in originals] == [text]
    store.close()
    opened(dataset)  # opening again does not copy the same original twice
    assert len([p for p in dataset.iterdir() if ".set-aside-" in p.name]) == 1


# ---- item 4: the fallback place and the newest copy ---------------------------------------------


@pytest.mark.parametrize(
    "error", [OSError(errno.ENOSPC, "No space left on device"), PermissionError(errno.EACCES, "Permission denied")]
)
def test_after_a_fallback_the_newest_copy_wins_and_the_stale_one_is_told(dataset, monkeypatch, error):
    write_note(dataset, "old, beside the dataset")
    store, session = opened(dataset)
    with monkeypatch.context() as patch:
        failing_writes_to(patch, dataset.resolve(), error)
        session.review("g").note = "new, in the config folder"
        saved = store.save(session)
        session.review("g").note = "newer, in the config folder"
        assert store.save(session) == saved
        session.review("g").note = "new, in the config folder"
        assert store.save(session) == saved
    assert saved == config_session_path(dataset)
    told = [m for m in messages(store) if "cannot save beside the dataset" in m]
    assert len(told) == 1 and str(saved) in told[0]  # once, not at every save
    store.close()
    # item 4: the next start restores the newer copy, wherever it is, and never overwrites it with the old
    store, session = opened(dataset)
    assert session.review("g").note == "new, in the config folder"
    said = messages(store)
    assert any(f"from {saved}" in m for m in said) and any("older copy" in m for m in said)
    session.review("g").status = "approved"
    assert store.save(session) == dataset.resolve() / SESSION_FILENAME  # the dataset's place again
    assert load_session(saved).review("g").note == "new, in the config folder"  # left as it was
    assert str(dataset.resolve() / SESSION_FILENAME) in stale_note_path(saved).read_text()  # and told
    store.close()
    assert opened(dataset)[1].review("g").status == "approved"


def test_a_dataset_folder_marked_read_only_saves_to_the_config_folder(dataset):
    dataset.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        path = write_note(dataset, "in the config folder")  # even root leaves a folder marked read-only alone
        assert path == config_session_path(dataset) and not (dataset / SESSION_FILENAME).exists()
        assert opened(dataset)[1].review("g").note == "in the config folder"
    finally:
        dataset.chmod(stat.S_IRWXU)


def test_the_older_copy_beside_a_read_only_dataset_is_named_in_the_log(dataset):
    write_note(dataset, "old, beside the dataset")
    dataset.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        store, session = opened(dataset)
        session.review("g").note = "new"
        assert store.save(session) == config_session_path(dataset)
        said = messages(store)
        assert any("older copy" in m and str(dataset.resolve() / SESSION_FILENAME) in m for m in said), said
        store.close()
        assert opened(dataset)[1].review("g").note == "new"
    finally:
        dataset.chmod(stat.S_IRWXU)


def test_both_places_failing_is_an_oserror_and_the_session_stays_in_memory(dataset, monkeypatch):
    store, session = opened(dataset)

    def full(path, text):
        raise OSError(errno.ENOSPC, "No space left on device")

    session.review("g").note = "kept"
    with monkeypatch.context() as patch:
        patch.setattr(session_store, "atomic_write_text", full)
        with pytest.raises(OSError):
            store.save(session)
    assert store.save(session) == dataset.resolve() / SESSION_FILENAME  # the disk has room again
    assert load_session(dataset / SESSION_FILENAME).review("g").note == "kept"


# ---- item 9: a renamed read-only dataset ---------------------------------------------------------


def test_a_renamed_read_only_dataset_adopts_its_session_by_fingerprint(dataset, tmp_path):
    dataset.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        write_note(dataset, "the expert's work", fingerprint="f" * 40)
    finally:
        dataset.chmod(stat.S_IRWXU)
    renamed = tmp_path / "data, renamed"
    dataset.rename(renamed)
    renamed.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        other, fresh = opened(renamed, fingerprint="0" * 40)  # other recordings: nothing adopted
        assert fresh.groups == {} and not any("same recordings" in m for m in messages(other))
        other.close()
        store, session = opened(renamed, fingerprint="f" * 40)
        assert session.review("g").note == "the expert's work"
        said = messages(store)
        assert any("same recordings" in m and str(dataset.resolve()) in m for m in said), said
        session.review("g").status = "approved"
        assert store.save(session) == config_session_path(renamed)
        store.close()
        assert opened(renamed, fingerprint="f" * 40)[1].review("g").status == "approved"
    finally:
        renamed.chmod(stat.S_IRWXU)


def test_the_fingerprint_follows_names_and_contents_not_the_folder(tmp_path):
    from mocap_studio.core.dataset import scan_dataset
    from mocap_studio.review.session_places import dataset_fingerprint
    from support.review_datasets import write_small_dataset

    first = dataset_fingerprint(scan_dataset(write_small_dataset(tmp_path / "a")))
    assert first == dataset_fingerprint(scan_dataset(write_small_dataset(tmp_path / "b")))
    grown = tmp_path / "b" / "session1" / "kick_left"
    (grown / "extra.bvh").write_bytes(next(grown.glob("*.bvh")).read_bytes())
    assert dataset_fingerprint(scan_dataset(tmp_path / "b")) != first


# ---- the same on real file systems: a read-only mount, a disk that fills up -------------------


def test_a_dataset_on_a_read_only_mount_keeps_its_session_in_the_config_folder(tmp_path):
    from mocap_studio.review.workspace import Workspace
    from support.mount_support import tmpfs
    from support.review_datasets import write_small_dataset

    with tmpfs(tmp_path / "mount", size_kb=1024) as read_only:
        dataset = write_small_dataset(tmp_path / "mount" / "ds")
        read_only()
        workspace = Workspace()
        workspace.open_dataset(dataset)
        assert workspace.read_only is None  # the lock lives in the config folder too
        workspace.set_note("on a read-only share", "session1/kick_left")
        assert load_session(config_session_path(dataset)).review("session1/kick_left").note == "on a read-only share"
        assert not (dataset / SESSION_FILENAME).exists()


def test_a_disk_that_fills_up_mid_session_loses_nothing(tmp_path):
    from mocap_studio.review.workspace import Workspace
    from support.mount_support import fill, tmpfs
    from support.review_datasets import write_small_dataset

    group = "session1/kick_left"
    with tmpfs(tmp_path / "mount", size_kb=1024):
        dataset = write_small_dataset(tmp_path / "mount" / "ds")
        workspace = Workspace()
        log = []
        workspace.events.log.connect(lambda level, message: log.append(message))
        workspace.open_dataset(dataset)
        workspace.set_note("before the disk filled", group)
        fill(dataset)
        workspace.set_note("while the disk is full", group)
        assert any("cannot save beside the dataset (No space left on device)" in m for m in log)
        assert load_session(dataset / SESSION_FILENAME).review(group).note == "before the disk filled"
        assert load_session(config_session_path(dataset)).review(group).note == "while the disk is full"
        workspace.close_session()
        (dataset / "filler").unlink()
        again = Workspace()
        again.open_dataset(dataset)
        assert again.note(group) == "while the disk is full"  # the newer copy, in the config folder
        again.set_status("approved", group)
        back = load_session(dataset / SESSION_FILENAME).review(group)
        assert (back.note, back.status) == ("while the disk is full", "approved")
        assert stale_note_path(config_session_path(dataset)).is_file()
        again.close_session()


# ---- a second window ----------------------------------------------------------------------------


def test_a_second_window_on_the_dataset_shows_the_session_and_saves_nothing(dataset):
    write_note(dataset, "from the first window")
    first, session = opened(dataset)
    try:
        second, shown = opened(dataset)
        assert shown.review("g").note == "from the first window" and second.read_only
        shown.review("g").note = "from the second window"
        with pytest.raises(MocapInputError, match="read-only"):
            second.save(shown)
        second.close()
        assert load_session(dataset / SESSION_FILENAME).review("g").note == "from the first window"
    finally:
        first.close()


def test_a_session_pinned_to_a_file_of_its_own_is_saved_there(dataset, tmp_path):
    store, session = opened(dataset)
    try:
        session.path = tmp_path / "pinned.json"
        session.review("g").note = "pinned"
        assert store.save(session) == tmp_path / "pinned.json"
        assert load_session(tmp_path / "pinned.json").review("g").note == "pinned"
        assert not (dataset / SESSION_FILENAME).exists() and not config_session_path(dataset).exists()
    finally:
        store.close()


def _one_digit_changed(file: Path) -> None:
    """Another content under the same name and size (and modification time)."""
    before = file.stat()
    text = file.read_text()
    digit = next(i for i in range(len(text) - 1, 0, -1) if text[i] in "12345678")
    file.write_text(text[:digit] + str(int(text[digit]) + 1) + text[digit + 1 :])
    os.utime(file, ns=(before.st_atime_ns, before.st_mtime_ns))


def test_another_datasets_session_is_adopted_only_when_the_contents_match(tmp_path):
    """Two read-only datasets with the same file names and sizes: the second takes over the first's
    session only when its recordings hold the same bytes (a renamed, moved or copied dataset)."""
    import shutil

    from mocap_studio.review.workspace import Workspace
    from support.review_datasets import write_small_dataset

    group = "session1/kick_left"
    first = write_small_dataset(tmp_path / "first")
    same, changed = tmp_path / "copy", tmp_path / "other"
    shutil.copytree(first, same)
    shutil.copytree(first, changed)
    _one_digit_changed(changed / group / "sample2.bvh")
    for folder in (first, same, changed):
        folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        workspace = Workspace()
        workspace.open_dataset(first)
        workspace.set_note("the expert's work on the first", group)
        workspace.close_session()
        log = []
        other = Workspace()
        other.events.log.connect(lambda level, message: log.append(message))
        other.open_dataset(changed)
        assert other.note(group) == "" and not any("same recordings" in m for m in log), log
        other.close_session()
        copy = Workspace()
        copy.open_dataset(same)
        assert copy.note(group) == "the expert's work on the first"
        copy.close_session()
    finally:
        for folder in (first, same, changed):
            folder.chmod(stat.S_IRWXU)

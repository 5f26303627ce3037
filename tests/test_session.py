"""The review session file: round trip, version check, atomic save, read-only dataset fallback."""

from __future__ import annotations

import json
import stat
from pathlib import Path

import pytest

from mocap_studio.core.edits import FlagEdit, LcacEdit
from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.core.results import FlagChoice
from mocap_studio.review.session import (
    SESSION_FILENAME,
    GroupReview,
    Session,
    config_session_path,
    load_session,
    open_session,
)


@pytest.fixture(autouse=True)
def private_config(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))


def a_session(dataset) -> Session:
    session = Session(dataset=str(dataset), parameters=AveragingParameters(correction_tolerance=100.0, channel_set="paper16"))
    review = session.review("s1/kick")
    review.status = "needs work"
    review.note = "hips look wrong — check Rz"
    review.history.push(FlagEdit("Hips.Rz", FlagChoice.FLAGGED))
    review.history.push(FlagEdit("Chest.Rx", FlagChoice.UNFLAGGED))
    review.history.push(LcacEdit("Hips.Rz", "Hips.Rx", ("la",), 7))
    session.ui["group"] = "s1/kick"
    return session


def test_round_trip_beside_the_dataset(tmp_path):
    dataset = tmp_path / "data"
    dataset.mkdir()
    saved = a_session(dataset).save()
    assert saved == dataset / SESSION_FILENAME
    restored, problem = open_session(dataset)
    assert problem is None
    original = a_session(dataset)
    assert restored.parameters == original.parameters
    assert restored.groups["s1/kick"] == original.groups["s1/kick"]
    assert restored.ui == original.ui
    data = json.loads(saved.read_text(encoding="utf-8"))
    assert data["version"] == 2
    assert [e["kind"] for e in data["groups"]["s1/kick"]["edits"]] == ["flag", "flag", "lcac"]
    assert data["groups"]["s1/kick"]["edits"][2]["companion"] == "Hips.Rx"


def test_untouched_groups_are_not_written(tmp_path):
    session = Session(dataset=str(tmp_path))
    session.review("a")  # looked at, nothing decided
    session.review("b").note = "ok"
    path = session.save()
    assert list(json.loads(path.read_text())["groups"]) == ["b"]


def test_read_only_dataset_falls_back_to_the_config_folder(tmp_path):
    dataset = tmp_path / "readonly"
    dataset.mkdir()
    dataset.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        # even root, who could write there, leaves a folder marked read-only alone
        saved = a_session(dataset).save()
        assert saved == config_session_path(dataset)
        assert not (dataset / SESSION_FILENAME).exists()
        restored, problem = open_session(dataset)
        assert problem is None and restored.review("s1/kick").note.startswith("hips")
    finally:
        dataset.chmod(stat.S_IRWXU)


def test_save_elsewhere_then_keep_saving_there(tmp_path):
    session = a_session(tmp_path)
    elsewhere = tmp_path / "mine" / "review.json"
    session.save(elsewhere)
    session.review("s1/kick").note = "second thought"
    session.save()
    assert load_session(elsewhere).review("s1/kick").note == "second thought"


def test_atomic_save_leaves_the_old_file_when_writing_fails(tmp_path, monkeypatch):
    session = a_session(tmp_path)
    path = session.save()
    before = path.read_bytes()
    session.review("s1/kick").note = "never written"

    def fail(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(json, "dumps", fail)
    with pytest.raises(RuntimeError):
        session.save()
    assert path.read_bytes() == before
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]


@pytest.mark.parametrize(
    "content, words",
    [
        ("{not json", "not valid JSON"),
        ('{"format": "something else"}', "not a MoCap Studio session"),
        ('{"format": "mocap-studio-session", "version": 99}', "version 99"),
        ('{"format": "mocap-studio-session", "version": 1, "groups": {"g": {"status": "done?"}}}', "status"),
        (
            '{"format": "mocap-studio-session", "version": 1, "groups": {"g": {"edits": [{"channel": "A.Rz"}]}}}',
            "invalid session content",
        ),
        ('{"format": "mocap-studio-session", "version": 2, "groups": {"g": {"edits": [{"kind": "x"}]}}}', "edit kind"),
        (
            '{"format": "mocap-studio-session", "version": 2, "groups": {"g": {"edits": [{"kind": "flag", "channel": "A.Rz", '
            '"choice": "maybe"}]}}}',
            "invalid session content",
        ),
    ],
)
def test_bad_session_files_are_clear_errors(tmp_path, content, words):
    path = tmp_path / SESSION_FILENAME
    path.write_text(content)
    with pytest.raises(MocapInputError) as info:
        load_session(path)
    assert words in info.value.describe() and str(path) in info.value.describe()


def test_a_broken_session_is_reported_and_never_overwritten(tmp_path):
    path = tmp_path / SESSION_FILENAME
    path.write_text("{broken")
    session, problem = open_session(tmp_path)
    assert "not valid JSON" in problem
    session.review("g").note = "new work"
    session.save()
    assert path.read_text() == "{broken"
    assert load_session(session.path).review("g").note == "new work"


def test_group_review_emptiness():
    assert GroupReview().is_empty()
    assert not GroupReview(status="approved").is_empty()
    review = GroupReview()
    review.history.push(FlagEdit("A.Rz", "flagged"))
    assert not review.is_empty()


V1_FILE = Path(__file__).parent / "data" / "session_v1.json"  # written by the code of main at f583578


def test_a_version_1_session_reads_into_the_list_of_edits(tmp_path):
    session = load_session(V1_FILE)
    review = session.groups["session1/kick_left"]
    assert review.edits == [
        FlagEdit("LeftLeg.Ry", FlagChoice.FLAGGED),
        FlagEdit("Head.Rx", FlagChoice.UNFLAGGED),
        LcacEdit("Chest.Rz", "Chest.Ry", ("la", "na"), 7),
        LcacEdit("Head.Rz", "Head.Rx", ("na",), 3),
    ]
    assert (review.status, review.note) == ("needs work", "hips jerky — check Rz")
    assert session.groups["session2/punch"].status == "approved" and session.groups["session2/punch"].edits == []
    # parameter keys of version 1 (dba_max_iter, dba_tol) are read under today's names
    assert session.parameters == AveragingParameters(dba_iterations=30, dba_tolerance=1e-4, dtw_window=20, median_window=7)
    assert session.ui == {"group": "session1/kick_left", "channel": "Chest.Rz"}
    saved = json.loads(session.save(tmp_path / "again.json").read_text(encoding="utf-8"))
    assert saved["version"] == 2 and load_session(tmp_path / "again.json").groups == session.groups


def test_unwritable_dataset_folder_uses_the_config_folder_even_as_root(tmp_path, monkeypatch):
    from mocap_studio.review import session as session_module

    dataset = tmp_path / "shared"
    dataset.mkdir()
    monkeypatch.setattr(session_module, "folder_is_writable", lambda folder: False)
    saved = a_session(dataset).save()
    assert saved == config_session_path(dataset) and saved.is_file()
    assert not (dataset / SESSION_FILENAME).exists()
    restored, problem = open_session(dataset)
    assert problem is None and restored.path == saved

"""The review session file: round trip, version check, atomic save, odd and hand-edited files."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from mocap_studio.core.edits import FlagEdit, LcacEdit
from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.core.results import FlagChoice
from mocap_studio.review.session import SESSION_FILENAME, GroupReview, Session
from mocap_studio.review.session_places import config_session_path
from mocap_studio.review.session_reader import load_session, parse_session_bytes, read_session_file
from mocap_studio.review.session_store import SessionStore


@pytest.fixture(autouse=True)
def private_config(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))


def a_session(dataset) -> Session:
    session = Session(
        dataset=str(dataset), parameters=AveragingParameters(correction_tolerance=100.0, channel_set="paper16")
    )
    review = session.review("s1/kick")
    review.status = "needs work"
    review.note = "hips look wrong — check Rz"
    review.history.push(FlagEdit("Hips.Rz", FlagChoice.FLAGGED))
    review.history.push(FlagEdit("Chest.Rx", FlagChoice.UNFLAGGED))
    review.history.push(LcacEdit("Hips.Rz", "Hips.Rx", ("la",), 7))
    session.ui["group"] = "s1/kick"
    return session


def reopen(dataset):
    store = SessionStore(Path(dataset).resolve())
    session = store.open()
    return session, store


def test_round_trip_beside_the_dataset(tmp_path):
    dataset = tmp_path / "data"
    dataset.mkdir()
    store = SessionStore(dataset)
    store.open()
    saved = store.save(a_session(dataset))
    store.close()
    assert saved == dataset / SESSION_FILENAME
    restored, _ = reopen(dataset)
    original = a_session(dataset)
    assert restored.parameters == original.parameters
    assert restored.groups["s1/kick"] == original.groups["s1/kick"]
    assert restored.ui == original.ui
    data = json.loads(saved.read_text(encoding="utf-8"))
    assert data["version"] == 2 and data["saves"] == 1
    assert [e["kind"] for e in data["groups"]["s1/kick"]["edits"]] == ["flag", "flag", "lcac"]
    assert data["groups"]["s1/kick"]["edits"][2]["companion"] == "Hips.Rx"


def test_untouched_groups_are_not_written(tmp_path):
    session = Session(dataset=str(tmp_path))
    session.review("a")  # looked at, nothing decided
    session.review("b").note = "ok"
    path = session.save(tmp_path / "s.json")
    assert list(json.loads(path.read_text())["groups"]) == ["b"]


def test_atomic_save_leaves_the_old_file_when_writing_fails(tmp_path, monkeypatch):
    session = a_session(tmp_path)
    path = session.save(tmp_path / SESSION_FILENAME)
    before = path.read_bytes()
    session.review("s1/kick").note = "never written"

    def fail(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(json, "dumps", fail)
    with pytest.raises(RuntimeError):
        session.save(path)
    assert path.read_bytes() == before
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]


@pytest.mark.parametrize(
    "content, words",
    [
        (b"{not json", "not valid JSON"),
        (b'{"format": "something else"}', "not a MoCap Studio session"),
        (b"[1, 2]", "not a MoCap Studio session"),
        (b'{"format": "mocap-studio-session", "version": 99}', "version 99"),
        (b'{"format": "mocap-studio-session", "version": true}', "version True"),
        (b'{"format": "mocap-studio-session", "version": 2, "note": "caf\xe9"}', "not UTF-8"),
        (
            b'{"format": "mocap-studio-session", "version": 2, "ui": ' + b"[" * 100000 + b"]" * 100000 + b"}",
            "nested too deeply",
        ),
    ],
)
def test_a_file_that_is_no_session_is_one_clear_error(tmp_path, content, words):
    path = tmp_path / SESSION_FILENAME
    path.write_bytes(content)
    with pytest.raises(MocapInputError) as info:
        load_session(path)
    assert words in info.value.describe() and str(path) in info.value.describe()


def test_a_byte_order_mark_is_no_error(tmp_path):
    path = tmp_path / SESSION_FILENAME
    text = a_session(tmp_path).to_text()
    path.write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))
    assert load_session(path).review("s1/kick").note == "hips look wrong — check Rz"


V1 = '{"format": "mocap-studio-session", "version": 1, "groups": %s}'
V2 = '{"format": "mocap-studio-session", "version": 2, "groups": %s}'


@pytest.mark.parametrize(
    "text, kept, said",
    [
        (V1 % "[]", {}, "groups: a list instead of an object"),
        (
            V1 % '{"g": "abc", "h": {"note": "fine"}}',
            {"h": ("to review", "fine", [])},
            "group 'g': text instead of an object",
        ),
        (
            V1 % '{"g": {"manual_flags": "Hips.Rz", "note": "n"}}',
            {"g": ("to review", "n", [])},
            "manual_flags 'Hips.Rz' is text, not a list",
        ),
        (
            V1 % '{"g": {"manual_flags": ["Hips.Rz", 5, ""]}}',
            {"g": ("to review", "", [FlagEdit("Hips.Rz", "flagged")])},
            "manual_flags entry 5 is not a channel name",
        ),
        (V1 % '{"g": {"status": "done?", "note": "n"}}', {"g": ("to review", "n", [])}, "status 'done?' is not one of"),
        (V1 % '{"g": {"note": 5}}', {"g": ("to review", "", [])}, "note 5 is a number, not text"),
        (V1 % '{"g": {"edits": [{"channel": "A.Rz"}]}}', {"g": ("to review", "", [])}, "missing 'companion'"),
        (
            V1
            % '{"g": {"edits": [{"channel": "A.Rz", "companion": "A.Rx", "targets": ["la"], "median_window": 1e400}]}}',
            {"g": ("to review", "", [])},
            "edits #1",
        ),
        (
            V2
            % '{"g": {"manual_flags": ["Hips.Rz"], "edits": [{"kind": "flag", "channel": "Hips.Rz", "choice": "flagged"}]}}',
            {"g": ("to review", "", [FlagEdit("Hips.Rz", "flagged")])},
            "manual_flags is not read in a version 2 file",
        ),
        (V2 % '{"g": {"edits": "Hips.Rz"}}', {"g": ("to review", "", [])}, "edits: text instead of a list"),
        (
            V2 % '{"g": {"edits": [{"kind": "x"}, {"kind": "flag", "channel": "A.Rz", "choice": "maybe"}]}}',
            {"g": ("to review", "", [])},
            "unknown edit kind 'x'",
        ),
        (
            V2 % '{"g": {"edits": [{"kind": "flag", "channel": ["A.Rz"], "choice": "flagged"}]}}',
            {"g": ("to review", "", [])},
            "channel ['A.Rz'] is not a channel name",
        ),
        (
            V2 % '{"g": {"edits": [{"kind": "lcac", "channel": "A.Rz", "companion": "A.Rx", "targets": "la", '
            '"median_window": 3}]}}',
            {"g": ("to review", "", [])},
            "LCAC targets",
        ),
    ],
)
def test_hand_edited_parts_are_set_aside_and_said(tmp_path, text, kept, said):
    read = parse_session_bytes(text.encode(), tmp_path / "s.json")
    got = {g: (r.status, r.note, r.edits) for g, r in read.session.groups.items()}
    assert got == kept
    assert any(said in line for line in read.set_aside), read.set_aside
    # what opened saves and reads back as it is, with nothing left to set aside
    again = parse_session_bytes(read.session.to_text().encode(), tmp_path / "s.json")
    assert again.set_aside == [] and again.session.groups == {
        g: r for g, r in read.session.groups.items() if not r.is_empty()
    }


@pytest.mark.parametrize(
    "parameters, said",
    [
        ({"correction_tolerance": "abc"}, "correction_tolerance = 'abc': correction_tolerance must be a number"),
        ({"correction_tolerance": None}, "needs a value"),
        ({"correction_tolerance": float("nan")}, "between"),
        ({"dba_iterations": 2.5}, "whole number"),
        ({"methods": "la"}, "methods must be among"),
        ({"shared_variance": "yes"}, "shared_variance must be one of"),
        ({"median_window": 4}, "odd"),
    ],
)
def test_a_bad_parameter_is_its_default_and_said(tmp_path, parameters, said):
    data = {"format": "mocap-studio-session", "version": 2, "parameters": {**parameters, "outlier_factor": 4.0}}
    read = parse_session_bytes(json.dumps(data).encode(), tmp_path / "s.json")
    assert read.session.parameters == AveragingParameters(outlier_factor=4.0)  # the good one is kept
    assert any(said in line for line in read.set_aside), read.set_aside


def test_group_review_emptiness():
    assert GroupReview().is_empty()
    assert not GroupReview(status="approved").is_empty()
    review = GroupReview()
    review.history.push(FlagEdit("A.Rz", "flagged"))
    assert not review.is_empty()


V1_FILE = Path(__file__).parents[1] / "data" / "session_v1.json"  # written by the code of main at f583578


def test_a_version_1_session_reads_into_the_list_of_edits(tmp_path):
    read = read_session_file(V1_FILE)
    session = read.session
    assert read.set_aside == []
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
    assert session.parameters == AveragingParameters(
        dba_iterations=30, dba_tolerance=1e-4, dtw_window=20, median_window=7
    )
    assert session.ui == {"group": "session1/kick_left", "channel": "Chest.Rz"}
    saved = json.loads(session.save(tmp_path / "again.json").read_text(encoding="utf-8"))
    assert saved["version"] == 2 and load_session(tmp_path / "again.json").groups == session.groups


def non_utf8_folder(tmp_path) -> Path:
    return Path(os.fsdecode(os.fsencode(tmp_path) + b"/caf\xe9 data"))


def test_a_dataset_path_that_is_not_utf8_has_a_config_place_and_saves(tmp_path):
    dataset = non_utf8_folder(tmp_path)
    dataset.mkdir()
    place = config_session_path(dataset)  # raised UnicodeEncodeError before
    assert "caf\\xe9 data" in place.name and place.name.encode("utf-8")
    session = a_session(dataset)
    session.review("caf\\xe9 kick").note = "caf\udce9: a name's byte as it came from the disk"
    store = SessionStore(dataset)
    store.open()
    path = store.save(session)
    assert path.read_bytes().isascii()
    back = load_session(path)
    assert back.dataset == str(dataset) and back.review("caf\\xe9 kick").note == session.review("caf\\xe9 kick").note


def test_a_group_folder_that_is_not_utf8_autosaves(tmp_path):
    from mocap_studio.review.workspace import Workspace
    from support.review_datasets import write_small_dataset

    dataset = write_small_dataset(non_utf8_folder(tmp_path))
    os.rename(dataset / "session2", Path(os.fsdecode(os.fsencode(dataset) + b"/sess\xff2")))
    workspace = Workspace()
    workspace.open_dataset(dataset)
    group = next(g for g in workspace.group_paths() if g.startswith("sess\\xff2"))
    workspace.set_note("a note on a group whose folder name is not UTF-8", group)
    workspace.set_status("approved", group)
    assert load_session(dataset / SESSION_FILENAME).review(group).status == "approved"


# ---- numbers beyond reason and files that are no files ------------------------------------------


def _session_text(**parts) -> str:
    return json.dumps({"format": "mocap-studio-session", "version": 2, **parts})


@pytest.mark.parametrize("window", [10**9 + 1, 10**30 + 1, 1e300, 101, 7.5])
def test_an_lcac_window_beyond_reason_is_set_aside_at_once(tmp_path, window):
    """A hand-edited odd but huge median window would average for minutes and run out of memory."""
    edit = {"kind": "lcac", "channel": "Hips.Rz", "companion": "Hips.Rx", "targets": ["la"], "median_window": window}
    path = tmp_path / "session.json"
    path.write_text(_session_text(groups={"g": {"edits": [edit]}}))
    read = read_session_file(path)
    assert read.session.review("g").edits == []
    (said,) = read.set_aside
    assert "odd number from 1 to 99" in said and len(said) < 300, said


@pytest.mark.parametrize("saved_at", [1e300, 1e18, 253402300800.0])
@pytest.mark.parametrize("saves", [3, 10**30])
def test_a_save_time_or_counter_beyond_reason_opens(tmp_path, saved_at, saves):
    dataset = tmp_path / "data"
    dataset.mkdir()
    (dataset / SESSION_FILENAME).write_text(
        _session_text(saved_at=saved_at, saves=saves, groups={"g": {"note": "kept"}})
    )
    session, store = reopen(dataset)
    try:
        assert session.review("g").note == "kept" and session.saved_at == 0.0 and session.saves <= 3
        store.save(session)
    finally:
        store.close()


def _finishes(work, seconds: float = 30.0):
    """The value of ``work()``, which must not block (a daemon thread, abandoned if it does)."""
    import threading

    outcome = []
    thread = threading.Thread(target=lambda: outcome.append(work()), daemon=True)
    thread.start()
    thread.join(seconds)
    assert not thread.is_alive(), "blocked"
    return outcome[0]


def test_a_fifo_as_the_session_file_is_refused_at_once_and_kept_aside(tmp_path):
    dataset = tmp_path / "data"
    dataset.mkdir()
    os.mkfifo(dataset / SESSION_FILENAME)
    store = SessionStore(dataset)
    session = _finishes(store.open)
    try:
        said = [n.message for n in store.take_notices()]
        assert any("not a regular file" in m and "kept aside" in m for m in said), said
        session.review("g").note = "saved where the FIFO was"
        _finishes(lambda: store.save(session))
        assert load_session(dataset / SESSION_FILENAME).review("g").note == "saved where the FIFO was"
    finally:
        store.close()

"""The review session file: round trip, version check, atomic save, read-only dataset fallback."""

from __future__ import annotations

import json
import stat

import pytest

from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.results import AveragingParameters
from mocap_studio.review.session import (
    SESSION_FILENAME,
    EditRecipe,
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
    review.manual_flags.add("Hips.Rz")
    review.manual_unflags.add("Chest.Rx")
    review.edits.append(EditRecipe("Hips.Rz", "Hips.Rx", ("la",), 7))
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
    assert data["version"] == 1 and data["groups"]["s1/kick"]["edits"][0]["companion"] == "Hips.Rx"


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

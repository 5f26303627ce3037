"""Fuzz the session reader and the session store: any JSON structure, any bytes and
mutated real session files either open (the bad parts set aside, each said) or are one clear
error naming the file, never a traceback; what opens saves and reads back as it opened; a store
on a folder holding such a file always opens and saves."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mocap_studio.core.edits import FlagEdit, LcacEdit
from mocap_studio.core.errors import MocapInputError
from mocap_studio.review.session import SESSION_FILENAME, Session
from mocap_studio.review.session_reader import parse_session, parse_session_bytes, read_session_file
from mocap_studio.review.session_store import SessionStore
from support.fuzz_support import apply_mutations, count, fuzz_counts, fuzz_examples, mutation_lists  # noqa: F401

pytestmark = pytest.mark.usefixtures("fuzz_counts")
FUZZ = settings(
    max_examples=fuzz_examples(150),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture],
)

SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True),
    st.text(max_size=12),
    st.sampled_from(["la", "na", "flag", "lcac", "flagged", "approved", "Hips.Rz", "Chest.Rx", "to review", "all"]),
)
JSON = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=20,
)
KEYS = st.sampled_from(
    [
        "status",
        "note",
        "edits",
        "manual_flags",
        "manual_unflags",
        "kind",
        "channel",
        "choice",
        "companion",
        "targets",
        "median_window",
        "correction_tolerance",
        "methods",
        "dtw_window",
    ]
)


def _group_like():
    edit = st.dictionaries(KEYS, JSON | SCALARS, max_size=6)
    return st.one_of(JSON, st.dictionaries(KEYS, JSON | st.lists(edit, max_size=3), max_size=5))


SESSION_LIKE = st.fixed_dictionaries(
    {"format": st.just("mocap-studio-session"), "version": st.sampled_from([1, 2, 2, 3, 0, True, "2"])},
    optional={
        "groups": JSON | st.dictionaries(st.text(max_size=10), _group_like(), max_size=4),
        "parameters": JSON | st.dictionaries(KEYS, SCALARS | JSON, max_size=5),
        "ui": JSON,
        "saves": JSON,
        "saved_at": JSON,
        "dataset": JSON,
        "writer": JSON,
        "fingerprint": JSON,
    },
)


def good_session_bytes() -> bytes:
    session = Session(dataset="/data/ds")
    review = session.review("s1/kick")
    review.note, review.status = "hips — check", "needs work"
    review.history.push(FlagEdit("Hips.Rz", "flagged"))
    review.history.push(LcacEdit("Chest.Rz", "Chest.Ry", ("la", "na"), 5))
    session.review("s2/punch").status = "approved"
    session.ui = {"group": "s1/kick", "channel": "Chest.Rz", "templates": ["la"]}
    return session.to_text().encode()


def check_opened(read, suite: str) -> None:
    """What opened writes back and reads again as it opened, with nothing more to set aside."""
    text = read.session.to_text()
    again = parse_session_bytes(text.encode(), "again.json")
    assert again.set_aside == []
    assert again.session.decisions() == read.session.decisions() and again.session.ui == read.session.ui
    assert all(isinstance(line, str) and "\n" not in line for line in read.set_aside)
    count(suite, "opened with parts set aside" if read.set_aside else "opened")


def check(parse, given, suite: str) -> None:
    """``parse(given, path)`` opens a session or raises the one clear error naming the file."""
    count(suite, "cases")
    try:
        read = parse(given, "fuzzed.json")
    except MocapInputError as exc:
        assert exc.file == "fuzzed.json" and "\n" not in exc.describe()
        count(suite, "clear errors")
        return
    check_opened(read, suite)


@FUZZ
@given(JSON)
def test_session_reader_on_arbitrary_json(data):
    check(parse_session, data, "session: arbitrary JSON")


@FUZZ
@given(SESSION_LIKE)
def test_session_reader_on_session_like_json(data):
    check(parse_session, data, "session: session-like JSON")


@FUZZ
@given(st.binary(max_size=300))
def test_session_reader_on_arbitrary_bytes(raw):
    check(parse_session_bytes, raw, "session: arbitrary bytes")


@FUZZ
@given(mutation_lists())
def test_session_reader_on_mutated_session_files(mutations):
    check(parse_session_bytes, apply_mutations(good_session_bytes(), mutations), "session: mutated files")


@FUZZ
@given(mutations=mutation_lists())
def test_the_store_opens_and_saves_whatever_file_it_finds(monkeypatch, mutations):
    suite = "session store: mutated files"
    count(suite, "cases")
    with tempfile.TemporaryDirectory() as folder:
        monkeypatch.setenv("XDG_CONFIG_HOME", str(Path(folder) / "config"))
        dataset = Path(folder) / "ds"
        dataset.mkdir()
        (dataset / SESSION_FILENAME).write_bytes(apply_mutations(good_session_bytes(), mutations))
        store = SessionStore(dataset)
        session = store.open()
        problems = [n for n in store.take_notices() if n.level != "info"]
        session.review("new/group").note = "work after opening"
        store.save(session)
        store.close()
        reread = read_session_file(dataset / SESSION_FILENAME)
        assert reread.set_aside == [] and reread.session.review("new/group").note == "work after opening"
        kept = [p for p in dataset.iterdir() if ".unreadable-" in p.name or ".set-aside-" in p.name]
        assert bool(kept) == bool(problems)  # whatever was not read is kept as it was, and said
        count(suite, "recovered" if problems else "opened")


def test_a_deeply_nested_file_is_a_clear_error_not_a_recursion_error(tmp_path):
    path = tmp_path / SESSION_FILENAME
    path.write_text(
        '{"format": "mocap-studio-session", "version": 2, "groups": ' + '{"a": ' * 50000 + "1" + "}" * 50001
    )
    with pytest.raises(MocapInputError, match="nested too deeply"):
        read_session_file(path)

"""Reading a session file, hand-edited or damaged, without ever failing on a part of it.

A file that is not a session at all (not UTF-8 text, not JSON, nested beyond reason, another
format or a newer version) is one :class:`~mocap_studio.core.errors.MocapInputError` naming the
file; ``session_store`` then keeps it aside and starts from the last good copy. Anything less is
read part by part: a group that is not an object, a status that is not one of the three, a note
that is not text, an edit that cannot be made, a parameter outside its range, ``manual_flags``
given as one string, ... is *set aside*: left out of the session, with one line saying what and
why in :attr:`ReadSession.set_aside`; the rest of the file opens as it was.

What a hand-edited file can hold: version 1 kept manual flags and unflags as lists of channel
names (``manual_flags``, ``manual_unflags``) and LCAC edits without a ``kind``; version 2 keeps
every decision as an edit with a ``kind`` (``{"kind": "flag", "channel": "Hips.Rz", "choice":
"flagged"}``), so ``manual_flags`` in a version-2 file is not read (and said).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path

from ..core.edits import Edit, EditHistory, FlagEdit, LcacEdit, edit_from_json
from ..core.errors import MocapInputError
from ..core.parameters import AveragingParameters, parameter_fields
from ..core.regular_files import read_regular
from ..core.results import FlagChoice
from .session import (
    DEFAULT_STATUS,
    REVIEW_STATUSES,
    SESSION_FORMAT,
    SESSION_VERSION,
    GroupReview,
    Session,
)

MAX_SESSION_BYTES = 64 * 2**20  # a session of thousands of groups and notes is a few MB


@dataclass
class ReadSession:
    session: Session
    set_aside: list[str] = field(default_factory=list)  # each part left out, with why


def read_session_file(path: str | Path) -> ReadSession:
    """The session in a file; MocapInputError when the file is not a session at all."""
    path = Path(path)
    try:
        raw = read_regular(path, MAX_SESSION_BYTES)
    except OSError as exc:
        raise MocapInputError(f"cannot read the session file: {exc.strerror or exc}", path) from None
    return parse_session_bytes(raw, path)


def load_session(path: str | Path) -> Session:
    return read_session_file(path).session


def parse_session_bytes(raw: bytes, path: str | Path) -> ReadSession:
    if len(raw) > MAX_SESSION_BYTES:
        raise MocapInputError(f"larger than {MAX_SESSION_BYTES // 2**20} MB: not a session file", path)
    try:
        text = raw.decode("utf-8-sig")  # a byte-order mark an editor added is no error
    except UnicodeDecodeError as exc:
        raise MocapInputError(f"the session file is not UTF-8 text (byte {exc.start})", path) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MocapInputError(f"the session file is not valid JSON: {exc.msg}", path, exc.lineno) from None
    except RecursionError:
        raise MocapInputError("the session file is nested too deeply to be a session", path) from None
    return parse_session(data, path)


def parse_session(data, path: str | Path) -> ReadSession:
    """A session from its JSON: MocapInputError when it is no session of a version we read,
    otherwise every part that cannot be read is set aside (module docstring)."""
    if not isinstance(data, dict) or data.get("format") != SESSION_FORMAT:
        raise MocapInputError("not a MoCap Studio session file", path)
    version = data.get("version")
    if type(version) is not int or not 1 <= version <= SESSION_VERSION:
        raise MocapInputError(
            f"session format version {_shown(version)} is not supported (this program reads 1 to {SESSION_VERSION})",
            path,
        )
    aside: list[str] = []
    session = Session(
        dataset=_text(data.get("dataset")),
        parameters=_parameters(data.get("parameters", {}), aside),
        groups=_groups(data.get("groups", {}), version, aside),
        ui=_ui(data.get("ui")),
        path=Path(path),
        saves=_count(data.get("saves")),
        saved_at=_time(data.get("saved_at")),
        writer=_text(data.get("writer")),
        fingerprint=_text(data.get("fingerprint")),
        based_on=_text(data.get("based_on")),
    )
    return ReadSession(session, aside)


def review_from_json(data: dict) -> GroupReview:
    """A group's review as this program wrote it (merged from another copy)."""
    return _group(data, SESSION_VERSION, [], "")


def parameters_from_json(data: dict) -> AveragingParameters:
    return _parameters(data, [])


# ---- parts ---------------------------------------------------------------------------------------


def _shown(value, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _kind(value) -> str:
    names = {dict: "an object", list: "a list", str: "text", bool: "true/false", type(None): "null"}
    return names.get(type(value), "a number")


def _text(value) -> str:
    return value if isinstance(value, str) else ""


MAX_SAVES = 2**53  # a save counter beyond it was not counted (JSON's exact integers end there)
LATEST_SAVE_TIME = 253402300799.0  # 9999-12-31 23:59:59 UTC: the last moment a clock can show


def _count(value) -> int:
    return value if type(value) is int and 0 <= value <= MAX_SAVES else 0


def _time(value) -> float:
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    return float(value) if number and 0 <= value <= LATEST_SAVE_TIME else 0.0


def _ui(value) -> dict:
    """What the window showed: flat values only (the window checks each when it restores it);
    anything else is no decision of the expert's and is dropped without a word."""
    if not isinstance(value, dict):
        return {}
    return {k: v for k, v in value.items() if _flat(v) or (isinstance(v, list) and all(_flat(x) for x in v))}


def _flat(value) -> bool:
    return value is None or isinstance(value, (str, bool, int)) or (isinstance(value, float) and math.isfinite(value))


def _parameters(value, aside: list[str]) -> AveragingParameters:
    if not isinstance(value, dict):
        aside.append(f"parameters: {_kind(value)} instead of an object (the defaults are used)")
        return AveragingParameters()
    good = {}
    for spec in parameter_fields():
        key = next((k for k in (spec.name, *spec.option.old_keys) if k in value), None)
        if key is None:
            continue
        try:
            AveragingParameters(**{spec.name: value[key]})
        except Exception as exc:  # any value at all may be in a hand-edited file
            aside.append(
                f"parameter {key} = {_shown(value[key])}: {exc} (the default "
                f"{_shown(spec.to_user(spec.default))} is used)"
            )
        else:
            good[spec.name] = value[key]
    try:
        return AveragingParameters(**good)
    except Exception as exc:  # each value is valid alone: a combination would be refused here
        aside.append(f"parameters: {exc} (the defaults are used)")
        return AveragingParameters()


def _groups(value, version: int, aside: list[str]) -> dict[str, GroupReview]:
    if not isinstance(value, dict):
        aside.append(f"groups: {_kind(value)} instead of an object of groups (all set aside)")
        return {}
    groups = {}
    for path, item in value.items():
        if not isinstance(item, dict):
            aside.append(f"group {path!r}: {_kind(item)} instead of an object")
            continue
        groups[path] = _group(item, version, aside, f"group {path!r}")
    return groups


def _group(data: dict, version: int, aside: list[str], where: str) -> GroupReview:
    review = GroupReview()
    status = data.get("status", DEFAULT_STATUS)
    if status in REVIEW_STATUSES and isinstance(status, str):
        review.status = status
    else:
        aside.append(
            f"{where}: status {_shown(status)} is not one of {', '.join(REVIEW_STATUSES)} ({DEFAULT_STATUS!r} is used)"
        )
    note = data.get("note", "")
    if isinstance(note, str):
        review.note = note
    else:
        aside.append(f"{where}: note {_shown(note)} is {_kind(note)}, not text")
    edits = _version1_edits(data, aside, where) if version == 1 else _edits(data, aside, where)
    review.history = EditHistory(edits)
    return review


def _edits(data: dict, aside: list[str], where: str) -> list[Edit]:
    for old in ("manual_flags", "manual_unflags"):
        if old in data:
            aside.append(
                f"{where}: {old} is not read in a version {SESSION_VERSION} file "
                '(flags are edits: {"kind": "flag", "channel": ..., "choice": "flagged"})'
            )
    return _edit_list(data.get("edits", []), edit_from_json, aside, f"{where}: edits")


def _version1_edits(data: dict, aside: list[str], where: str) -> list[Edit]:
    flags = []
    for key, choice in (("manual_flags", FlagChoice.FLAGGED), ("manual_unflags", FlagChoice.UNFLAGGED)):
        channels = data.get(key, [])
        if not isinstance(channels, list):
            aside.append(f"{where}: {key} {_shown(channels)} is {_kind(channels)}, not a list of channel names")
            continue
        for channel in channels:
            if isinstance(channel, str) and channel:
                flags.append(FlagEdit(channel, choice))
            else:
                aside.append(f"{where}: {key} entry {_shown(channel)} is not a channel name")
    flags.sort(key=lambda e: (e.choice is FlagChoice.UNFLAGGED, e.channel))  # as version 1 applied them
    return flags + _edit_list(data.get("edits", []), LcacEdit.from_json, aside, f"{where}: edits")  # v1: LCAC only


def _edit_list(value, make, aside: list[str], where: str) -> list[Edit]:
    if not isinstance(value, list):
        aside.append(f"{where}: {_kind(value)} instead of a list")
        return []
    edits = []
    for number, item in enumerate(value, start=1):
        try:
            edits.append(_checked(make(item)))
        except Exception as exc:  # KeyError, TypeError, ValueError, OverflowError, ...: any is said
            problem = f"missing {exc}" if isinstance(exc, KeyError) else str(exc)
            aside.append(f"{where} #{number} {_shown(item)}: {problem}")
    return edits


def _checked(edit: Edit) -> Edit:
    """An edit whose names are names: the classes take whatever JSON gave their fields. A text
    field that defaults to "" (a note, a reason) is free text and may stay empty."""
    for f in fields(edit):
        value = getattr(edit, f.name)
        if f.type in ("str", str) and f.default != "" and not (isinstance(value, str) and value):
            raise ValueError(f"{f.name} {_shown(value)} is not a channel name")
    hash(edit)  # a list where a name belongs would fail later, in a set of edits
    return edit

"""Three-way merge of two copies of a session's decisions, so neither copy's edits are lost.

Used when a save finds that someone else saved the session since this window read it (a second
window where the lock could not exclude it: a network folder). ``base`` is what this window
last read or wrote, ``ours`` what it holds now, ``theirs`` what is on disk. Per group: what only
one side changed is taken from that side; when both changed a group, its status and the
parameters are this window's, the notes are joined (unless one contains the other), and the
edits are this window's plus the other's new ones, without those either side undid.
"""

from __future__ import annotations

from .session import DEFAULT_STATUS

EMPTY_GROUP = {"status": DEFAULT_STATUS, "note": "", "edits": []}
NOTE_SEPARATOR = "\n\n[saved in another window:]\n"


def merge_decisions(base: dict, ours: dict, theirs: dict) -> tuple[dict, list[str]]:
    """(merged decisions, one line per thing taken from theirs or joined)."""
    said = []
    parameters = _pick(base.get("parameters"), ours.get("parameters"), theirs.get("parameters"))
    if parameters != ours.get("parameters"):
        said.append("the parameters")
    elif _both_changed(base.get("parameters"), ours.get("parameters"), theirs.get("parameters")):
        said.append("the parameters were changed in both windows: this window's are kept")
    groups = {}
    taken, joined = [], []
    names = sorted(set(base.get("groups", {})) | set(ours.get("groups", {})) | set(theirs.get("groups", {})))
    for name in names:
        b, o, t = (copy.get("groups", {}).get(name, EMPTY_GROUP) for copy in (base, ours, theirs))
        merged = _merge_group(b, o, t) if _both_changed(b, o, t) else _pick(b, o, t)
        if merged != o:
            (joined if _both_changed(b, o, t) else taken).append(name)
        if merged != EMPTY_GROUP:
            groups[name] = merged
    if taken:
        said.append("the review of " + ", ".join(taken))
    if joined:
        said.append("both windows' changes of " + ", ".join(joined))
    return {"parameters": parameters, "groups": groups}, said


def changed_groups(before: dict, after: dict) -> list[str]:
    """The groups whose review differs between two decisions."""
    a, b = before.get("groups", {}), after.get("groups", {})
    return sorted(name for name in set(a) | set(b) if a.get(name, EMPTY_GROUP) != b.get(name, EMPTY_GROUP))


def _both_changed(b, o, t) -> bool:
    return o != b and t != b and o != t


def _pick(b, o, t):
    """The side that changed (ours when both did)."""
    return t if o == b else o


def _merge_group(b: dict, o: dict, t: dict) -> dict:
    return {
        "status": _pick(b.get("status"), o.get("status"), t.get("status")),
        "note": _merge_note(b.get("note", ""), o.get("note", ""), t.get("note", "")),
        "edits": _merge_edits(b.get("edits", []), o.get("edits", []), t.get("edits", [])),
    }


def _merge_note(b: str, o: str, t: str) -> str:
    if not _both_changed(b, o, t):
        return _pick(b, o, t)
    if t in o:
        return o
    if o in t:
        return t
    return o + NOTE_SEPARATOR + t


def _merge_edits(b: list, o: list, t: list) -> list:
    kept = [e for e in o if e not in b or e in t]  # ours, less what they undid
    return kept + [e for e in t if e not in b and e not in o]  # and what they added

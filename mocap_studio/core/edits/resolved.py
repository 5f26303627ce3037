"""Mark a flagged channel resolved (the expert looked and decided: fixed by LCAC, harmless, left
as it is), or open it again: a note on the flag, which stays on the channel for the report.

It changes no curve and no flag choice; the latest such edit of a channel decides, as with the
manual flag (``flag.py``), so "resolve, reopen" is two undoable steps.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..results import GroupResult
from .base import Edit, edit_kind


@edit_kind
@dataclass(frozen=True)
class ResolveFlagEdit(Edit):
    kind = "resolve_flag"
    channel: str
    resolved: bool = True
    note: str = ""

    def __post_init__(self):
        object.__setattr__(self, "resolved", bool(self.resolved))
        object.__setattr__(self, "note", str(self.note).strip())

    @property
    def channels(self) -> tuple[str, ...]:
        return (self.channel,)

    def apply(self, result: GroupResult) -> None:
        """Nothing in the result changes: the resolution is read off its edits (``resolution_of``)."""

    def describe(self) -> str:
        if not self.resolved:
            return f"reopened the flag of {self.channel}"
        return f"resolved the flag of {self.channel}" + (f": {self.note}" if self.note else "")


def resolution_of(edits, channel: str) -> ResolveFlagEdit | None:
    """The channel's standing resolution (its latest resolve edit, when that resolves), or None."""
    for edit in reversed(list(edits)):
        if isinstance(edit, ResolveFlagEdit) and edit.channel == channel:
            return edit if edit.resolved else None
    return None

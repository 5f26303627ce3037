"""A flag by hand as an edit: the expert flags a channel, unflags it, or leaves it to the rules."""

from __future__ import annotations

from dataclasses import dataclass

from ..results import FlagChoice, GroupResult
from .base import Edit, edit_kind

_WORDS = {
    FlagChoice.FLAGGED: "flagged {} by hand",
    FlagChoice.UNFLAGGED: "unflagged {} by hand",
    FlagChoice.AUTOMATIC: "cleared the manual flag of {}",
}


@edit_kind
@dataclass(frozen=True)
class FlagEdit(Edit):
    kind = "flag"
    channel: str
    choice: FlagChoice

    def __post_init__(self):
        object.__setattr__(self, "choice", FlagChoice(self.choice))

    @property
    def channels(self) -> tuple[str, ...]:
        return (self.channel,)

    def apply(self, result: GroupResult) -> None:
        if self.choice is FlagChoice.AUTOMATIC:
            result.flag_choices.pop(self.channel, None)
        else:
            result.flag_choices[self.channel] = self.choice

    def describe(self) -> str:
        return _WORDS[self.choice].format(self.channel)


def flag_choice_in(edits, channel: str) -> FlagChoice:
    """The choice a list of edits leaves for a channel: its last flag edit's."""
    for edit in reversed(list(edits)):
        if isinstance(edit, FlagEdit) and edit.channel == channel:
            return edit.choice
    return FlagChoice.AUTOMATIC

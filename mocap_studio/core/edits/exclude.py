"""Leave a recording out of a group's average (a detected duplicate, a botched repetition), with
the expert's reason: an edit that acts before averaging, so the templates, metrics and flags of
the result are those of the remaining recordings, and undoing it brings the recording back.

The recording is named by its dataset-relative file name, not by its position: X4 of a group
of ten is X3 once an earlier recording is left out, while its file name stays what it is.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import GroupError
from ..group_input import GroupInput, LeftOut
from ..results import GroupResult
from .base import Edit, edit_kind


@edit_kind
@dataclass(frozen=True)
class ExcludeRecordingEdit(Edit):
    kind = "exclude_recording"
    acts_before_averaging = True
    recording: str  # dataset-relative file name, as GroupInput.names holds it
    reason: str = ""

    def __post_init__(self):
        if not self.recording:
            raise ValueError("name the recording to leave out")
        object.__setattr__(self, "reason", str(self.reason).strip())

    @property
    def channels(self) -> tuple[str, ...]:
        return ()

    def apply(self, result: GroupResult) -> None:
        """Nothing to change afterwards: the recording never reached the result."""

    def apply_to_input(self, group_input: GroupInput) -> GroupInput:
        if self.recording not in group_input.names:
            return group_input  # left out already (a second edit of the same file) or gone from the folder
        keep = [i for i, name in enumerate(group_input.names) if name != self.recording]
        if len(keep) < 2:
            raise GroupError(
                f"leaving out {self.recording} would leave {len(keep)} recording(s); averaging needs 2",
                group_input.path,
            )
        return replace(
            group_input,
            recordings=tuple(group_input.recordings[i] for i in keep),
            names=tuple(group_input.names[i] for i in keep),
            left_out=(*group_input.left_out, LeftOut(self.recording, self.describe_reason())),
        )

    def describe_reason(self) -> str:
        return f"left out by the reviewer: {self.reason}" if self.reason else "left out by the reviewer"

    def describe(self) -> str:
        return f"excluded {self.recording} from the average" + (f" ({self.reason})" if self.reason else "")


def excluded_recordings(edits) -> dict[str, str]:
    """File name -> reason of every recording the edits leave out, in the order they were left out."""
    return {e.recording: e.reason for e in edits if isinstance(e, ExcludeRecordingEdit)}

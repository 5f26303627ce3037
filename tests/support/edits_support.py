"""An edit that acts before averaging, written for the tests (the shape 'exclude recording X' takes)."""

from __future__ import annotations

from dataclasses import dataclass, replace

from mocap_studio.core.edits import Edit


@dataclass(frozen=True)
class LeaveOut(Edit):
    """An edit that acts before averaging: the shape 'exclude recording X, with a reason' takes."""

    kind = "test-leave-out"
    acts_before_averaging = True
    name: str

    @property
    def channels(self):
        return ()

    def apply_to_input(self, group_input):
        keep = [i for i, n in enumerate(group_input.names) if n != self.name]
        return replace(
            group_input,
            recordings=tuple(group_input.recordings[i] for i in keep),
            names=tuple(group_input.names[i] for i in keep),
        )

    def describe(self):
        return f"left {self.name} out"

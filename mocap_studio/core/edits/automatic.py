"""The edits the parameters make: LCAC on every flagged channel (``lcac = flagged``), or only
where it lowers its joint's 3D error (``lcac = auto``).

LCAC judges a channel, and a per-channel metric cannot tell a repaired Euler branch from a
broken one (README: on the suit ``flagged`` repaired some groups and made others worse, a limb
16 cm off became 40 cm off). ``auto`` asks the pose instead: per joint — its flagged channels
together, since a branch flip moves two channels at once and correcting one alone leaves the
joint worse — and per paper template, the edits are applied and kept only if the joint's
geodesic error (the method's natural measure, docs/method.md §13) falls. Otherwise they are taken back
and the result lists them (``GroupResult.rejected_edits``) with the before → after that
rejected them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..channels import joint_of
from ..errors import GroupError
from ..methods import paper_methods, short_label
from ..pose_measures import Joint3D
from ..results import GroupResult
from .base import apply_edit, apply_edits
from .lcac import LcacEdit

__all__ = ["RejectedLcac", "automatic_edits"]


@dataclass(frozen=True)
class RejectedLcac:
    """LCAC edits of one joint and template that ``auto`` tried and took back."""

    edits: tuple[LcacEdit, ...]
    method: str
    before: Joint3D
    after: Joint3D

    @property
    def channels(self) -> tuple[str, ...]:
        return tuple(e.channel for e in self.edits)

    def describe(self) -> str:
        return (
            f"LCAC on {', '.join(self.channels)} not kept for {short_label(self.method)}: "
            f"3D {self.after.describe(self.before)}"
        )

    def to_json(self) -> dict:
        return {
            "channels": list(self.channels),
            "method": self.method,
            "errors_3d_before": self.before.to_json(),
            "errors_3d_after": self.after.to_json(),
        }


def automatic_edits(result: GroupResult, mode: str) -> None:
    """Set ``result.automatic_edits`` (and for ``auto`` ``result.rejected_edits``) for the LCAC
    mode of the parameters; a flagged channel without a companion is named in the warnings."""
    targets = tuple(m for m in paper_methods() if m in result.methods)
    if mode == "off" or not targets:
        return
    edits = []
    for channel in result.flagged_channels():
        try:
            edits.append(LcacEdit.on(result, channel, targets=targets))
        except GroupError as exc:
            result.warnings.append(f"{exc.message}: LCAC not applied")
    if mode == "auto":
        edits, result.rejected_edits = _keep_lowering(result, edits, targets)
    result.automatic_edits = tuple(edits)


def _keep_lowering(result: GroupResult, edits: list[LcacEdit], targets) -> tuple[list[LcacEdit], list[RejectedLcac]]:
    by_joint: dict[str, list[LcacEdit]] = {}
    for edit in edits:
        by_joint.setdefault(joint_of(edit.channel), []).append(edit)
    result.automatic_edits = ()
    apply_edits(result, ())
    kept: list[LcacEdit] = []
    rejected = []
    for joint, joint_edits in by_joint.items():
        for method in targets:
            trial = [replace(e, targets=(method,)) for e in joint_edits]
            records = [apply_edit(result, e, automatic=True) for e in trial]
            before, after = records[0].before_3d[method][joint], records[-1].after_3d[method][joint]
            if after.geodesic < before.geodesic:
                kept += trial
            else:
                rejected.append(RejectedLcac(tuple(trial), method, before, after))
                result.automatic_edits = tuple(kept)
                apply_edits(result, ())  # back to the kept ones (a replay: their work is kept per result)
    chosen = [
        replace(e, targets=t) for e in edits if (t := tuple(m for m in targets if replace(e, targets=(m,)) in kept))
    ]
    return chosen, rejected

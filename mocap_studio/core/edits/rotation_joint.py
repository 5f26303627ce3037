"""A second repair beside LCAC: use the rotation-space template for one joint (docs/method.md §12, §13).

Where the fourth flag rule finds a joint of a paper template far off in 3D (an arm averaged over
two Euler branches by LA, a joint out of step in NA's per-channel warps), the same method's
rotation-space template has that joint right by construction. This edit puts its Euler channels
for the joint into the paper template: LA ← LA-rot, NA ← NA-rot. It needs the rotation-space
template, which the engine computes whenever the 3D flag is on (``geodesic_threshold``) or the
method was chosen; the other joints keep the paper's curves.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import GroupError
from ..methods import get_method, paper_methods, short_label
from ..metrics import channel_metrics
from ..results import GroupResult
from .base import Edit, edit_kind


@edit_kind
@dataclass(frozen=True)
class RotationJointEdit(Edit):
    kind = "rotation_joint"
    joint: str
    joint_channels: tuple[str, ...]  # the joint's averaged rotation channels it replaces
    targets: tuple[str, ...] = field()  # paper methods (field(): no default, although Edit.targets has one)

    def __post_init__(self):
        object.__setattr__(self, "joint_channels", tuple(self.joint_channels))
        object.__setattr__(self, "targets", tuple(self.targets))
        if not self.targets or any(t not in paper_methods() for t in self.targets):
            raise ValueError(f"targets must be among {', '.join(paper_methods())}, got {list(self.targets)}")
        if not self.joint_channels or any(c.rsplit(".", 1)[0] != self.joint for c in self.joint_channels):
            raise ValueError(f"the channels of {self.joint} are needed, got {list(self.joint_channels)}")

    @classmethod
    def on(cls, result: GroupResult, joint: str, *, targets: tuple[str, ...] | None = None) -> RotationJointEdit:
        """The edit of a joint's channels averaged in this result, for every paper template computed."""
        targets = tuple(t for t in (targets or result.methods) if t in result.methods and t in paper_methods())
        if not targets:
            raise GroupError(
                "the rotation-space repair needs a paper template (LA or NA) that was computed", result.group_path
            )
        channels = tuple(c for c in result.channels if c.rsplit(".", 1)[0] == joint)
        if not channels:
            raise GroupError(f"{joint}: no rotation channel of it is averaged in this group", result.group_path)
        return cls(joint=joint, joint_channels=channels, targets=targets)

    @property
    def channels(self) -> tuple[str, ...]:
        return self.joint_channels

    def problem(self, result: GroupResult) -> str | None:
        missing = [twin for twin in map(_twin, self.targets) if twin not in result.rotation_motion]
        if missing:
            return f"the {' and '.join(map(short_label, missing))} template was not computed (the 3D flag is off)"
        for joint in result.per_channel_joints:
            if joint.name == self.joint:
                return f"its rotation-space template is the per-channel average ({joint.reason})"
        return None

    def apply(self, result: GroupResult) -> None:
        skeleton = result.skeleton_template.skeleton
        for method in self.targets:
            twin = _twin(method)
            for channel in self.joint_channels:
                curve, metrics = result.memo(
                    ("rotation_joint", twin, channel),
                    lambda t=twin, c=channel: self._compute(
                        result, result.rotation_motion[t][:, skeleton.channel_index(c)].copy(), c
                    ),
                )
                result.curves[method][channel] = curve
                result.metrics[method][channel] = metrics

    @staticmethod
    def _compute(result: GroupResult, curve, channel: str):
        return curve, channel_metrics(curve, result.stages[channel].rescaled)

    def describe(self) -> str:
        sources = ", ".join(f"{short_label(t)} ← {short_label(_twin(t))}" for t in self.targets)
        return f"rotation-space template for {self.joint} ({sources})"


def _twin(method: str) -> str:
    return get_method(method).twin

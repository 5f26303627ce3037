"""Named channel sets (docs/method.md §2)."""

from __future__ import annotations

from .skeleton import ROTATION_SUFFIXES, Skeleton

PAPER16_JOINTS = (
    "Hips",
    "LeftThigh",
    "LeftLeg",
    "RightThigh",
    "RightLeg",
    "SpineLow",
    "SpineMid",
    "Chest",
    "LeftShoulder",
    "LeftArm",
    "LeftForearm",
    "RightShoulder",
    "RightArm",
    "RightForearm",
    "Neck",
    "Head",
)
CHANNEL_SETS = ("all", "paper16")


def select_channels(skeleton: Skeleton, channel_set: str = "all") -> list[str]:
    """Rotation channels of a set, in skeleton order. ``all`` = every rotation channel in the file."""
    rotations = skeleton.rotation_channel_names
    if channel_set == "all":
        return rotations
    if channel_set == "paper16":
        missing = [j for j in PAPER16_JOINTS if j not in skeleton.joint_names]
        if missing:
            raise ValueError(f"channel set paper16 needs joints missing here: {', '.join(missing)}")
        wanted = set(PAPER16_JOINTS)
        return [n for n in rotations if n.rsplit(".", 1)[0] in wanted]
    raise ValueError(f"unknown channel set {channel_set!r}; choose from {', '.join(CHANNEL_SETS)}")


def joint_of(channel: str) -> str:
    return channel.rsplit(".", 1)[0]


def axis_of(channel: str) -> str:
    return channel.rsplit(".", 1)[1]


def sibling_rotation_channels(skeleton: Skeleton, channel: str) -> list[str]:
    """The joint's other rotation channels (candidates for LCAC's companion)."""
    joint = skeleton.joints[skeleton.joint_index(joint_of(channel))]
    return [f"{joint.name}.{c}" for c in joint.channels if c in ROTATION_SUFFIXES and f"{joint.name}.{c}" != channel]

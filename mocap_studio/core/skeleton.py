"""Hierarchical skeleton: joints, parents, offsets, channel order and End Sites."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# BVH channel keyword -> short suffix used everywhere in the product (plots, CSV, reports).
BVH_TO_SHORT = {
    "Xposition": "Dx",
    "Yposition": "Dy",
    "Zposition": "Dz",
    "Xrotation": "Rx",
    "Yrotation": "Ry",
    "Zrotation": "Rz",
}
SHORT_TO_BVH = {v: k for k, v in BVH_TO_SHORT.items()}
ROTATION_SUFFIXES = ("Rx", "Ry", "Rz")
POSITION_SUFFIXES = ("Dx", "Dy", "Dz")


@dataclass(frozen=True)
class Joint:
    name: str
    parent: int  # index into Skeleton.joints, -1 for the root
    offset: tuple[float, float, float]
    channels: tuple[str, ...]  # short suffixes in file order, e.g. ("Rz", "Ry", "Rx")
    end_sites: tuple[tuple[float, float, float], ...] = ()

    @property
    def rotation_order(self) -> str:
        """Axes of the rotation channels in file order, e.g. "ZYX" means R = Rz·Ry·Rx."""
        return "".join(c[1].upper() for c in self.channels if c in ROTATION_SUFFIXES)


@dataclass(frozen=True)
class Skeleton:
    joints: tuple[Joint, ...]
    _channel_index: dict = field(default=None, init=False, repr=False, compare=False, hash=False)

    def __post_init__(self):
        if not self.joints:
            raise ValueError("a skeleton needs at least one joint")
        names = [j.name for j in self.joints]
        if len(set(names)) != len(names):
            raise ValueError("joint names must be unique")
        for i, joint in enumerate(self.joints):
            if (i == 0) != (joint.parent == -1) or joint.parent >= i:
                raise ValueError("joints must be listed parents first with one root")
        index = {name: i for i, name in enumerate(self.channel_names)}
        object.__setattr__(self, "_channel_index", index)

    @property
    def root(self) -> Joint:
        return self.joints[0]

    @property
    def joint_names(self) -> list[str]:
        return [j.name for j in self.joints]

    @property
    def channel_names(self) -> list[str]:
        return [f"{j.name}.{c}" for j in self.joints for c in j.channels]

    @property
    def channel_count(self) -> int:
        return sum(len(j.channels) for j in self.joints)

    def channel_index(self, name: str) -> int:
        try:
            return self._channel_index[name]
        except KeyError:
            raise KeyError(f"no channel {name!r} in this skeleton") from None

    def joint_index(self, name: str) -> int:
        for i, joint in enumerate(self.joints):
            if joint.name == name:
                return i
        raise KeyError(f"no joint {name!r} in this skeleton")

    def joint_channel_slices(self) -> list[slice]:
        """The columns of the motion matrix that belong to each joint."""
        out, start = [], 0
        for joint in self.joints:
            out.append(slice(start, start + len(joint.channels)))
            start += len(joint.channels)
        return out

    @property
    def rotation_channel_names(self) -> list[str]:
        return [n for n in self.channel_names if n.rsplit(".", 1)[1] in ROTATION_SUFFIXES]

    @property
    def offsets(self) -> np.ndarray:
        return np.array([j.offset for j in self.joints], dtype=float)

    def first_difference(self, other: Skeleton) -> str | None:
        """What first differs in joints, hierarchy or channel order (offsets may differ)."""
        for i, (a, b) in enumerate(zip(self.joints, other.joints)):
            if a.name != b.name:
                return f"joint {i + 1} is {b.name!r}, expected {a.name!r}"
            pa = self.joints[a.parent].name if a.parent >= 0 else None
            pb = other.joints[b.parent].name if b.parent >= 0 else None
            if pa != pb:
                return f"joint {a.name!r} has parent {pb!r}, expected {pa!r}"
            if a.channels != b.channels:
                return f"joint {a.name!r} has channels {' '.join(b.channels)}, expected {' '.join(a.channels)}"
            if len(a.end_sites) != len(b.end_sites):
                return f"joint {a.name!r} has {len(b.end_sites)} End Sites, expected {len(a.end_sites)}"
        if len(self.joints) != len(other.joints):
            return f"{len(other.joints)} joints, expected {len(self.joints)}"
        return None

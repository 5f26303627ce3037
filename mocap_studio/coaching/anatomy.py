"""The body behind a skeleton's joints, in a coach's words: what each joint moves and how to say it.

A joint's rotation turns the segment that starts at it: from the joint to its *principal child*
(the one its body chain continues to — the spine, not a thigh, for the hips; the neck, not a
shoulder, for the chest — else its only child, else the child holding most of the body below
it), or to its End Site for the last joint of a chain. How a departure at a joint is said
depends on what the joint is (the roles of ``recognition/roles.py`` tell, for any producer's
names):

- **bend** — a hinge (``left_knee``, ``right_elbow``, …): the angle between the segment above
  and the segment below, so "more bent" or "straighter";
- **pelvis** — the joint playing ``hips`` (the root when no joint does): the whole body's
  orientation, said as a turn about the vertical ("turned more to the left") or a tilt of the
  segment above it ("tilted further forward");
- **direction** — every other joint with a segment: the direction its segment points ("higher",
  "more forward", "more to the left", in the body's heading frame);
- **none** — a joint with nothing to point (a last joint without End Site: the suit's hands and
  feet carry a sensor's orientation but no segment) or above the pelvis (Bandai Namco's static
  ``joint_Root``). Such joints count in the score, not in the moments.

Names: a role's words ("left knee"); a joint between two role points on a chain (the suit's
``SpineLow``/``SpineMid``, a collarbone joint) the chain's words ("lower spine", "left
collarbone"); otherwise the joint's own name.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import MocapInputError
from ..core.skeleton import Skeleton
from ..recognition.heading import HEADING_ROLES
from ..recognition.roles import CHAINS, RoleMap, resolve_roles

__all__ = ["Body", "JointWords", "body_of"]

KINDS = ("bend", "direction", "pelvis", "none")
HINGE_POINTS = ("knee", "elbow")
# what a role's joint moves (its segment), by the point it plays
SEGMENT_WORDS = {
    "chest": "chest",
    "neck": "neck",
    "head": "head",
    "hip": "thigh",
    "ankle": "foot",
    "shoulder": "upper arm",
    "wrist": "hand",
    "knee": "knee",
    "elbow": "elbow",
}
SPINE_WORDS = {1: ("spine",), 2: ("lower spine", "upper spine"), 3: ("lower spine", "middle spine", "upper spine")}


@dataclass(frozen=True)
class JointWords:
    """One joint as feedback speaks of it."""

    index: int
    name: str  # the file's
    words: str  # the joint: "left knee", "left hip", "lower spine", or its name
    part: str  # what moves: "left knee" (a hinge), "left thigh", "hips", "lower spine", or its name
    kind: str  # one of KINDS
    segment: np.ndarray | None  # (3,) unit vector of its segment in its own frame

    @property
    def reported(self) -> bool:
        return self.kind != "none"


@dataclass(frozen=True)
class Body:
    """The joints of one skeleton in words, and the joints that give the body's heading frame."""

    joints: tuple[JointWords, ...]
    parents: np.ndarray  # (J,)
    offsets: np.ndarray  # (J, 3): each joint's offset from its parent
    pelvis: int
    heading: dict[str, int] | None  # hips, chest, left_hip, right_hip -> joint; None when a role is missing
    naming: str

    @property
    def reported(self) -> list[int]:
        return [j.index for j in self.joints if j.reported]

    def of(self, kind: str) -> list[int]:
        return [j.index for j in self.joints if j.kind == kind]

    def by_name(self, name: str) -> JointWords:
        return next(j for j in self.joints if j.name == name)


def _roles(skeleton: Skeleton) -> RoleMap:
    try:
        return resolve_roles(skeleton)
    except MocapInputError:  # a naming whose chains contradict the hierarchy: words fall back to names
        return RoleMap({}, "no roles", tuple(skeleton.joint_names))


def _children(parents: np.ndarray) -> list[list[int]]:
    out: list[list[int]] = [[] for _ in parents]
    for j, p in enumerate(parents):
        if p >= 0:
            out[p].append(j)
    return out


def _descendants(children: list[list[int]], joint: int) -> set[int]:
    below, stack = set(), list(children[joint])
    while stack:
        j = stack.pop()
        below.add(j)
        stack.extend(children[j])
    return below


def _principal_child(joint: int, role: str | None, children, role_joints: dict[str, int]) -> int | None:
    kids = children[joint]
    if not kids:
        return None
    for upper, lower in CHAINS:  # the chain a role continues along (hips -> chest before the thighs)
        if upper == role and lower in role_joints:
            target = role_joints[lower]
            for kid in kids:
                if kid == target or target in _descendants(children, kid):
                    return kid
    return max(kids, key=lambda kid: (len(_descendants(children, kid)), -kid))


def _segment(skeleton: Skeleton, joint: int, child: int | None, offsets: np.ndarray) -> np.ndarray | None:
    vector = offsets[child] if child is not None else next(iter(skeleton.joints[joint].end_sites), None)
    if vector is None:
        return None
    vector = np.asarray(vector, dtype=np.float64)
    norm = float(np.linalg.norm(vector))
    return vector / norm if norm > 1e-9 else None


def _chain_words(skeleton: Skeleton, role_joints: dict[str, int]) -> dict[int, str]:
    """Words for the joints strictly between two role points: the spine between hips and chest,
    a collarbone between chest and shoulder."""
    parents = [j.parent for j in skeleton.joints]
    out = {}
    for upper, lower in CHAINS:
        if upper not in role_joints or lower not in role_joints:
            continue
        between, j = [], parents[role_joints[lower]]
        while j >= 0 and j != role_joints[upper]:
            between.append(j)
            j = parents[j]
        between.reverse()  # from the upper point down
        if not between or j < 0:
            continue
        if (upper, lower) == ("hips", "chest"):
            names = SPINE_WORDS.get(len(between), tuple(f"spine {n + 1}" for n in range(len(between))))
        elif upper == "chest" and lower.endswith("_shoulder"):
            side = lower.split("_")[0]
            names = (
                (f"{side} collarbone",)
                if len(between) == 1
                else tuple(f"{side} collarbone {n + 1}" for n in range(len(between)))
            )
        else:
            continue
        out.update(zip(between, names))
    return out


def _words(role: str | None) -> tuple[str, str]:
    """(the joint's words, its segment's words) of a role."""
    if role is None:
        return "", ""
    side, _, point = role.partition("_")
    if not point:  # hips, chest, neck, head
        return role, SEGMENT_WORDS.get(role, role)
    return f"{side} {point}", f"{side} {SEGMENT_WORDS[point]}"


def body_of(skeleton: Skeleton, roles: RoleMap | None = None) -> Body:
    roles = _roles(skeleton) if roles is None else roles
    names = skeleton.joint_names
    role_joints = {role: names.index(joint) for role, joint in roles.joints.items() if joint in names}
    role_of = {j: role for role, j in role_joints.items()}
    parents = np.array([j.parent for j in skeleton.joints], dtype=np.int64)
    offsets = np.asarray(skeleton.offsets, dtype=np.float64)
    children = _children(parents)
    pelvis = role_joints.get("hips", 0)
    above_pelvis = {j for j in range(len(names)) if pelvis in _descendants(children, j)}
    chain = _chain_words(skeleton, role_joints)
    joints = []
    for j, name in enumerate(names):
        role = role_of.get(j)
        words, part = _words(role)
        words, part = words or chain.get(j, name), part or chain.get(j, name)
        segment = _segment(skeleton, j, _principal_child(j, role, children, role_joints), offsets)
        hinge = role is not None and role.partition("_")[2] in HINGE_POINTS and parents[j] >= 0
        if segment is None or j in above_pelvis:
            kind = "none"
        elif j == pelvis:
            kind, part = "pelvis", words
        else:
            kind = "bend" if hinge else "direction"
        joints.append(JointWords(j, name, words, part, kind, segment))
    heading = {r: role_joints[r] for r in HEADING_ROLES} if all(r in role_joints for r in HEADING_ROLES) else None
    return Body(tuple(joints), parents, offsets, pelvis, heading, roles.naming)

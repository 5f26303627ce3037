"""The twelve kick features of docs/method.md §10 (paper eqs. 10–12), per frame, from forward kinematics.

Written with the suit's names in the paper and docs/method.md, computed here on body roles
(:mod:`.roles`), so any producer's skeleton gives the same twelve angles: LeftThigh is the role
``left_hip`` (the point where the left thigh begins), LeftLeg ``left_knee``, LeftFoot
``left_ankle``, Hips ``hips`` and Chest ``chest``.

Body axes: x = right_hip − left_hip, y = hips − chest, z = x × y. Limb vectors:
ThighL = left_hip − left_knee, ShinL = left_ankle − left_knee, ThighR = right_hip − right_knee,
ShinR = right_ankle − right_knee. A1..A12 are the angles in degrees between ThighL, ThighR,
ShinL, ShinR (in that order) and x, y, z (in that order): A1 = ∠(ThighL, x), …, A12 = ∠(ShinR, z).

Every vector is a difference of two world positions and the axes are built from the body itself,
so the features do not change when the whole body is moved or turned: a rotation of the joint
that is the common ancestor of all eight points (Hips in the suit's skeleton) turns them
rigidly. Only the rotations of the joints strictly between that ancestor and the eight points
matter; :func:`feature_channels` lists them so averaging can be restricted to them.
"""

from __future__ import annotations

import numpy as np

from ..core.kinematics import forward_kinematics
from ..core.recording import Recording
from ..core.skeleton import ROTATION_SUFFIXES, Skeleton
from .roles import RoleMap, RoleOverrides, resolve_roles

# the paper's joints (docs/method.md §10) and the roles they are
PAPER_JOINT_ROLES = {
    "LeftThigh": "left_hip",
    "LeftLeg": "left_knee",
    "LeftFoot": "left_ankle",
    "RightThigh": "right_hip",
    "RightLeg": "right_knee",
    "RightFoot": "right_ankle",
    "Hips": "hips",
    "Chest": "chest",
}
PAPER_ROLES = tuple(PAPER_JOINT_ROLES.values())
PAPER_PURPOSE = "the paper's kick features"
LIMBS = ("ThighL", "ThighR", "ShinL", "ShinR")
AXES = ("x", "y", "z")
FEATURE_NAMES = tuple(f"A{i + 1}" for i in range(len(LIMBS) * len(AXES)))
FEATURE_LABELS = tuple(
    f"{name} = ∠({limb}, {axis})"
    for name, (limb, axis) in zip(FEATURE_NAMES, ((limb, a) for limb in LIMBS for a in AXES))
)
FEATURE_COUNT = len(FEATURE_NAMES)


def vector_angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle in degrees between the vectors a and b (…, 3), in [0, 180].

    atan2(|a × b|, a · b) stays accurate near 0° and 180°, where arccos of the cosine loses
    half its digits.
    """
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    dot = np.einsum("...i,...i->...", a, b)
    return np.degrees(np.arctan2(cross, dot))


def angles_from_points(p: dict[str, np.ndarray]) -> np.ndarray:
    """(F, 12) from world positions (F, 3) of the eight paper roles, keyed by role."""
    x = p["right_hip"] - p["left_hip"]
    y = p["hips"] - p["chest"]
    z = np.cross(x, y)
    limbs = (
        p["left_hip"] - p["left_knee"],  # ThighL
        p["right_hip"] - p["right_knee"],  # ThighR
        p["left_ankle"] - p["left_knee"],  # ShinL
        p["right_ankle"] - p["right_knee"],  # ShinR
    )
    return np.stack([vector_angles(limb, axis) for limb in limbs for axis in (x, y, z)], axis=-1)


def features_from_positions(positions: dict[str, np.ndarray]) -> np.ndarray:
    """(F, 12) from world positions keyed by the paper's joint names (LeftThigh, …, Chest)."""
    return angles_from_points({PAPER_JOINT_ROLES[name]: value for name, value in positions.items()})


def role_points(recording: Recording, roles: RoleMap, wanted=None) -> dict[str, np.ndarray]:
    """World positions (F, 3) of the roles (all resolved ones by default), by forward kinematics."""
    wanted = [r for r in (wanted or roles.joints) if r in roles.joints]
    pose = forward_kinematics(recording.skeleton, recording.motion)
    index = {name: i for i, name in enumerate(pose.names[: pose.joint_count])}
    return {role: pose.positions[:, index[roles.joints[role]]] for role in wanted}


def kick_features(recording: Recording, roles: RoleMap | RoleOverrides | None = None) -> np.ndarray:
    """The twelve angles A1..A12 per frame of a recording or template, (frames, 12), degrees.

    ``roles``: the skeleton's roles, or a user's overrides to resolve them with (default: the
    built-in namings).
    """
    if not isinstance(roles, RoleMap):
        roles = resolve_roles(recording.skeleton, roles, recording.source)
    roles.require(PAPER_ROLES, PAPER_PURPOSE, recording.source)
    return angles_from_points(role_points(recording, roles, PAPER_ROLES))


def driving_channels(skeleton: Skeleton, joints, *, rigid_invariant: bool) -> list[str]:
    """The rotation channels that can move the points of ``joints``, in skeleton order.

    A point's position depends on the rotations of its strict ancestors. When the features do
    not change under a rigid motion of the body (``rigid_invariant``), the rotation of the lowest
    common ancestor of all the points turns them all rigidly about it, so it and the joints
    above it are left out.
    """
    lineages = []  # each point's joint and all its ancestors
    for name in joints:
        lineage, i = set(), skeleton.joint_index(name)
        while i >= 0:
            lineage.add(i)
            i = skeleton.joints[i].parent
        lineages.append(lineage)
    needed = set().union(*(lineage - {skeleton.joint_index(n)} for lineage, n in zip(lineages, joints)))
    if rigid_invariant:
        needed -= set.intersection(*lineages)  # the lowest common ancestor and those above it
    return [
        f"{skeleton.joints[i].name}.{c}"
        for i in sorted(needed)
        for c in skeleton.joints[i].channels
        if c in ROTATION_SUFFIXES
    ]


def feature_channels(skeleton: Skeleton, roles: RoleMap | None = None) -> list[str]:
    """The rotation channels that can change the twelve angles, in skeleton order."""
    roles = roles if roles is not None else resolve_roles(skeleton)
    roles.require(PAPER_ROLES, PAPER_PURPOSE)
    return driving_channels(skeleton, roles.key(PAPER_ROLES), rigid_invariant=True)

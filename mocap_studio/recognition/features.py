"""The twelve kick features of SPEC §10 (paper eqs. 10–12), per frame, from forward kinematics.

Body axes: x = RightThigh − LeftThigh, y = Hips − Chest, z = x × y. Limb vectors:
ThighL = LeftThigh − LeftLeg, ShinL = LeftFoot − LeftLeg, ThighR = RightThigh − RightLeg,
ShinR = RightFoot − RightLeg. A1..A12 are the angles in degrees between ThighL, ThighR, ShinL,
ShinR (in that order) and x, y, z (in that order): A1 = ∠(ThighL, x), A2 = ∠(ThighL, y), …,
A12 = ∠(ShinR, z).

Every vector is a difference of two world positions and the axes are built from the body itself,
so the features do not change when the whole body is moved or turned: a rotation of the joint
that is the common ancestor of all eight points (Hips in the suit's skeleton) turns them
rigidly. Only the rotations of the joints strictly between that ancestor and the eight points
matter; :func:`feature_channels` lists them so averaging can be restricted to them.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import MocapInputError
from ..core.kinematics import forward_kinematics
from ..core.recording import Recording
from ..core.skeleton import ROTATION_SUFFIXES, Skeleton

FEATURE_JOINTS = ("LeftThigh", "LeftLeg", "LeftFoot", "RightThigh", "RightLeg", "RightFoot", "Hips", "Chest")
LIMBS = ("ThighL", "ThighR", "ShinL", "ShinR")
AXES = ("x", "y", "z")
FEATURE_NAMES = tuple(f"A{i + 1}" for i in range(len(LIMBS) * len(AXES)))
FEATURE_LABELS = tuple(
    f"{name} = ∠({limb}, {axis})"
    for name, (limb, axis) in zip(FEATURE_NAMES, ((l, a) for l in LIMBS for a in AXES))
)
FEATURE_COUNT = len(FEATURE_NAMES)


def missing_feature_joints(skeleton: Skeleton) -> list[str]:
    names = set(skeleton.joint_names)
    return [j for j in FEATURE_JOINTS if j not in names]


def require_feature_joints(skeleton: Skeleton, source=None) -> None:
    missing = missing_feature_joints(skeleton)
    if missing:
        raise MocapInputError(
            f"the kick features need the joints {', '.join(FEATURE_JOINTS)}; missing here: {', '.join(missing)}",
            source,
        )


def vector_angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle in degrees between the vectors a and b (…, 3), in [0, 180].

    atan2(|a × b|, a · b) stays accurate near 0° and 180°, where arccos of the cosine loses
    half its digits.
    """
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    dot = np.einsum("...i,...i->...", a, b)
    return np.degrees(np.arctan2(cross, dot))


def features_from_positions(positions: dict[str, np.ndarray]) -> np.ndarray:
    """(F, 12) from world positions (F, 3) of the eight feature joints, keyed by joint name."""
    p = positions
    x = p["RightThigh"] - p["LeftThigh"]
    y = p["Hips"] - p["Chest"]
    z = np.cross(x, y)
    limbs = (
        p["LeftThigh"] - p["LeftLeg"],  # ThighL
        p["RightThigh"] - p["RightLeg"],  # ThighR
        p["LeftFoot"] - p["LeftLeg"],  # ShinL
        p["RightFoot"] - p["RightLeg"],  # ShinR
    )
    return np.stack([vector_angles(limb, axis) for limb in limbs for axis in (x, y, z)], axis=-1)


def kick_features(recording: Recording) -> np.ndarray:
    """The twelve angles A1..A12 per frame of a recording or template, (frames, 12), degrees."""
    skeleton = recording.skeleton
    require_feature_joints(skeleton, recording.source)
    pose = forward_kinematics(skeleton, recording.motion)
    index = {name: i for i, name in enumerate(pose.names)}
    positions = {name: pose.positions[:, index[name]] for name in FEATURE_JOINTS}
    return features_from_positions(positions)


def feature_channels(skeleton: Skeleton) -> list[str]:
    """The rotation channels that can change the features, in skeleton order.

    A point's position depends on the rotations of its strict ancestors. The rotation of the
    lowest common ancestor of all eight points turns them all rigidly about it, which leaves
    every angle unchanged, so it and the joints above it are left out.
    """
    require_feature_joints(skeleton)
    lineages = []  # each point's joint and all its ancestors
    for name in FEATURE_JOINTS:
        lineage, i = set(), skeleton.joint_index(name)
        while i >= 0:
            lineage.add(i)
            i = skeleton.joints[i].parent
        lineages.append(lineage)
    common_ancestors = set.intersection(*lineages)  # the lowest common ancestor and those above it
    strict_ancestors = set().union(*(lineage - {skeleton.joint_index(n)} for lineage, n in zip(lineages, FEATURE_JOINTS)))
    needed = strict_ancestors - common_ancestors
    return [
        f"{skeleton.joints[i].name}.{c}"
        for i in sorted(needed)
        for c in skeleton.joints[i].channels
        if c in ROTATION_SUFFIXES
    ]

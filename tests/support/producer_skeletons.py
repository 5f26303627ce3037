"""One posed body written the way six producers write skeletons, for tests of body roles.

``POINTS`` is a body in a kicking-and-punching pose (Y up, facing +Z, the athlete's left at +X).
Each producer's hierarchy places its joints on those points (plus joints of its own: collar
bones, CMU's LHipJoint, Bandai Namco's still ``joint_Root``, extra spine joints), so forward
kinematics of any of them must give the same role points, and any feature must come out the same.
Bandai Namco's rest pose lies along +X and its ``Hips`` rotation (Rz 90°) stands it up, and its
joints carry six channels whose positions repeat the offsets, as in the real files.
"""

from __future__ import annotations

import numpy as np

from mocap_studio.core.kinematics import axis_rotation
from mocap_studio.core.recording import Recording
from mocap_studio.core.skeleton import Joint, Skeleton

POINTS = {
    "hips": (0.0, 95.0, 0.0),
    "chest": (0.0, 128.0, 2.0),
    "neck": (0.0, 145.0, 2.0),
    "head": (0.0, 156.0, 3.0),
    "left_hip": (9.0, 90.0, 0.0),
    "left_knee": (10.0, 95.0, 35.0),
    "left_ankle": (10.0, 70.0, 50.0),
    "right_hip": (-9.0, 90.0, 0.0),
    "right_knee": (-9.0, 50.0, 2.0),
    "right_ankle": (-9.0, 8.0, 0.0),
    "left_shoulder": (17.0, 142.0, 0.0),
    "left_elbow": (22.0, 118.0, 10.0),
    "left_wrist": (20.0, 110.0, 35.0),
    "right_shoulder": (-17.0, 142.0, 0.0),
    "right_elbow": (-35.0, 150.0, 0.0),
    "right_wrist": (-40.0, 170.0, 5.0),
    # points only some producers have a joint at
    "spine_low": (0.0, 105.0, 0.5),
    "spine_mid": (0.0, 116.0, 1.0),
    "neck_mid": (0.0, 150.0, 2.5),
    "left_collar": (3.0, 142.0, 2.0),
    "right_collar": (-3.0, 142.0, 2.0),
    "left_toe": (10.0, 66.0, 62.0),
    "right_toe": (-9.0, 2.0, 12.0),
    "origin": (0.0, 0.0, 0.0),
}


def _limbs(hip, knee, ankle, shoulder, elbow, wrist, side, parents):
    """(joint, parent, point) rows for the two legs and arms, names from format strings."""
    rows = []
    for s, S in (("left", "Left"), ("right", "Right")):
        names = {
            k: v.format(S=S, s=S[0], side=side[s])
            for k, v in (
                ("hip", hip),
                ("knee", knee),
                ("ankle", ankle),
                ("shoulder", shoulder),
                ("elbow", elbow),
                ("wrist", wrist),
            )
        }
        rows += [
            (names["hip"], parents["hip"].format(S=S, s=S[0]), f"{s}_hip"),
            (names["knee"], names["hip"], f"{s}_knee"),
            (names["ankle"], names["knee"], f"{s}_ankle"),
        ]
        rows += [
            (names["shoulder"], parents["shoulder"].format(S=S, side=side[s]), f"{s}_shoulder"),
            (names["elbow"], names["shoulder"], f"{s}_elbow"),
            (names["wrist"], names["elbow"], f"{s}_wrist"),
        ]
    return rows


SIDE = {"left": "L", "right": "R"}
PRODUCERS = {
    "shadow": [
        ("Hips", None, "hips"),
        ("SpineLow", "Hips", "spine_low"),
        ("SpineMid", "SpineLow", "spine_mid"),
        ("Chest", "SpineMid", "chest"),
        ("Neck", "Chest", "neck"),
        ("Head", "Neck", "head"),
        ("LeftShoulder", "Chest", "left_collar"),
        ("RightShoulder", "Chest", "right_collar"),
    ]
    + _limbs(
        "{S}Thigh",
        "{S}Leg",
        "{S}Foot",
        "{S}Arm",
        "{S}Forearm",
        "{S}Hand",
        SIDE,
        {"hip": "Hips", "shoulder": "{S}Shoulder"},
    ),
    "bandai-namco": [
        ("joint_Root", None, "origin"),
        ("Hips", "joint_Root", "hips"),
        ("Spine", "Hips", "spine_mid"),
        ("Chest", "Spine", "chest"),
        ("Neck", "Chest", "neck"),
        ("Head", "Neck", "head"),
        ("Shoulder_L", "Chest", "left_collar"),
        ("Shoulder_R", "Chest", "right_collar"),
    ]
    + _limbs(
        "UpperLeg_{side}",
        "LowerLeg_{side}",
        "Foot_{side}",
        "UpperArm_{side}",
        "LowerArm_{side}",
        "Hand_{side}",
        SIDE,
        {"hip": "Hips", "shoulder": "Shoulder_{side}"},
    )
    + [("Toes_L", "Foot_L", "left_toe"), ("Toes_R", "Foot_R", "right_toe")],
    "mixamo": [
        ("mixamorig:Hips", None, "hips"),
        ("mixamorig:Spine", "mixamorig:Hips", "spine_low"),
        ("mixamorig:Spine1", "mixamorig:Spine", "spine_mid"),
        ("mixamorig:Spine2", "mixamorig:Spine1", "chest"),
        ("mixamorig:Neck", "mixamorig:Spine2", "neck"),
        ("mixamorig:Head", "mixamorig:Neck", "head"),
        ("mixamorig:LeftShoulder", "mixamorig:Spine2", "left_collar"),
        ("mixamorig:RightShoulder", "mixamorig:Spine2", "right_collar"),
    ]
    + _limbs(
        "mixamorig:{S}UpLeg",
        "mixamorig:{S}Leg",
        "mixamorig:{S}Foot",
        "mixamorig:{S}Arm",
        "mixamorig:{S}ForeArm",
        "mixamorig:{S}Hand",
        SIDE,
        {"hip": "mixamorig:Hips", "shoulder": "mixamorig:{S}Shoulder"},
    ),
    "cmu": [
        ("Hips", None, "hips"),
        ("LHipJoint", "Hips", "hips"),
        ("RHipJoint", "Hips", "hips"),
        ("LowerBack", "Hips", "spine_low"),
        ("Spine", "LowerBack", "spine_mid"),
        ("Spine1", "Spine", "chest"),
        ("Neck", "Spine1", "neck"),
        ("Neck1", "Neck", "neck_mid"),
        ("Head", "Neck1", "head"),
        ("LeftShoulder", "Spine1", "left_collar"),
        ("RightShoulder", "Spine1", "right_collar"),
    ]
    + _limbs(
        "{S}UpLeg",
        "{S}Leg",
        "{S}Foot",
        "{S}Arm",
        "{S}ForeArm",
        "{S}Hand",
        SIDE,
        {"hip": "{s}HipJoint", "shoulder": "{S}Shoulder"},
    ),
    "xsens-mvn": [
        ("Pelvis", None, "hips"),
        ("L5", "Pelvis", "spine_low"),
        ("L3", "L5", "spine_mid"),
        ("T8", "L3", "chest"),
        ("Neck", "T8", "neck"),
        ("Head", "Neck", "head"),
        ("LeftShoulder", "T8", "left_collar"),
        ("RightShoulder", "T8", "right_collar"),
    ]
    + _limbs(
        "{S}UpperLeg",
        "{S}LowerLeg",
        "{S}Foot",
        "{S}UpperArm",
        "{S}ForeArm",
        "{S}Hand",
        SIDE,
        {"hip": "Pelvis", "shoulder": "{S}Shoulder"},
    ),
    "xsens-like": [
        ("Hips", None, "hips"),
        ("Spine", "Hips", "spine_mid"),
        ("Chest", "Spine", "chest"),
        ("Neck", "Chest", "neck"),
        ("Head", "Neck", "head"),
    ]
    + _limbs(
        "{S}Hip",
        "{S}Knee",
        "{S}Ankle",
        "{S}Shoulder",
        "{S}Elbow",
        "{S}Wrist",
        SIDE,
        {"hip": "Hips", "shoulder": "Chest"},
    ),
}
EXPECTED_NAMING = {"cmu": "mixamo-cmu", "mixamo": "mixamo-cmu", "xsens-like": "joint-named"}
ROT = ("Rz", "Ry", "Rx")
BANDAI_CHANNELS = ("Dx", "Dy", "Dz", "Rz", "Rx", "Ry")


def producer_recording(producer: str, frames: int = 1, yaw_degrees=None) -> tuple[Recording, dict[str, str]]:
    """The posed body on ``producer``'s skeleton, and role -> joint as the producer means it.

    ``yaw_degrees`` (per frame) turns the whole body about the vertical through the origin.
    """
    rows = depth_first(PRODUCERS[producer])
    names = [name for name, _, _ in rows]
    point = {name: np.asarray(POINTS[key]) for name, _, key in rows}
    bandai = producer == "bandai-namco"
    stand_up = axis_rotation("Z", 90.0) if bandai else np.eye(3)  # Bandai's rest pose lies along +X
    joints = []
    for name, parent, _ in rows:
        if parent is None:
            offset = np.zeros(3)
        else:
            below_hips = bandai and name not in ("joint_Root", "Hips")
            offset = point[name] - point[parent]
            offset = stand_up.T @ offset if below_hips else offset
        channels = BANDAI_CHANNELS if bandai else (("Dx", "Dy", "Dz") + ROT if parent is None else ROT)
        joints.append(Joint(name, -1 if parent is None else names.index(parent), tuple(offset), channels))
    skeleton = Skeleton(tuple(joints))
    motion = np.zeros((frames, skeleton.channel_count))
    yaw = np.zeros(frames) if yaw_degrees is None else np.asarray(yaw_degrees, dtype=float)
    for j, joint in enumerate(joints):
        start = skeleton.joint_channel_slices()[j].start
        if bandai:
            motion[:, start : start + 3] = joint.offset  # position channels repeat the offset
        if j == 0:
            motion[:, start : start + 3] = point[rows[0][0]]
    mover = "Hips" if bandai else names[0]
    _set_orientation(skeleton, motion, mover, yaw, stand_up)
    roles = {key: name for name, _, key in rows if key in ROLE_KEYS and not (producer == "cmu" and "HipJoint" in name)}
    return Recording(skeleton, 1 / 30, motion), roles


def depth_first(rows):
    """Rows in the order a BVH file lists its joints (each joint's subtree before its sibling's):
    the order of a skeleton read from a file, which writing one back assumes."""
    out = []

    def visit(parent):
        for row in rows:
            if row[1] == parent:
                out.append(row)
                visit(row[0])

    visit(None)
    return out


ROLE_KEYS = {"hips", "chest", "neck", "head"} | {
    f"{s}_{p}" for s in ("left", "right") for p in ("hip", "knee", "ankle", "shoulder", "elbow", "wrist")
}


def _set_orientation(skeleton: Skeleton, motion: np.ndarray, mover: str, yaw: np.ndarray, stand_up: np.ndarray) -> None:
    """Rotation channels of the mover: Ry(yaw)·stand_up, in its channel order (Euler by scipy)."""
    from scipy.spatial.transform import Rotation

    i = skeleton.joint_index(mover)
    joint = skeleton.joints[i]
    start = skeleton.joint_channel_slices()[i].start
    matrices = np.stack([axis_rotation("Y", y) @ stand_up for y in yaw])
    angles = Rotation.from_matrix(matrices).as_euler(joint.rotation_order, degrees=True)
    columns = [start + k for k, c in enumerate(joint.channels) if c.startswith("R")]
    motion[:, columns] = angles
    if yaw.any():  # the root position turns with the body
        position_columns = [start + k for k, c in enumerate(joint.channels) if c.startswith("D")]
        rotations = np.stack([axis_rotation("Y", y) for y in yaw])
        motion[:, position_columns] = np.einsum("fij,fj->fi", rotations, motion[:, position_columns])

"""Small labelled datasets written to disk for classifier tests.

- ``legs_set``: three leg techniques on the suit's lower body (the paper's features see them);
- ``body_set``: a kick, a punch and a block on the whole posed body of ``producer_skeletons``
  (only whole-body features tell the punch from the block);
- ``bandai_like``: a recording rewritten with Bandai Namco's names, a still ``joint_Root`` above
  and six channels per joint (positions repeating the offsets): the same motion, another skeleton.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from mocap_studio.core.bvh import write_bvh
from mocap_studio.core.recording import Recording
from mocap_studio.core.skeleton import Joint, Skeleton
from support.producer_skeletons import producer_recording

LEG_MOVES = {
    "front_kick": ("LeftThigh.Rx", -80.0),
    "side_kick": ("LeftThigh.Ry", 70.0),
    "knee_bend": ("RightLeg.Rx", 90.0),
}
BODY_MOVES = {
    "kick": ("LeftThigh.Rx", -60.0),
    "punch": ("RightArm.Rx", -70.0),
    "block": ("RightArm.Rz", 70.0),
}
BANDAI_NAMES = {
    "LeftThigh": "UpperLeg_L",
    "LeftLeg": "LowerLeg_L",
    "LeftFoot": "Foot_L",
    "RightThigh": "UpperLeg_R",
    "RightLeg": "LowerLeg_R",
    "RightFoot": "Foot_R",
    "SpineLow": "Spine",
    "SpineMid": "Spine1",
    "LeftShoulder": "Shoulder_L",
    "LeftArm": "UpperArm_L",
    "LeftForearm": "LowerArm_L",
    "LeftHand": "Hand_L",
    "RightShoulder": "Shoulder_R",
    "RightArm": "UpperArm_R",
    "RightForearm": "LowerArm_R",
    "RightHand": "Hand_R",
}


def _write_moves(
    root, moves, base: Recording, seed: int, repetitions: int, scale: float, set_name: str = "", still=()
) -> None:
    rng = np.random.default_rng(seed)
    skeleton = base.skeleton
    for label, (channel, amplitude) in moves.items():
        for k in range(repetitions):
            frames = int(rng.integers(50, 70))
            u = np.linspace(0, 1, frames)
            motion = np.repeat(base.motion[:1], frames, axis=0) + rng.normal(
                0, 0.5, size=(frames, skeleton.channel_count)
            )
            for channel_name in still:  # no sensor noise on these
                motion[:, skeleton.channel_index(channel_name)] = base.motion[0, skeleton.channel_index(channel_name)]
            curve = np.sin(np.pi * u ** rng.uniform(0.8, 1.25)) ** 2
            motion[:, skeleton.channel_index(channel)] += scale * amplitude * curve
            folder = root / set_name / label if set_name else root / label
            write_bvh(Recording(skeleton, base.frame_time, motion), folder / f"sample{k}.bvh")


def legs_set(root, seed, repetitions=4, scale=1.0, set_name=""):
    skeleton = legs_skeleton()
    rest = np.zeros((1, skeleton.channel_count))
    rest[:, skeleton.channel_index("Hips.Rx")] = -90.0
    _write_moves(
        root, LEG_MOVES, Recording(skeleton, 0.01, rest), seed, repetitions, scale, set_name, still=["Hips.Rx"]
    )
    return root


def body_set(root, seed, repetitions=4, scale=1.0, set_name=""):
    base, _ = producer_recording("shadow")
    _write_moves(root, BODY_MOVES, base, seed, repetitions, scale, set_name)
    return root


def bandai_like(recording: Recording) -> Recording:
    """The same motion on a skeleton named as Bandai Namco's, below a still joint_Root."""
    old = recording.skeleton
    joints = [Joint("joint_Root", -1, (0.0, 0.0, 0.0), ("Dx", "Dy", "Dz", "Rz", "Ry", "Rx"))]
    columns = [np.zeros(recording.frames)] * 6
    slices = old.joint_channel_slices()
    for i, joint in enumerate(old.joints):
        rotations = tuple(c for c in joint.channels if c.startswith("R"))
        joints.append(
            replace(
                joint,
                name=BANDAI_NAMES.get(joint.name, joint.name),
                parent=joint.parent + 1,
                channels=("Dx", "Dy", "Dz") + rotations,
            )
        )
        position = [
            recording.motion[:, slices[i].start + joint.channels.index(d)]
            if d in joint.channels
            else np.full(recording.frames, joint.offset["xyz".index(d[1])])
            for d in ("Dx", "Dy", "Dz")
        ]
        columns += position + [recording.motion[:, slices[i].start + joint.channels.index(r)] for r in rotations]
    return Recording(Skeleton(tuple(joints)), recording.frame_time, np.column_stack(columns), recording.source)


def write_bandai_like(source_root, out_root):
    from mocap_studio.core.bvh import read_bvh

    for path in sorted(source_root.rglob("*.bvh")):
        target = out_root / path.relative_to(source_root)
        write_bvh(bandai_like(read_bvh(path)), target)
    return out_root


ROT = ("Rz", "Ry", "Rx")


def legs_skeleton(with_arm: bool = True) -> Skeleton:
    """The suit's lower body (and one arm, which must not matter), offsets in round numbers."""
    joints = [
        Joint("Hips", -1, (0.0, 0.0, 0.0), ("Dx", "Dy", "Dz") + ROT),
        Joint("LeftThigh", 0, (10.0, 0.0, 0.0), ROT),
        Joint("LeftLeg", 1, (0.0, 0.0, -40.0), ROT),
        Joint("LeftFoot", 2, (0.0, 0.0, -40.0), ROT),
        Joint("RightThigh", 0, (-10.0, 0.0, 0.0), ROT),
        Joint("RightLeg", 4, (0.0, 0.0, -40.0), ROT),
        Joint("RightFoot", 5, (0.0, 0.0, -40.0), ROT, end_sites=((0.0, 5.0, 0.0),)),
        Joint("SpineLow", 0, (0.0, 0.0, 5.0), ROT),
        Joint("SpineMid", 7, (0.0, 0.0, 10.0), ROT),
        Joint("Chest", 8, (0.0, 0.0, 15.0), ROT),
    ]
    if with_arm:
        joints.append(Joint("LeftArm", 9, (8.0, 0.0, 5.0), ROT))
    return Skeleton(tuple(joints))


def synthetic_set(root, seed, repetitions=4, scale=1.0):
    """Three leg techniques (the GUI tests use them too)."""
    return legs_set(root, seed, repetitions, scale)


def kick(frames: int = 120) -> Recording:
    """A smooth left front kick with the body standing up (Hips.Rx = −90, as the suit)."""
    skeleton = legs_skeleton()
    u = np.linspace(0, 1, frames)
    bump = np.sin(np.pi * u) ** 2
    motion = np.zeros((frames, skeleton.channel_count))
    motion[:, skeleton.channel_index("Hips.Rx")] = -90.0
    motion[:, skeleton.channel_index("LeftThigh.Rx")] = -80.0 * bump
    motion[:, skeleton.channel_index("LeftLeg.Rx")] = 90.0 * np.sin(2 * np.pi * u) ** 2
    motion[:, skeleton.channel_index("SpineMid.Rx")] = 10.0 * bump
    motion[:, skeleton.channel_index("LeftArm.Rz")] = 30.0 * u
    return Recording(skeleton, 0.01, motion, source=None)

"""Kick features (docs/method.md §10) against angles computed by hand on constructed poses."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.recording import Recording
from mocap_studio.core.skeleton import Joint, Skeleton
from mocap_studio.recognition.feature_sets import BASES
from mocap_studio.recognition.features import (
    FEATURE_COUNT,
    FEATURE_NAMES,
    feature_channels,
    kick_features,
    role_points,
    vector_angles,
)
from mocap_studio.recognition.reduction import reduce_recording
from mocap_studio.recognition.roles import resolve_roles
from support.recognition_sets import legs_skeleton

ROT = ("Rz", "Ry", "Rx")


def pose(skeleton: Skeleton, frames: int = 1, **channels: float) -> Recording:
    """A recording whose every frame has the given channel values (e.g. LeftThigh_Rx=90)."""
    motion = np.zeros((frames, skeleton.channel_count))
    for key, value in channels.items():
        motion[:, skeleton.channel_index(key.replace("_", "."))] = value
    return Recording(skeleton, 0.01, motion)


def test_rest_pose_by_hand():
    # x = RightThigh − LeftThigh = (−20, 0, 0); y = Hips − Chest = (0, 0, −30);
    # z = x × y = (0, −600, 0). Legs hang straight: the thigh vectors (hip − knee) are
    # (0, 0, 40), the shin vectors (foot − knee) are (0, 0, −40).
    angles = kick_features(pose(legs_skeleton()))[0]
    thigh = [90.0, 180.0, 90.0]  # (0,0,40) against x, y (pointing down) and z
    shin = [90.0, 0.0, 90.0]  # (0,0,−40) points along y
    np.testing.assert_allclose(angles, thigh + thigh + shin + shin, atol=1e-9)


def test_left_hip_flexed_90_degrees_by_hand():
    # LeftThigh Rx = 90 turns its child offset (0,0,−40) into (0, 40, 0). ThighL = hip − knee
    # = (0, −40, 0): ⟂ x, ⟂ y, along z = (0, −600, 0). The shin turns with the thigh:
    # foot − knee = (0, 40, 0), against z.
    angles = kick_features(pose(legs_skeleton(), LeftThigh_Rx=90.0))[0]
    np.testing.assert_allclose(angles[0:3], [90.0, 90.0, 0.0], atol=1e-9)  # A1..A3: ThighL
    np.testing.assert_allclose(angles[6:9], [90.0, 90.0, 180.0], atol=1e-9)  # A7..A9: ShinL
    np.testing.assert_allclose(angles[3:6], [90.0, 180.0, 90.0], atol=1e-9)  # right thigh untouched
    np.testing.assert_allclose(angles[9:12], [90.0, 0.0, 90.0], atol=1e-9)


def test_right_knee_bent_by_hand():
    # RightLeg Rx = −60: the foot offset (0,0,−40) becomes (0, −40 sin 60°, −40 cos 60°).
    # ShinR = (0, −34.64, −20): with y = (0,0,−30) → 60°; with z = (0,−600,0) → 30°; with x → 90°.
    angles = kick_features(pose(legs_skeleton(), RightLeg_Rx=-60.0))[0]
    np.testing.assert_allclose(angles[9:12], [90.0, 60.0, 30.0], atol=1e-9)


def test_order_of_the_twelve_angles_against_an_independent_formula():
    """Random pose; every Ai recomputed from FK positions with arccos of the cosine."""
    from mocap_studio.core.kinematics import forward_kinematics

    skeleton = legs_skeleton()
    rng = np.random.default_rng(3)
    motion = rng.uniform(-60, 60, size=(5, skeleton.channel_count))
    rec = Recording(skeleton, 0.01, motion)
    p = forward_kinematics(skeleton, motion)
    at = {name: p.positions[:, i] for i, name in enumerate(p.names)}
    x = at["RightThigh"] - at["LeftThigh"]
    y = at["Hips"] - at["Chest"]
    z = np.cross(x, y)
    limbs = {
        "ThighL": at["LeftThigh"] - at["LeftLeg"],
        "ThighR": at["RightThigh"] - at["RightLeg"],
        "ShinL": at["LeftFoot"] - at["LeftLeg"],
        "ShinR": at["RightFoot"] - at["RightLeg"],
    }

    def angle(a, b):
        cos = np.sum(a * b, axis=1) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)
        return np.degrees(np.arccos(np.clip(cos, -1, 1)))

    expected = np.stack(
        [angle(limbs[l], axis) for l in ("ThighL", "ThighR", "ShinL", "ShinR") for axis in (x, y, z)], 1
    )
    np.testing.assert_allclose(kick_features(rec), expected, atol=1e-6)
    assert FEATURE_NAMES[0] == "A1" and FEATURE_NAMES[-1] == "A12" and FEATURE_COUNT == 12


@settings(max_examples=25, deadline=None)
@given(
    hips=st.tuples(*[st.floats(-180, 180)] * 3),
    shift=st.tuples(*[st.floats(-500, 500)] * 3),
    arm=st.floats(-180, 180),
)
def test_whole_body_moves_and_arms_leave_the_features_alone(hips, shift, arm):
    skeleton = legs_skeleton()
    base = pose(skeleton, LeftThigh_Rx=40.0, LeftLeg_Rx=-70.0, RightThigh_Rz=15.0, SpineMid_Rx=20.0)
    moved = base.motion.copy()
    for value, name in zip(hips, ("Hips.Rz", "Hips.Ry", "Hips.Rx")):
        moved[:, skeleton.channel_index(name)] = value
    for value, name in zip(shift, ("Hips.Dx", "Hips.Dy", "Hips.Dz")):
        moved[:, skeleton.channel_index(name)] = value
    moved[:, skeleton.channel_index("LeftArm.Rx")] = arm
    np.testing.assert_allclose(kick_features(base.with_motion(moved)), kick_features(base), atol=1e-7)


def test_feature_channels_are_the_legs_and_spine_only():
    names = feature_channels(legs_skeleton())
    joints = sorted({n.split(".")[0] for n in names})
    assert joints == ["LeftLeg", "LeftThigh", "RightLeg", "RightThigh", "SpineLow", "SpineMid"]
    assert len(names) == 18


def reduce_to_features(recording: Recording, base: str = "angles") -> Recording:
    spec = BASES[base]
    joints = resolve_roles(recording.skeleton).key(spec.roles)
    return reduce_recording(recording, joints, rigid_invariant=spec.rigid_invariant)


def test_reduced_recording_gives_the_same_features():
    skeleton = legs_skeleton()
    rng = np.random.default_rng(0)
    rec = Recording(skeleton, 0.01, rng.uniform(-90, 90, size=(7, skeleton.channel_count)))
    reduced = reduce_to_features(rec)
    assert len(reduced.skeleton.rotation_channel_names) == 18
    assert reduced.skeleton.joint_names == [n for n in skeleton.joint_names if n != "LeftArm"]
    np.testing.assert_allclose(kick_features(reduced), kick_features(rec), atol=1e-9)


def test_reduced_whole_body_keeps_the_root_rotation_and_gives_the_same_features(demo_dataset):
    from mocap_studio.core.bvh import read_bvh

    rec = read_bvh(next((demo_dataset / "punches").rglob("*.bvh")))
    reduced = reduce_to_features(rec, "body")
    roles, reduced_roles = resolve_roles(rec.skeleton), resolve_roles(reduced.skeleton)
    assert "Hips.Rx" in reduced.skeleton.channel_names  # the heading frame sees the pelvis's tilt
    assert "LeftHand" in reduced.skeleton.joint_names and not any(
        c.startswith("LeftHand.R") for c in reduced.skeleton.channel_names
    )
    full = BASES["body"].compute(role_points(rec, roles), rec.frame_time)
    np.testing.assert_allclose(
        BASES["body"].compute(role_points(reduced, reduced_roles), rec.frame_time), full, atol=1e-9
    )


def test_features_on_a_real_recording_are_angles(real_session1):
    from mocap_studio.core.bvh import read_bvh

    rec = read_bvh(real_session1 / "mae_geri_left" / "sample0.bvh")
    angles = kick_features(rec)
    assert angles.shape == (rec.frames, 12)
    assert np.all((angles >= 0) & (angles <= 180))
    # the kicking (left) thigh sweeps far more than the standing one
    assert np.ptp(angles[:, 1]) > 2 * np.ptp(angles[:, 4])


def test_missing_joint_is_a_clear_error():
    skeleton = Skeleton((Joint("Hips", -1, (0.0, 0.0, 0.0), ROT), Joint("Chest", 0, (0.0, 0.0, 10.0), ROT)))
    with pytest.raises(MocapInputError, match="lacks left_hip, left_knee, left_ankle"):
        kick_features(Recording(skeleton, 0.01, np.zeros((3, 6))))


def test_vector_angles_is_exact_near_parallel():
    a = np.array([[1.0, 0.0, 0.0]])
    b = np.array([[1.0, 1e-9, 0.0]])
    assert vector_angles(a, b)[0] == pytest.approx(np.degrees(1e-9), rel=1e-6)
    assert vector_angles(a, -a)[0] == pytest.approx(180.0)

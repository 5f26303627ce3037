"""Forward kinematics against hand-computed poses, and bone lengths on real frames."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.bvh import parse_bvh, read_bvh
from mocap_studio.core.kinematics import axis_rotation, forward_kinematics

# Root at the origin with an arm along +x (elbow at 10, hand End Site 5 further on).
ARM = """HIERARCHY
ROOT Root
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Arm
  {
    OFFSET 10 0 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 5 0 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.01
0 0 0 0 0 0 0 0 0
"""


def pose_of(root=(0, 0, 0), root_rot=(0, 0, 0), arm_rot=(0, 0, 0)):
    rec = parse_bvh(ARM)
    motion = np.array([[*root, *root_rot, *arm_rot]], dtype=float)  # rotations in Z Y X order
    return forward_kinematics(rec.skeleton, motion)


def test_rest_pose():
    pose = pose_of()
    np.testing.assert_allclose(pose.positions[0], [[0, 0, 0], [10, 0, 0], [15, 0, 0]], atol=1e-12)
    assert pose.names == ("Root", "Arm", "Arm.End")
    assert pose.bones.tolist() == [[0, 1], [1, 2]]


@pytest.mark.parametrize(
    "arm_rot, hand",
    [
        ((90, 0, 0), [10, 5, 0]),  # Z: x axis turns to +y
        ((0, 90, 0), [10, 0, -5]),  # Y: x axis turns to −z
        ((0, 0, 90), [15, 0, 0]),  # X: x axis stays
    ],
)
def test_one_joint_rotated_90_degrees_about_each_axis(arm_rot, hand):
    pose = pose_of(arm_rot=arm_rot)
    np.testing.assert_allclose(pose.positions[0, 1], [10, 0, 0], atol=1e-12)
    np.testing.assert_allclose(pose.positions[0, 2], hand, atol=1e-12)


def test_root_rotation_and_translation_carry_the_chain():
    pose = pose_of(root=(1, 2, 3), root_rot=(90, 0, 0))  # Rz 90 at the root
    np.testing.assert_allclose(pose.positions[0, 0], [1, 2, 3], atol=1e-12)
    np.testing.assert_allclose(pose.positions[0, 1], [1, 12, 3], atol=1e-12)
    np.testing.assert_allclose(pose.positions[0, 2], [1, 17, 3], atol=1e-12)


def test_channel_order_is_the_file_order():
    # Z Y X listed: R = Rz·Ry·Rx. With Rz 90 then Ry 90, x → Rz(Ry(x)) = Rz(−z) = −z.
    pose = pose_of(arm_rot=(90, 90, 0))
    np.testing.assert_allclose(pose.positions[0, 2] - pose.positions[0, 1], [0, 0, -5], atol=1e-12)
    r = axis_rotation("Z", 90) @ axis_rotation("Y", 90)
    np.testing.assert_allclose(r @ [5, 0, 0], [0, 0, -5], atol=1e-12)


def test_vectorised_over_frames_equals_frame_by_frame():
    rec = parse_bvh(ARM)
    rng = np.random.default_rng(1)
    motion = rng.uniform(-180, 180, size=(20, 9))
    whole = forward_kinematics(rec.skeleton, motion).positions
    for f in range(20):
        np.testing.assert_allclose(forward_kinematics(rec.skeleton, motion[f]).positions[0], whole[f], atol=1e-10)


@pytest.mark.real_data
def test_bone_lengths_equal_offsets_on_real_frames(real_session1):
    rec = read_bvh(real_session1 / "yoko_geri_right" / "sample3.bvh")
    pose = forward_kinematics(rec.skeleton, rec.motion)
    offsets = [np.linalg.norm(j.offset) for j in rec.skeleton.joints[1:]]
    offsets += [np.linalg.norm(s) for j in rec.skeleton.joints for s in j.end_sites]
    lengths = np.linalg.norm(pose.positions[:, pose.bones[:, 1]] - pose.positions[:, pose.bones[:, 0]], axis=2)
    np.testing.assert_allclose(lengths, np.broadcast_to(offsets, lengths.shape), atol=1e-9)
    assert np.ptp(pose.positions[:, 3], axis=0).max() > 5  # the foot really moves in a kick


# A child joint with position channels (every joint of Bandai Namco's skeleton has six).
SIX_CHANNEL_ARM = ARM.replace(
    "OFFSET 10 0 0\n    CHANNELS 3 Zrotation Yrotation Xrotation",
    "OFFSET 10 0 0\n    CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation",
).replace("0 0 0 0 0 0 0 0 0\n", "0 0 0 0 0 0 10 0 0 0 0 0\n")


def test_position_channels_of_a_child_replace_its_offset():
    rec = parse_bvh(SIX_CHANNEL_ARM)
    pose = forward_kinematics(rec.skeleton, rec.motion)
    np.testing.assert_allclose(pose.positions[0], [[0, 0, 0], [10, 0, 0], [15, 0, 0]], atol=1e-12)
    moved = rec.motion.copy()
    moved[0, 6:9] = (0, 4, 0)  # the channels, not the offset, place the elbow; root Rz 90 turns it
    moved[0, 3] = 90
    pose = forward_kinematics(rec.skeleton, moved)
    np.testing.assert_allclose(pose.positions[0, 1], [-4, 0, 0], atol=1e-12)
    np.testing.assert_allclose(pose.positions[0, 2], [-4, 5, 0], atol=1e-12)


@pytest.mark.real_data
def test_bone_lengths_on_another_producers_skeleton(shared_data):
    folder = shared_data / "bandai_namco_1" / "walk"
    if not folder.is_dir():
        pytest.skip(f"{folder} not found")
    rec = read_bvh(sorted(folder.glob("*.bvh"))[0])
    pose = forward_kinematics(rec.skeleton, rec.motion)
    lengths = np.linalg.norm(pose.positions[:, pose.bones[:, 1]] - pose.positions[:, pose.bones[:, 0]], axis=2)
    offsets = [np.linalg.norm(j.offset) for j in rec.skeleton.joints[1:]]
    offsets += [np.linalg.norm(s) for j in rec.skeleton.joints for s in j.end_sites]
    hips_up = rec.skeleton.joint_names.index("Hips")
    # the channels repeat the offsets of every joint below Hips: bones keep their lengths
    np.testing.assert_allclose(
        lengths[:, hips_up:], np.broadcast_to(offsets[hips_up:], lengths[:, hips_up:].shape), atol=1e-3
    )
    head = pose.positions[:, rec.skeleton.joint_names.index("Head"), 1]
    assert 120 < np.median(head) < 180  # the base of a standing adult's head in cm (was 279: bones doubled)

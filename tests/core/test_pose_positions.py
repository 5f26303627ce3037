"""Root-relative pose positions (docs/method.md §13) against §9 FK of the equivalent Euler motion."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.pose_positions import root_relative_positions, skeleton_arrays
from support.rotation_support import motion_quaternions, oracle_positions, random_motion, random_skeleton


@pytest.mark.parametrize("six_channels", [False, True])
def test_random_skeletons_equal_euler_fk(six_channels):
    rng = np.random.default_rng(3 + six_channels)
    for _ in range(5):
        skeleton = random_skeleton(rng, joints=int(rng.integers(2, 12)), six_channels=six_channels)
        motion = random_motion(rng, skeleton, 40)
        q = motion_quaternions(skeleton, motion)
        got = root_relative_positions(q, *skeleton_arrays(skeleton))
        np.testing.assert_allclose(got, oracle_positions(skeleton, motion), rtol=0, atol=1e-9)


def test_negated_quaternions_give_identical_positions():
    rng = np.random.default_rng(8)
    skeleton = random_skeleton(rng, joints=9)
    q = motion_quaternions(skeleton, random_motion(rng, skeleton, 30))
    flipped = np.where(rng.random(q.shape[:2] + (1,)) < 0.5, -q, q)
    parents, offsets = skeleton_arrays(skeleton)
    assert np.array_equal(
        root_relative_positions(flipped, parents, offsets), root_relative_positions(q, parents, offsets)
    )


def test_leading_axes_are_kept():
    rng = np.random.default_rng(9)
    skeleton = random_skeleton(rng, joints=4)
    q = motion_quaternions(skeleton, random_motion(rng, skeleton, 12)).reshape(3, 4, 4, 4)
    out = root_relative_positions(q, *skeleton_arrays(skeleton))
    assert out.shape == (3, 4, 4, 3)
    np.testing.assert_array_equal(out[1, 2], root_relative_positions(q[1, 2], *skeleton_arrays(skeleton)))


def test_bad_inputs_are_named():
    rng = np.random.default_rng(10)
    skeleton = random_skeleton(rng, joints=3)
    parents, offsets = skeleton_arrays(skeleton)
    q = motion_quaternions(skeleton, random_motion(rng, skeleton, 5))
    with pytest.raises(ValueError, match="unit quaternions"):
        root_relative_positions(q * 1.1, parents, offsets)
    with pytest.raises(ValueError, match="joints"):
        root_relative_positions(q[:, :2], parents, offsets)
    with pytest.raises(ValueError, match="NaN"):
        root_relative_positions(np.where(q == q[0, 0, 0], np.nan, q), parents, offsets)
    with pytest.raises(ValueError, match="parents first"):
        root_relative_positions(q, parents[::-1], offsets)


@pytest.mark.real_data
@pytest.mark.parametrize("folder", ["shorin_ryu/session1/age_uke_left", "bandai_namco_1/walk"])
def test_real_recordings_with_the_reference_offsets(shared_data, folder):
    files = sorted((shared_data / folder).glob("*.bvh"))[:3]
    if not files:
        pytest.skip(f"{shared_data / folder} not found")
    reference, *others = [read_bvh(f) for f in files]
    parents, offsets = skeleton_arrays(reference.skeleton)
    for rec in [reference, *others]:
        got = root_relative_positions(motion_quaternions(rec.skeleton, rec.motion), parents, offsets)
        # the reference's skeleton (offsets) with this recording's motion
        np.testing.assert_allclose(got, oracle_positions(reference.skeleton, rec.motion), rtol=0, atol=1e-9)
        assert np.abs(got[:, 0]).max() == 0.0
        assert np.ptp(got, axis=0).max() > 5  # the body really moves about its root

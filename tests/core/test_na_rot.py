"""NA-rot (docs/method.md §12) against a naive reference, and its invariances and cost properties."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.na_rot import na_rot_average, na_rot_recordings, pose_medoid
from mocap_studio.core.pose_positions import root_relative_positions, skeleton_arrays
from mocap_studio.core.rotations import linear_resample, slerp_resample, translation_columns
from mocap_studio.kernels.pose import pose_dtw_distance
from support.naive_pose import naive_alignment, naive_medoid, naive_na_rot, scipy_positions
from support.rotation_support import motion_quaternions, random_motion, random_skeleton, recording_quaternions


def warped_group(seed, k=5, length=16, joints=5, noise=12.0):
    """k recordings of one random motion, each time-warped and perturbed: (skeleton, Q, T)."""
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, joints=joints)
    base = random_motion(rng, skeleton, 6, spread=90)
    quats, trans = [], []
    for _ in range(k):
        t = np.linspace(0, 1, length)
        warp = np.clip(t + rng.uniform(-0.15, 0.15) * np.sin(np.pi * t), 0, 1) * (len(base) - 1)
        motion = np.stack([np.interp(warp, np.arange(len(base)), base[:, c]) for c in range(base.shape[1])], axis=1)
        motion += rng.normal(0, noise, motion.shape)
        quats.append(motion_quaternions(skeleton, motion))
        trans.append(motion[:, :3])
    return skeleton, np.stack(quats), np.stack(trans)


def same_rotations(a, b, atol=1e-9):
    """a and b (…, 4) describe the same rotations (q and −q alike) to atol."""
    sign = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0, -1.0, 1.0)
    np.testing.assert_allclose(a, sign * b, rtol=0, atol=atol)


def total_cost(template, quaternions, parents, offsets, window=None):
    tpos = root_relative_positions(template, parents, offsets)
    return sum(
        pose_dtw_distance(tpos, root_relative_positions(q, parents, offsets), window=window) for q in quaternions
    )


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("window", [None, 3])
def test_equals_the_naive_reference(seed, window):
    skeleton, q, t = warped_group(seed)
    parents, offsets = skeleton_arrays(skeleton)
    got = na_rot_average(q, t, parents, offsets, window=window)
    template, trans, costs, medoid = naive_na_rot(q, t, parents, offsets, window=window)
    assert got.medoid == medoid and not got.medoid_sampled
    np.testing.assert_allclose(got.costs, costs, rtol=1e-9)
    assert got.iterations == len(costs) - 1
    same_rotations(got.quaternions, template)
    np.testing.assert_allclose(got.translations, trans, rtol=0, atol=1e-9)
    assert got.cost == pytest.approx(total_cost(got.quaternions, q, parents, offsets, window), rel=1e-9)


def test_the_chordal_mean_can_raise_the_cost_and_the_best_is_kept():
    """Rotations are averaged, not positions: for fixed paths the chordal mean does not minimise
    the position cost, so an update can raise it. Both implementations show it on this group."""
    skeleton, q, t = warped_group(182, k=4, length=12, joints=4, noise=25.0)
    parents, offsets = skeleton_arrays(skeleton)
    got = na_rot_average(q, t, parents, offsets, tol=0.0)
    _, _, costs, _ = naive_na_rot(q, t, parents, offsets, tol=0.0)
    np.testing.assert_allclose(got.costs, costs, rtol=1e-9)
    assert got.costs[-1] > got.costs[-2] * 1.01  # a real rise (3.8%), and it ended the run
    assert got.cost == got.costs.min() < got.costs[-1]
    assert got.best_iteration == len(got.costs) - 2


@pytest.mark.parametrize("seed", range(4, 12))
def test_costs_fall_until_the_update_that_stops_and_end_below_the_medoid(seed):
    skeleton, q, t = warped_group(seed, k=6, length=14)
    parents, offsets = skeleton_arrays(skeleton)
    got = na_rot_average(q, t, parents, offsets, tol=1e-5)
    c = got.costs
    assert np.all(c[1:-1] < c[:-2] * (1 - 1e-5))  # every update but the last lowered it by > tol
    assert got.cost == c.min() <= c[0]
    medoid_cost = sum(
        naive_alignment(scipy_positions(q[got.medoid], parents, offsets), scipy_positions(x, parents, offsets))[0]
        for x in q
    )
    assert c[0] == pytest.approx(medoid_cost, rel=1e-9)


def test_identical_recordings_give_themselves():
    skeleton, q, t = warped_group(13, k=1)
    parents, offsets = skeleton_arrays(skeleton)
    got = na_rot_average(np.repeat(q, 4, axis=0), np.repeat(t, 4, axis=0), parents, offsets)
    same_rotations(got.quaternions, q[0])
    np.testing.assert_allclose(got.translations, t[0], rtol=0, atol=1e-9)
    assert got.cost == pytest.approx(0.0, abs=1e-9 * np.sum(root_relative_positions(q[0], parents, offsets) ** 2))


def test_output_track_is_continuous_with_a_positive_start():
    skeleton, q, t = warped_group(14)
    got = na_rot_average(-q, t, *skeleton_arrays(skeleton))
    assert np.all(np.sum(got.quaternions[1:] * got.quaternions[:-1], axis=-1) >= 0)
    assert np.all(got.quaternions[0, :, 0] >= 0)


def test_sign_flips_on_random_frames_leave_the_template_unchanged():
    skeleton, q, t = warped_group(15, k=6)
    parents, offsets = skeleton_arrays(skeleton)
    before = na_rot_average(q, t, parents, offsets)
    rng = np.random.default_rng(0)
    flipped = np.where(rng.random(q.shape[:3] + (1,)) < 0.4, -q, q)
    after = na_rot_average(flipped, t, parents, offsets)
    np.testing.assert_allclose(after.quaternions, before.quaternions, rtol=0, atol=1e-9)
    np.testing.assert_allclose(after.costs, before.costs, rtol=1e-12)


def test_threads_do_not_change_the_result():
    skeleton, q, t = warped_group(16, k=11)
    args = (q, t, *skeleton_arrays(skeleton))
    one = na_rot_average(*args, n_jobs=1)
    many = na_rot_average(*args)
    np.testing.assert_array_equal(one.quaternions, many.quaternions)
    np.testing.assert_array_equal(one.costs, many.costs)


@pytest.mark.slow
def test_large_groups_take_the_medoid_of_a_seeded_sample():
    skeleton, q, t = warped_group(17, k=34, length=8, joints=3)
    parents, offsets = skeleton_arrays(skeleton)
    positions = root_relative_positions(q, parents, offsets)
    for seed in (0, 5):
        index, sampled = pose_medoid(positions, sample=30, seed=seed)
        assert sampled and index == naive_medoid([scipy_positions(x, parents, offsets) for x in q], seed=seed)
    got = na_rot_average(q, t, parents, offsets, medoid_sample=30, seed=5, max_iter=2)
    assert got.medoid_sampled and got.medoid == pose_medoid(positions, seed=5)[0]
    everyone = naive_medoid([scipy_positions(x, parents, offsets) for x in q], sample=40)
    assert pose_medoid(positions, sample=40) == (everyone, False)


def test_bad_inputs_are_named():
    skeleton, q, t = warped_group(18, k=3)
    parents, offsets = skeleton_arrays(skeleton)
    with pytest.raises(ValueError, match=r"\(K, L, J, 4\)"):
        na_rot_average(q[0], t, parents, offsets)
    with pytest.raises(ValueError, match="translations"):
        na_rot_average(q, t[:, :-1], parents, offsets)
    with pytest.raises(ValueError, match="unit"):
        na_rot_average(q * 2, t, parents, offsets)
    with pytest.raises(ValueError, match="joints"):
        na_rot_average(q[:, :, :-1], t, parents, offsets)
    with pytest.raises(ValueError, match="window must be >= 0"):
        na_rot_average(q, t, parents, offsets, window=-1)


# --------------------------------------------------------------------------------------------
# real recordings
# --------------------------------------------------------------------------------------------


def _real_group(shared_data, folder, count=6):
    files = sorted((shared_data / folder).glob("*.bvh"))[:count]
    if not files:
        pytest.skip(f"{shared_data / folder} not found")
    recs = [read_bvh(f) for f in files]
    length = max(r.frames for r in recs)
    q = np.stack([slerp_resample(recording_quaternions(r), length) for r in recs])
    t = np.stack([linear_resample(r.motion[:, translation_columns(r.skeleton)], length) for r in recs])
    return recs, q, t


def other_branch(motion, skeleton, joint, frames):
    """The same rotations written on the other Tait–Bryan branch: (a + 180, 180 − b, c + 180)."""
    out = motion.copy()
    cols = skeleton.joint_channel_slices()[joint]
    rot = [cols.start + k for k, c in enumerate(skeleton.joints[joint].channels) if c[0] == "R"]
    out[frames, rot[0]] += 180.0
    out[frames, rot[1]] = 180.0 - out[frames, rot[1]]
    out[frames, rot[2]] += 180.0
    return out


@pytest.mark.real_data
@pytest.mark.parametrize("folder", ["shorin_ryu/session1/gedan_barai_left", "bandai_namco_1/bow"])
def test_real_group_sign_and_branch_invariance(shared_data, folder):
    recs, q, t = _real_group(shared_data, folder)
    parents, offsets = skeleton_arrays(recs[0].skeleton)
    before = na_rot_average(q, t, parents, offsets)
    assert before.cost < before.costs[0]  # averaging beat the medoid on real data
    product = na_rot_recordings(recs)  # the product's own Euler conversion and time normalisation
    np.testing.assert_allclose(product.quaternions, before.quaternions, rtol=0, atol=1e-9)
    np.testing.assert_allclose(product.translations, before.translations, rtol=0, atol=1e-9)
    assert before.cost == pytest.approx(total_cost(before.quaternions, q, parents, offsets), rel=1e-9)
    # recording 2 with a stretch of every joint on the other branch, and random frames of 3 negated
    rec = recs[2]
    length = q.shape[1]
    motion = rec.motion
    for joint in range(len(rec.skeleton.joints)):
        motion = other_branch(motion, rec.skeleton, joint, slice(rec.frames // 4, rec.frames // 2))
    rewritten = q.copy()
    rewritten[2] = slerp_resample(motion_quaternions(rec.skeleton, motion), length)
    same_rotations(rewritten[2], q[2], atol=1e-12)
    rng = np.random.default_rng(1)
    rewritten[3] = np.where(rng.random((length, q.shape[2], 1)) < 0.5, -q[3], q[3])
    after = na_rot_average(rewritten, t, parents, offsets)
    np.testing.assert_allclose(after.quaternions, before.quaternions, rtol=0, atol=1e-9)
    np.testing.assert_allclose(after.translations, before.translations, rtol=0, atol=1e-9)

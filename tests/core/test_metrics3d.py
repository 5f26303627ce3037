"""3D error measures (docs/method.md §13) against plain loop/scipy references written here."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.distance import euclidean

from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.metrics3d import (
    GEODESIC_FLAG_DEGREES,
    aligned_errors,
    geodesic_flags,
    plain_errors,
    rotation_channels_by_joint,
)
from mocap_studio.core.na_rot import na_rot_average
from mocap_studio.core.pose_positions import root_relative_positions, skeleton_arrays
from mocap_studio.core.results import Flag
from mocap_studio.core.rotations import slerp_resample
from support.naive_pose import naive_alignment, scipy_positions
from support.rotation_support import (
    motion_quaternions,
    random_motion,
    random_skeleton,
    recording_quaternions,
    wxyz_to_scipy,
)


def geodesic_reference(p, q):
    """Degrees of the rotation between two single quaternions, by scipy."""
    return np.degrees((wxyz_to_scipy(p).inv() * wxyz_to_scipy(q)).magnitude()[0])


def reference_errors(tpos, tq, rpos, rq, path):
    """(per joint MPJPE, per joint geodesic, per frame MPJPE, per frame geodesic) by loops."""
    length, joints = tpos.shape[:2]
    frame_err, frame_geo = np.zeros((length, joints)), np.zeros((length, joints))
    for i in range(length):
        pairs = [j for a, j in path if a == i]
        for joint in range(joints):
            frame_err[i, joint] = np.mean([euclidean(tpos[i, joint], rpos[j, joint]) for j in pairs])
            frame_geo[i, joint] = np.mean([geodesic_reference(tq[i, joint], rq[j, joint]) for j in pairs])
    return frame_err.mean(axis=0), frame_geo.mean(axis=0), frame_err, frame_geo


def reference_aligned(tq, recordings, parents, offsets):
    tpos = scipy_positions(tq, parents, offsets)
    rows = []
    for rq in recordings:
        rpos = scipy_positions(rq, parents, offsets)
        rows.append(reference_errors(tpos, tq, rpos, rq, naive_alignment(tpos, rpos)[1]))
    return [np.array(x) for x in zip(*rows)]


def random_group(seed, k=4, joints=5):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, joints=joints)
    base = random_motion(rng, skeleton, 1, spread=120)
    make = lambda n: motion_quaternions(skeleton, base + rng.normal(0, 30, (n, skeleton.channel_count)))
    return skeleton, make(int(rng.integers(5, 15))), [make(int(rng.integers(4, 18))) for _ in range(k)]


def _positions(qs, parents, offsets):
    return [root_relative_positions(q, parents, offsets) for q in qs]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_aligned_errors_equal_the_loop_reference(seed):
    skeleton, tq, recs = random_group(seed)
    parents, offsets = skeleton_arrays(skeleton)
    got = aligned_errors(root_relative_positions(tq, parents, offsets), tq, _positions(recs, parents, offsets), recs)
    per_joint, geo_joint, frame_err, frame_geo = reference_aligned(tq, recs, parents, offsets)
    np.testing.assert_allclose(got.mpjpe_per_joint, per_joint, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(got.geodesic_per_joint, geo_joint, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(got.mpjpe_per_frame, frame_err.mean(axis=0), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(got.geodesic_per_frame, frame_geo.mean(axis=0), rtol=1e-9, atol=1e-9)
    assert got.mpjpe == pytest.approx(np.mean([np.mean(row) for row in per_joint]), rel=1e-12)
    np.testing.assert_allclose(got.mpjpe_joint, per_joint.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(got.mpjpe_per_recording, per_joint.mean(axis=1), rtol=1e-12)
    assert np.all(got.mpjpe_per_joint[:, 0] == 0.0)  # the root sits at the origin


def test_plain_errors_equal_the_loop_reference():
    rng = np.random.default_rng(4)
    skeleton = random_skeleton(rng, joints=6)
    parents, offsets = skeleton_arrays(skeleton)
    tq = motion_quaternions(skeleton, random_motion(rng, skeleton, 9))
    recs = np.stack([motion_quaternions(skeleton, random_motion(rng, skeleton, 9)) for _ in range(3)])
    tpos_ours = root_relative_positions(tq, parents, offsets)
    got = plain_errors(tpos_ours, tq, root_relative_positions(recs, parents, offsets), recs)
    tpos = scipy_positions(tq, parents, offsets)
    identity = [(i, i) for i in range(9)]
    ref = [reference_errors(tpos, tq, scipy_positions(r, parents, offsets), r, identity) for r in recs]
    np.testing.assert_allclose(got.mpjpe_per_joint, [r[0] for r in ref], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(got.geodesic_per_joint, [r[1] for r in ref], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(got.mpjpe_per_frame, np.mean([r[2] for r in ref], axis=0), rtol=1e-9, atol=1e-9)
    assert got.distances is None


def test_a_template_against_itself_has_no_error():
    skeleton, tq, _ = random_group(5)
    parents, offsets = skeleton_arrays(skeleton)
    pos = root_relative_positions(tq, parents, offsets)
    flipped = -tq  # the same rotations
    for errors in (aligned_errors(pos, tq, [pos], [flipped]), plain_errors(pos, tq, pos[None], flipped[None])):
        assert errors.mpjpe == 0.0
        np.testing.assert_allclose(errors.geodesic_per_joint, 0.0, atol=1e-9)


def test_bad_inputs_are_named():
    skeleton, tq, recs = random_group(6)
    parents, offsets = skeleton_arrays(skeleton)
    pos = root_relative_positions(tq, parents, offsets)
    with pytest.raises(ValueError, match="time-normalised"):
        plain_errors(pos, tq, pos[None, :-1], tq[None, :-1])
    with pytest.raises(ValueError, match="same K"):
        aligned_errors(pos, tq, [], [])
    with pytest.raises(ValueError, match="recording 0"):
        aligned_errors(pos, tq, [pos[:, :-1]], [tq])
    with pytest.raises(ValueError, match=r"\(L, J, 3\)"):
        aligned_errors(pos[0], tq, [pos], [tq])


# --------------------------------------------------------------------------------------------
# the fourth flag rule
# --------------------------------------------------------------------------------------------


def reference_flags(paper, rotation, threshold):
    return [j for j in range(paper.shape[1]) if np.mean(paper[:, j]) - np.mean(rotation[:, j]) > threshold]


def test_flag_rule_equals_its_definition():
    rng = np.random.default_rng(7)
    joints = [(f"J{j}", (f"J{j}.Rz", f"J{j}.Rx", f"J{j}.Ry")) for j in range(12)]
    joints[3] = ("Site", ())  # no rotation channels: nothing to name
    for _ in range(20):
        paper = rng.uniform(0, 40, (6, 12))
        rotation = rng.uniform(0, 40, (6, 12))
        flags = geodesic_flags("na", paper, rotation, joints, threshold=10.0)
        want = [j for j in reference_flags(paper, rotation, 10.0) if j != 3]
        assert [f.joint for f in flags] == [joints[j][0] for j in want]
        for f, j in zip(flags, want):
            assert f.channels == joints[j][1] and f.method == "na"
            assert f.paper_degrees == pytest.approx(paper[:, j].mean()) and f.excess > 10.0
            assert f.recordings == tuple(int(k) for k in np.flatnonzero(paper[:, j] - rotation[:, j] > 10.0))
            made = [Flag(**fields) for fields in f.flag_fields()]
            assert [m.channel for m in made] == list(joints[j][1])
            assert all(m.kind == "geodesic_3d" and "NA-rot" in m.reason and joints[j][0] in m.reason for m in made)
    assert GEODESIC_FLAG_DEGREES == 15.0
    with pytest.raises(ValueError, match="method"):
        geodesic_flags("la-rot", paper, rotation, joints)


# --------------------------------------------------------------------------------------------
# real recordings
# --------------------------------------------------------------------------------------------


def _real(shared_data, folder, count=3):
    files = sorted((shared_data / folder).glob("*.bvh"))[:count]
    if not files:
        pytest.skip(f"{shared_data / folder} not found")
    recs = [read_bvh(f) for f in files]
    return recs, [recording_quaternions(r) for r in recs]


@pytest.mark.real_data
@pytest.mark.parametrize("folder", ["shorin_ryu/session2/empi_right", "bandai_namco_1/walk"])
def test_real_recordings_equal_the_loop_reference(shared_data, folder):
    recs, qs = _real(shared_data, folder)
    parents, offsets = skeleton_arrays(recs[0].skeleton)
    tq = qs[0][::3]  # a shorter template against the others at their own lengths
    got = aligned_errors(
        root_relative_positions(tq, parents, offsets), tq, _positions(qs[1:], parents, offsets), qs[1:]
    )
    per_joint, geo_joint, _, _ = reference_aligned(tq, qs[1:], parents, offsets)
    np.testing.assert_allclose(got.mpjpe_per_joint, per_joint, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(got.geodesic_per_joint, geo_joint, rtol=1e-9, atol=1e-9)


@pytest.mark.real_data
def test_real_plain_errors_equal_the_loop_reference(shared_data):
    recs, qs = _real(shared_data, "bandai_namco_1/run")
    parents, offsets = skeleton_arrays(recs[0].skeleton)
    length = max(len(q) for q in qs)
    stack = np.stack([slerp_resample(q, length) for q in qs])  # time-normalised by slerp
    got = plain_errors(
        root_relative_positions(stack[0], parents, offsets),
        stack[0],
        root_relative_positions(stack[1:], parents, offsets),
        stack[1:],
    )
    tpos = scipy_positions(stack[0], parents, offsets)
    identity = [(i, i) for i in range(length)]
    for r, rq in enumerate(stack[1:]):
        per_joint, geo_joint, _, _ = reference_errors(
            tpos, stack[0], scipy_positions(rq, parents, offsets), rq, identity
        )
        np.testing.assert_allclose(got.mpjpe_per_joint[r], per_joint, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(got.geodesic_per_joint[r], geo_joint, rtol=1e-9, atol=1e-9)


@pytest.mark.real_data
def test_a_joint_turned_away_is_flagged_and_named(shared_data):
    recs, qs = _real(shared_data, "shorin_ryu/session1/age_uke_right", count=6)
    skeleton = recs[0].skeleton
    parents, offsets = skeleton_arrays(skeleton)
    length = max(len(q) for q in qs)
    stack = np.stack([slerp_resample(q, length) for q in qs])
    good = na_rot_average(stack, None, parents, offsets).quaternions
    arm = skeleton.joint_index("LeftArm")
    bad = good.copy()  # the paper-like template: LeftArm turned 40° about its bone's normal
    from scipy.spatial.transform import Rotation

    from support.rotation_support import scipy_to_wxyz

    bad[:, arm] = scipy_to_wxyz(wxyz_to_scipy(good[:, arm]) * Rotation.from_euler("x", 40, degrees=True))
    positions = _positions(qs, parents, offsets)
    measure = lambda t: (
        aligned_errors(root_relative_positions(t, parents, offsets), t, positions, qs).geodesic_per_joint
    )
    flags = geodesic_flags("na", measure(bad), measure(good), rotation_channels_by_joint(skeleton))
    assert [f.joint for f in flags] == ["LeftArm"]
    assert flags[0].channels == ("LeftArm.Rz", "LeftArm.Ry", "LeftArm.Rx")
    assert 15.0 < flags[0].excess <= 40.0 + 1e-9

"""Joint rotations: scipy's Rotation is the yardstick (a test dependency; the product does not use it)."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from mocap_studio.core.angles import correct, wrap
from mocap_studio.core.bvh import read_bvh, write_bvh
from mocap_studio.core.kinematics import joint_rotations
from mocap_studio.core.quaternions import geodesic_angle, normalise, quaternion_multiply, quaternion_to_matrix
from mocap_studio.core.recording import Recording
from mocap_studio.core.rotations import (
    TAIT_BRYAN_ORDERS,
    euler_to_quaternion,
    joint_quaternions,
    linear_resample,
    other_euler_branch,
    quaternion_to_euler,
    recording_tracks,
    rotation_joints,
    slerp,
    slerp_resample,
    template_motion,
    translation_columns,
)
from mocap_studio.core.skeleton import Joint, Skeleton

SHARED_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
REAL_FILES = {  # one group of each producer: the suit (ZYX) and Bandai Namco (ZXY, six channels a joint)
    "shorin_ryu": "shorin_ryu/session1/mae_geri_left",
    "bandai_namco_1": "bandai_namco_1/walk",
}


def real_recordings(dataset: str, count: int = 3) -> list[Recording]:
    folder = SHARED_DATA / REAL_FILES[dataset]
    if not folder.is_dir():
        pytest.skip(f"real recordings not found at {folder} (the shared/ folder beside the repo)")
    return [read_bvh(p) for p in sorted(folder.glob("*.bvh"))[:count]]


def scipy_quaternions(angles, order):
    return Rotation.from_euler(order, np.reshape(angles, (-1, 3)), degrees=True).as_quat()[:, [3, 0, 1, 2]]


def random_angles(rng, n, middle=None):
    middle = rng.uniform(-90, 90, n) if middle is None else middle
    return np.column_stack([rng.uniform(-180, 180, n), middle, rng.uniform(-180, 180, n)])


def expmap(v):
    """Rotation vectors (radians) → unit quaternions."""
    angle = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.concatenate([np.cos(angle / 2), np.sinc(angle / 2 / np.pi) * v / 2], axis=-1)


@pytest.mark.parametrize("order", TAIT_BRYAN_ORDERS + ("ZXZ", "YXY", "XY", "Z", ""))
def test_euler_to_quaternion_equals_scipy(order):
    rng = np.random.default_rng(len(order) + ord(order[0]) if order else 0)
    angles = rng.uniform(-360, 360, (200, len(order)))
    q = euler_to_quaternion(angles, order)
    if order:
        expected = Rotation.from_euler(order, angles, degrees=True).as_quat()[:, [3, 0, 1, 2]]
    else:
        expected = np.tile([1.0, 0.0, 0.0, 0.0], (200, 1))
    assert np.allclose(np.abs(np.sum(q * expected, axis=-1)), 1.0, atol=1e-14)
    assert np.allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-14)


@pytest.mark.parametrize("order", TAIT_BRYAN_ORDERS)
def test_back_conversion_equals_scipy(order):
    rng = np.random.default_rng(TAIT_BRYAN_ORDERS.index(order))
    angles = random_angles(rng, 2000)
    q = scipy_quaternions(angles, order) * rng.choice([-1.0, 1.0], (2000, 1))  # signs do not matter
    ours = quaternion_to_euler(q[None], order, unwrapped=False)[0]  # one frame per joint: principal
    theirs = Rotation.from_euler(order, angles, degrees=True).as_euler(order, degrees=True)
    assert np.max(np.abs(wrap(ours - theirs))) < 1e-9
    assert np.all((ours >= -180.0) & (ours < 180.0)) and np.all(np.abs(ours[:, 1]) <= 90.0)


@pytest.mark.parametrize("order", TAIT_BRYAN_ORDERS)
@pytest.mark.parametrize("lock", [90.0, -90.0])
def test_back_conversion_near_and_at_gimbal_lock_gives_the_same_rotation(order, lock):
    rng = np.random.default_rng(7)
    near = random_angles(rng, 500, lock + rng.uniform(-1e-6, 1e-6, 500))
    at = random_angles(rng, 500, np.full(500, lock))
    for angles in (near, at):
        q = scipy_quaternions(angles, order)
        for track in (q[None], q[:, None]):  # independent frames, and one track through the lock
            ours = quaternion_to_euler(track, order, unwrapped=False).reshape(-1, 3)
            back = scipy_quaternions(ours, order)
            assert np.max(geodesic_angle(back, q)) < 1e-9
            assert np.max(np.abs(np.abs(ours[:, 1]) - 90.0)) < 2e-6


@pytest.mark.parametrize("order", TAIT_BRYAN_ORDERS)
def test_the_other_branch_is_the_same_rotation_for_every_order(order):
    rng = np.random.default_rng(11)
    angles = random_angles(rng, 500)
    other = other_euler_branch(angles)
    assert np.max(geodesic_angle(scipy_quaternions(other, order), scipy_quaternions(angles, order))) < 1e-9
    # the signs matter: with b away from 0 and ±90, near patterns are other rotations
    tilted = random_angles(rng, 500, rng.uniform(20, 70, 500) * rng.choice([-1, 1], 500))
    for wrong in (tilted + 180.0, tilted + [180.0, 0.0, 180.0], tilted * [1, -1, 1] + [0.0, 180.0, 0.0]):
        assert np.min(geodesic_angle(scipy_quaternions(wrong, order), scipy_quaternions(tilted, order))) > 1.0


def naive_branch_choice(q, order):
    """The definition, frame by frame, from scipy's principal angles: keep frame 0's, then of the
    two solutions the one with the smaller sum of squared wrapped differences to the previous."""
    principal = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_euler(order, degrees=True)
    chosen = [principal[0]]
    for angles in principal[1:]:
        candidates = (angles, other_euler_branch(angles))
        chosen.append(min(candidates, key=lambda c: float(np.sum(wrap(c - chosen[-1]) ** 2))))
    return np.array(chosen)


@pytest.mark.parametrize("order", TAIT_BRYAN_ORDERS)
def test_branch_choice_equals_the_naive_frame_by_frame_definition(order):
    rng = np.random.default_rng(12)
    steps = rng.normal(scale=0.15, size=(600, 3))  # a random walk of rotations, middle angle anywhere
    q = np.empty((600, 4))
    q[0] = scipy_quaternions(random_angles(rng, 1), order)[0]
    for f in range(1, 600):
        q[f] = quaternion_multiply(q[f - 1], expmap(steps[f]))
    ours = quaternion_to_euler(q, order, unwrapped=False)
    assert np.max(np.abs(wrap(ours - naive_branch_choice(q, order)))) < 1e-9
    assert np.any(np.abs(ours[:, 1]) > 90.0)  # the walk did leave the principal branch


@pytest.mark.parametrize("order", TAIT_BRYAN_ORDERS)
def test_a_track_keeps_its_branch_across_90_degrees(order):
    t = np.linspace(0.0, 1.0, 300)
    angles = np.column_stack([170.0 * np.sin(5 * t), 80.0 - 150.0 * t * (1 - t) * 4 + 60.0 * t, 30 + 200 * t])
    assert angles[:, 1].max() > 90.0 or angles[:, 1].min() < -90.0
    ours = quaternion_to_euler(scipy_quaternions(angles, order), order)
    assert np.allclose(ours, angles, atol=1e-9)  # the first frame has |b| < 90: the input's own branch


@pytest.mark.parametrize("order", TAIT_BRYAN_ORDERS)
def test_start_angles_choose_the_first_frames_branch_and_turn(order):
    t = np.linspace(0.0, 1.0, 100)
    angles = np.column_stack([150 + 60 * t, 100 + 50 * t, -170 - 30 * t])  # all on the other branch
    q = scipy_quaternions(angles, order)
    principal = np.unwrap(other_euler_branch(angles), period=360.0, axis=0)  # |b| < 90 from frame 0
    assert np.allclose(quaternion_to_euler(q, order), principal, atol=1e-9)
    assert np.allclose(quaternion_to_euler(q, order, start=angles[0]), angles, atol=1e-9)
    assert np.allclose(quaternion_to_euler(q, order, start=angles[0] + 720), angles + 720, atol=1e-9)
    wrapped = quaternion_to_euler(q, order, start=angles[0], unwrapped=False)
    assert np.allclose(np.abs(wrap(wrapped - angles)), 0, atol=1e-9) and np.all(np.abs(wrapped) <= 180)
    with pytest.raises(ValueError, match="start"):
        quaternion_to_euler(q, order, start=[0.0, np.nan, 0.0])


@pytest.mark.slow
@pytest.mark.parametrize("order", TAIT_BRYAN_ORDERS)
def test_smooth_tracks_through_gimbal_lock_stay_continuous(order):
    """Smooth random rotation paths that pass at 1e-9..1e-1 rad from a lock, or through it."""
    rng = np.random.default_rng(3)
    t = np.linspace(-1.0, 1.0, 400)[:, None]
    for trial in range(150):
        lock = np.array([rng.uniform(-180, 180), rng.choice([90.0, -90.0]), rng.uniform(-180, 180)])
        speed = rng.normal(size=3)
        speed *= rng.uniform(0.2, 3.0) / np.linalg.norm(speed)
        miss = rng.normal(size=3)
        miss *= 0.0 if trial % 10 == 0 else 10.0 ** rng.uniform(-9, -1) / np.linalg.norm(miss)
        path = expmap(t * speed + miss + 0.3 * t**2 * rng.normal(size=3))
        q = quaternion_multiply(scipy_quaternions(lock, order)[0], path)
        ours = quaternion_to_euler(q, order)
        assert np.max(geodesic_angle(scipy_quaternions(ours, order), q)) < 1e-9
        assert np.max(np.abs(np.diff(ours, axis=0))) < 180.0


def test_unwrapping_agrees_with_alg2_on_ordinary_tracks():
    rng = np.random.default_rng(4)
    angles = np.cumsum(rng.normal(scale=8.0, size=(500, 3)), axis=0)
    angles[:, 1] = 60.0 * np.sin(np.linspace(0, 9, 500))
    q = scipy_quaternions(angles, "ZYX")
    wrapped = quaternion_to_euler(q, "ZYX", unwrapped=False)
    unwrapped = quaternion_to_euler(q, "ZYX")
    assert np.all((wrapped >= -180) & (wrapped < 180))
    assert np.allclose(unwrapped, correct(wrapped.T).T, atol=1e-9)
    assert np.allclose(unwrapped, angles - 360.0 * np.round((angles[0] - wrap(angles[0])) / 360.0), atol=1e-9)


@pytest.mark.parametrize("order", ["XYZ", "ZYX", "YZX", "XZY"])
@pytest.mark.parametrize("lock", [90.0, -90.0])
def test_exact_lock_of_either_sign_splits_near_the_previous_frame(order, lock):
    """At b = ±90° only a ± c is known: each locked frame's split moves from the previous one's,
    without a jump, and gives the same rotation (even and odd orders, both locks)."""
    t = np.linspace(0.0, 1.0, 120)
    angles = np.column_stack([40 * t, np.full(120, lock), 100 * t])
    angles[:30, 1] = np.sign(lock) * (60 + 30 * t[:30] / t[30])  # arrive at the lock from inside
    q = scipy_quaternions(angles, order)
    ours = quaternion_to_euler(q, order)
    assert np.allclose(ours[31:, 1], lock, atol=1e-6)
    assert np.max(np.abs(np.diff(ours, axis=0))) < 2.0
    assert np.max(geodesic_angle(scipy_quaternions(ours, order), q)) < 1e-9


def test_exact_lock_split_keeps_the_known_sum_and_stays_near_the_previous_frame():
    """XYZ at b = +90°: R = Rx(a)·Ry(90)·Rz(c) depends on a + c only."""
    t = np.linspace(0.0, 1.0, 200)
    angles = np.column_stack([40 * t, np.full(200, 90.0), 100 * t])
    angles[:50, 1] = 60 + 30 * t[:50] / t[50]  # arrive at the lock from below
    q = scipy_quaternions(angles, "XYZ")
    ours = quaternion_to_euler(q, "XYZ")
    locked = slice(51, 200)
    assert np.allclose(ours[locked, 0] + ours[locked, 2], 140 * t[locked], atol=1e-9)
    assert np.max(np.abs(np.diff(ours, axis=0))) < 2.0  # the split moves with the sum, no jumps
    assert np.max(geodesic_angle(scipy_quaternions(ours, "XYZ"), q)) < 1e-9


def test_bad_orders_and_shapes():
    q = np.tile([1.0, 0.0, 0.0, 0.0], (5, 2, 1))
    with pytest.raises(ValueError, match="Tait–Bryan"):
        quaternion_to_euler(q, "ZXZ")
    with pytest.raises(ValueError, match="2 joints"):
        quaternion_to_euler(q, ["ZYX"])
    with pytest.raises(ValueError, match="angles"):
        euler_to_quaternion(np.zeros((3, 2)), "ZYX")


def test_slerp_equals_scipy():
    rng = np.random.default_rng(5)
    p, q = normalise(rng.normal(size=(300, 4))), normalise(rng.normal(size=(300, 4)))
    t = rng.uniform(0, 1, 300)
    ours = slerp(p, q, t)
    theirs = np.array(
        [
            Slerp([0, 1], Rotation.from_quat(np.stack([a, b])[:, [1, 2, 3, 0]]))(s).as_quat()[[3, 0, 1, 2]]
            for a, b, s in zip(p, q, t)
        ]
    )
    assert np.max(geodesic_angle(ours, theirs)) < 1e-9
    assert np.allclose(slerp(p, q, 0.0), p, atol=1e-15) and np.allclose(np.abs(np.sum(slerp(p, q, 1.0) * q, -1)), 1.0)
    near = normalise(p + 1e-9 * rng.normal(size=(300, 4)))  # below the linear threshold
    assert np.max(geodesic_angle(slerp(p, near, 0.5), p)) < 1e-6


@pytest.mark.parametrize("frames", [80, 20, 37, 1])
def test_slerp_resample_equals_scipy_at_source_index_i_n_minus_1_over_l_minus_1(frames):
    rng = np.random.default_rng(frames)
    track = normalise(np.cumsum(rng.normal(scale=0.2, size=(37, 3, 4)), axis=0) + [2, 0, 0, 0])
    flipped = track * rng.choice([-1.0, 1.0], (37, 3, 1))
    ours = slerp_resample(flipped, frames)
    assert ours.shape == (frames, 3, 4)
    times = np.arange(frames) * 36 / (frames - 1) if frames > 1 else np.zeros(1)
    for j in range(3):
        spline = Slerp(np.arange(37), Rotation.from_quat(track[:, j][:, [1, 2, 3, 0]]))
        theirs = spline(times).as_quat()[:, [3, 0, 1, 2]]
        assert np.max(geodesic_angle(ours[:, j], theirs)) < 1e-9
    assert np.array_equal(slerp_resample(track, 37), track)


def test_linear_resample_equals_numpy_interp():
    rng = np.random.default_rng(6)
    values = rng.normal(size=(23, 3))
    out = linear_resample(values, 50)
    x = np.arange(50) * 22 / 49
    for c in range(3):
        assert np.allclose(out[:, c], np.interp(x, np.arange(23), values[:, c]), atol=1e-12)
    assert np.array_equal(linear_resample(values, 23), values)


def make_skeleton(channel_lists):
    joints = [Joint(f"J{i}", i - 1, (0.0, 1.0, 0.0), tuple(c)) for i, c in enumerate(channel_lists)]
    return Skeleton(tuple(joints))


def test_rotation_joints_say_which_joints_are_tait_bryan_and_why_not():
    skeleton = make_skeleton(
        [
            ("Dx", "Dy", "Dz", "Rz", "Ry", "Rx"),
            ("Rz", "Rx", "Rz"),
            ("Rx", "Ry"),
            ("Ry",),
            (),
            ("Dx", "Rx", "Dy", "Rz", "Ry"),
        ]
    )
    joints = rotation_joints(skeleton)
    assert [j.tait_bryan for j in joints] == [True, False, False, False, False, True]
    assert joints[0].order == "ZYX" and joints[0].columns == (3, 4, 5)
    assert "proper Euler order ZXZ" in joints[1].reason
    assert joints[2].reason == "2 rotation channels (XY), not three"
    assert joints[3].reason == "1 rotation channel (Y), not three"
    assert joints[4].reason == "no rotation channels"
    assert joints[5].order == "XZY" and joints[5].columns == (13, 15, 16)
    assert translation_columns(skeleton) == [0, 1, 2, 12, 14]


def test_joint_quaternions_of_any_channel_layout_equal_the_fk_matrices():
    rng = np.random.default_rng(8)
    skeleton = make_skeleton(
        [("Dx", "Dy", "Dz", "Rz", "Ry", "Rx"), ("Rz", "Rx", "Rz"), ("Rx", "Ry"), (), ("Dx", "Rx", "Dy", "Rz", "Ry")]
    )
    motion = rng.uniform(-180, 180, (60, skeleton.channel_count))
    q = joint_quaternions(skeleton, motion)
    for j, matrices in enumerate(joint_rotations(skeleton, motion)):
        assert np.allclose(quaternion_to_matrix(q[:, j]), matrices, atol=1e-13)
    assert np.all(np.sum(q[1:] * q[:-1], axis=-1) >= 0.0)  # continuous tracks


@pytest.mark.parametrize("dataset", sorted(REAL_FILES))
def test_real_recordings_round_trip_through_a_written_template(dataset, tmp_path):
    """Quaternions → Euler (the file's orders) → BVH file → read back: the same rotations to 1e-6°."""
    for recording in real_recordings(dataset):
        skeleton = recording.skeleton
        q = joint_quaternions(skeleton, recording.motion)
        translations = recording.motion[:, translation_columns(skeleton)]
        motion = template_motion(skeleton, q, translations)
        rotation = np.setdiff1d(np.arange(skeleton.channel_count), translation_columns(skeleton))
        motion[:, rotation] = wrap(motion[:, rotation])
        write_bvh(recording.with_motion(motion), tmp_path / "template.bvh")
        back = read_bvh(tmp_path / "template.bvh")
        assert np.max(geodesic_angle(joint_quaternions(back.skeleton, back.motion), q)) < 1e-6
        started = template_motion(skeleton, q, translations, start=recording.motion[0])
        assert np.allclose(started[0], recording.motion[0], atol=1e-9)  # the file's own branch and turn
        assert np.max(geodesic_angle(joint_quaternions(skeleton, started), q)) < 1e-9
        per_joint = np.array(
            [
                Rotation.from_euler(j.order, recording.motion[:, j.columns], degrees=True).as_quat()
                for j in rotation_joints(skeleton)
            ]
        )
        assert np.max(geodesic_angle(q, np.moveaxis(per_joint, 0, 1)[..., [3, 0, 1, 2]])) < 1e-9


@pytest.mark.parametrize("dataset", sorted(REAL_FILES))
def test_recording_tracks_time_normalise_rotations_and_translations(dataset):
    recording = real_recordings(dataset, 1)[0]
    quaternions, translations = recording_tracks(recording, 2 * recording.frames - 1)
    own = joint_quaternions(recording.skeleton, recording.motion)
    assert np.max(geodesic_angle(quaternions[::2], own)) < 1e-9  # every other frame is a source frame
    assert np.allclose(translations[::2], recording.motion[:, translation_columns(recording.skeleton)])


def test_template_motion_needs_fallback_values_for_joints_averaged_per_channel():
    skeleton = make_skeleton([("Dx", "Dy", "Dz", "Rz", "Ry", "Rx"), ("Rx", "Ry")])
    q = np.tile([1.0, 0.0, 0.0, 0.0], (4, 2, 1))
    with pytest.raises(ValueError, match="J1 .2 rotation channels"):
        template_motion(skeleton, q, np.zeros((4, 3)))
    fallback = np.full((4, 8), 7.0)
    motion = template_motion(skeleton, q, np.ones((4, 3)), fallback)
    assert np.array_equal(motion[:, 6:], fallback[:, 6:]) and np.array_equal(motion[:, :3], np.ones((4, 3)))
    assert np.allclose(motion[:, 3:6], 0.0)

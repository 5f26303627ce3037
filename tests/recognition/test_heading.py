"""Segment directions in the pelvis's heading frame, pelvis travel, and turning a recording to face
forward: against hand computations on the posed body of ``producer_skeletons``."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.kinematics import forward_kinematics
from mocap_studio.recognition.facing import canonical_forward, face_forward, mover_index
from mocap_studio.recognition.feature_sets import BASES
from mocap_studio.recognition.features import role_points
from mocap_studio.recognition.heading import BODY_SEGMENTS, heading_frames, pelvis_motion, segment_directions, up_axis
from mocap_studio.recognition.roles import resolve_roles
from support.producer_skeletons import POINTS, PRODUCERS, producer_recording


def naive_directions(p: dict) -> np.ndarray:
    """Y is up; right = the hips' line made horizontal; forward = up × right."""
    up = np.array([0.0, 1.0, 0.0])
    right = np.subtract(p["right_hip"], p["left_hip"]) * [1, 0, 1]
    right /= np.linalg.norm(right)
    forward = np.cross(up, right)
    out = []
    for a, b in BODY_SEGMENTS:
        d = np.subtract(p[b], p[a]) / np.linalg.norm(np.subtract(p[b], p[a]))
        out += [d @ right, d @ forward, d @ up]
    return np.array(out)


def body(recording):
    roles = resolve_roles(recording.skeleton)
    return BASES["body"].compute(role_points(recording, roles), recording.frame_time)


def test_directions_by_hand():
    recording, _ = producer_recording("shadow")
    points = role_points(recording, resolve_roles(recording.skeleton))
    frames = heading_frames(points)
    np.testing.assert_allclose(frames[0], [[-1, 0, 0], [0, 0, 1], [0, 1, 0]], atol=1e-12)  # facing +Z, left at +X
    np.testing.assert_allclose(
        segment_directions(points, BODY_SEGMENTS, frames)[0], naive_directions(POINTS), atol=1e-12
    )
    # the raised left thigh points forward and a little up: hip (9, 90, 0) → knee (10, 95, 35)
    thigh = segment_directions(points, BODY_SEGMENTS[1:2], frames)[0]
    np.testing.assert_allclose(thigh, np.array([-1.0, 35.0, 5.0]) / np.sqrt(1 + 35**2 + 5**2), atol=1e-12)


@pytest.mark.parametrize("producer", sorted(PRODUCERS))
def test_every_producer_gives_the_same_whole_body_features(producer):
    reference, _ = producer_recording("shadow", frames=3)
    recording, _ = producer_recording(producer, frames=3)
    np.testing.assert_allclose(body(recording), body(reference), atol=1e-9)


def test_turning_the_body_leaves_the_directions_and_gives_the_turning_rate():
    yaw = np.array([0.0, 30.0, 75.0, 170.0, 250.0, 300.0])  # degrees, across ±180
    turned, _ = producer_recording("bandai-namco", frames=len(yaw), yaw_degrees=yaw)
    still, _ = producer_recording("bandai-namco", frames=len(yaw))
    features = body(turned)
    np.testing.assert_allclose(features[:, :30], body(still)[:, :30], atol=1e-9)
    points = role_points(turned, resolve_roles(turned.skeleton))
    motion = pelvis_motion(points, heading_frames(points), turned.frame_time)
    # turning: positive about up = to the athlete's left; np.gradient of the unwrapped heading
    expected = np.gradient(np.radians(yaw), turned.frame_time)
    np.testing.assert_allclose(motion[:, 3], expected, atol=1e-9)
    np.testing.assert_allclose(motion[:, :3], 0.0, atol=1e-9)  # the hips turn on the spot


def test_travel_is_in_leg_lengths_per_second_in_the_heading_frame():
    recording, _ = producer_recording("shadow", frames=5)
    motion = recording.motion.copy()
    motion[:, 2] += np.arange(5) * 4.0  # 4 cm a frame along +Z: forward
    motion[:, 0] += np.arange(5) * 1.0  # 1 cm a frame along +X: to the athlete's left
    walking = recording.with_motion(motion)
    points = role_points(walking, resolve_roles(walking.skeleton))
    leg = np.mean(
        [
            np.linalg.norm(np.subtract(POINTS[f"{s}_knee"], POINTS[f"{s}_hip"]))
            + np.linalg.norm(np.subtract(POINTS[f"{s}_ankle"], POINTS[f"{s}_knee"]))
            for s in ("left", "right")
        ]
    )
    travel = pelvis_motion(points, heading_frames(points), walking.frame_time)
    np.testing.assert_allclose(travel[:, 0], -1.0 * 30 / leg, atol=1e-9)  # right component: moving left
    np.testing.assert_allclose(travel[:, 1], 4.0 * 30 / leg, atol=1e-9)
    np.testing.assert_allclose(travel[:, 2:], 0.0, atol=1e-9)


def test_the_up_axis_is_found_from_the_trunk():
    recording, _ = producer_recording("shadow")
    points = role_points(recording, resolve_roles(recording.skeleton))
    np.testing.assert_array_equal(up_axis(points), [0, 1, 0])
    z_up = {k: v[:, [0, 2, 1]] * [1, -1, 1] for k, v in points.items()}  # Y up → Z up
    np.testing.assert_array_equal(up_axis(z_up), [0, 0, 1])
    np.testing.assert_allclose(
        segment_directions(z_up, BODY_SEGMENTS, heading_frames(z_up)),
        segment_directions(points, BODY_SEGMENTS, heading_frames(points)),
        atol=1e-12,
    )


@pytest.mark.parametrize("producer", ["shadow", "bandai-namco", "xsens-like"])
def test_face_forward_turns_and_moves_the_whole_body_and_keeps_its_features(producer):
    yaw = np.array([140.0, 150.0, 165.0, 185.0])
    recording, _ = producer_recording(producer, frames=4, yaw_degrees=yaw)
    motion = recording.motion.copy()
    root = recording.skeleton.joint_channel_slices()[mover_index(recording)]
    motion[:, root.start : root.start + 3] += [[30.0, 0.0, -50.0]] * 4  # standing somewhere else
    recording = recording.with_motion(motion)
    roles = resolve_roles(recording.skeleton)
    faced = face_forward(recording, roles)
    before = forward_kinematics(recording.skeleton, recording.motion).positions
    after = forward_kinematics(faced.skeleton, faced.motion).positions
    # a turn by −140° about up (the first frame faced 140° to the left of +Z) about the first
    # hips position's vertical, which lands on the origin
    hips = recording.skeleton.joint_index(roles.joints["hips"])
    start = before[0, hips] * [1, 0, 1]
    c, s = np.cos(np.radians(-140.0)), np.sin(np.radians(-140.0))
    turn = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    moving = slice(mover_index(recording), None)  # Bandai Namco's still joint_Root stays where it is
    np.testing.assert_allclose(after[:, moving], (before[:, moving] - start) @ turn.T, atol=1e-9)
    frames = heading_frames(role_points(faced, roles))
    np.testing.assert_allclose(frames[0, 1], canonical_forward(np.array([0.0, 1.0, 0.0])), atol=1e-12)
    np.testing.assert_allclose(body(faced), body(recording), atol=1e-9)

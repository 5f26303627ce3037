"""Poses between frames (slow motion): slerp per joint, then forward kinematics.

Oracles: ``core.kinematics.forward_kinematics`` at whole frames; between frames scipy's
``Slerp`` of each joint's rotation, written back as Euler angles with scipy and put through
``forward_kinematics`` again.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from mocap_studio.core.kinematics import forward_kinematics
from mocap_studio.review.pose_interpolation import PoseTracks, split_position
from support.paths import SHARED_DATA
from support.review_synthetic import synthetic_recordings

BANDAI_WALK = SHARED_DATA / "bandai_namco_1" / "walk"


def bandai_recordings(count: int = 2, frames: int = 40):
    if not BANDAI_WALK.is_dir():
        pytest.skip(f"Bandai Namco recordings not found at {BANDAI_WALK}")
    from mocap_studio.core.bvh import read_bvh
    from mocap_studio.core.recording import Recording

    out = []
    for path in sorted(BANDAI_WALK.glob("*.bvh"))[:count]:
        r = read_bvh(path)
        out.append(Recording(r.skeleton, r.frame_time, r.motion[:frames], source=r.source))
    return out


def recordings_of(kind: str):
    if kind == "suit-like":
        return synthetic_recordings(3, 30, seed=2, noise_degrees=60.0)
    return bandai_recordings()


def oracle_between(recording, before: int, after: int, fraction: float) -> np.ndarray:
    """scipy's slerp of every joint's rotation, back to Euler angles, translations blended, FK."""
    skeleton, motion = recording.skeleton, recording.motion
    row = (1.0 - fraction) * motion[before] + fraction * motion[after]  # right for translations only
    for joint, columns in zip(skeleton.joints, skeleton.joint_channel_slices()):
        rotation = [k for k, c in enumerate(joint.channels) if c[0] == "R"]
        if not rotation:
            continue
        order = "".join(joint.channels[k][1].upper() for k in rotation)
        cols = [columns.start + k for k in rotation]
        pair = Rotation.from_euler(order, motion[[before, after]][:, cols], degrees=True)
        row[cols] = Slerp([0.0, 1.0], pair)([fraction]).as_euler(order, degrees=True)[0]
    return forward_kinematics(skeleton, row[None, :]).positions[0]


@pytest.mark.parametrize("kind", ["suit-like", "bandai"])
def test_whole_frames_are_forward_kinematics(kind):
    recordings = recordings_of(kind)
    tracks = PoseTracks(recordings)
    for frame in (0, 7, recordings[0].frames - 1):
        got = tracks.positions(float(frame))
        for s, recording in enumerate(recordings):
            np.testing.assert_allclose(
                got[s], forward_kinematics(recording.skeleton, recording.motion).positions[frame], atol=1e-9
            )


@pytest.mark.parametrize("kind", ["suit-like", "bandai"])
def test_whole_takes_are_forward_kinematics(kind):
    recordings = recordings_of(kind)
    for pose, recording in zip(PoseTracks(recordings).poses(), recordings):
        expected = forward_kinematics(recording.skeleton, recording.motion)
        assert pose.names == tuple(expected.names) and pose.joint_count == expected.joint_count
        np.testing.assert_array_equal(pose.parents, expected.parents)
        np.testing.assert_allclose(pose.positions, expected.positions, atol=1e-9)


@pytest.mark.parametrize("kind", ["suit-like", "bandai"])
@pytest.mark.parametrize("fraction", [0.25, 0.5, 0.9])
def test_between_frames_every_joint_is_slerped(kind, fraction):
    recordings = recordings_of(kind)
    tracks = PoseTracks(recordings)
    for frame in (3, 11):
        got = tracks.positions(frame + fraction)
        for s, recording in enumerate(recordings):
            np.testing.assert_allclose(got[s], oracle_between(recording, frame, frame + 1, fraction), atol=1e-7)


def test_bones_keep_their_length_between_frames():
    recordings = synthetic_recordings(2, 30, seed=4, noise_degrees=80.0)
    pose = forward_kinematics(recordings[0].skeleton, recordings[0].motion)
    bones = pose.bones
    lengths = np.linalg.norm(pose.positions[0, bones[:, 1]] - pose.positions[0, bones[:, 0]], axis=1)
    tracks = PoseTracks(recordings)
    for position in np.linspace(0, 29, 57):
        points = tracks.positions(position)[0]
        np.testing.assert_allclose(
            np.linalg.norm(points[bones[:, 1]] - points[bones[:, 0]], axis=1), lengths, atol=1e-9
        )


def test_the_loop_seam_holds_the_last_frame():
    assert split_position(9.5, 10) == (9, 9, 0.0)
    assert split_position(3.0, 10) == (3, 3, 0.0)
    before, after, fraction = split_position(3.25, 10)
    assert (before, after) == (3, 4) and fraction == pytest.approx(0.25)


def test_recordings_of_another_skeleton_are_refused():
    a = synthetic_recordings(1, 20)[0]
    from support.review_datasets import small_skeleton, synthetic_recording

    b = synthetic_recording(small_skeleton(), 20, np.random.default_rng(0))
    with pytest.raises(ValueError, match="one skeleton"):
        PoseTracks([a, b])

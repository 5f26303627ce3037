"""Takes joined from single repetitions (core/takes/joining.py), the demo's takes, and the
scanner leaving takes out of every group."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.dataset import recording_files, scan_dataset
from mocap_studio.core.demo_techniques import suit_skeleton
from mocap_studio.core.quaternions import geodesic_angle
from mocap_studio.core.recording import Recording
from mocap_studio.core.rotations import joint_quaternions
from mocap_studio.core.takes.joining import join_consecutive, join_with_blends, shares_boundary
from support.demo import manifest_of


def _recording(rng, frames, first=None):
    motion = rng.uniform(-170, 170, (frames, suit_skeleton().channel_count))
    motion[:, :3] = [0.0, 93.0, 0.0]
    if first is not None:
        motion[0] = first
    return Recording(suit_skeleton(), 0.01, motion)


def test_consecutive_cuts_join_back_into_the_take_they_came_from():
    rng = np.random.default_rng(3)
    take = _recording(rng, 60)
    edges = [0, 17, 18, 41, 59]  # the lab's cuts: each file starts on the last frame of the one before
    parts = [take.with_motion(take.motion[a : b + 1]) for a, b in zip(edges, edges[1:])]
    joined = join_consecutive(parts)
    assert np.array_equal(joined.recording.motion, take.motion)
    assert joined.cuts == tuple(zip(edges, edges[1:]))
    assert all(shares_boundary(a, b) for a, b in zip(parts, parts[1:]))


def test_consecutive_join_refuses_files_that_do_not_share_a_frame():
    rng = np.random.default_rng(4)
    with pytest.raises(ValueError, match="does not start on the last frame"):
        join_consecutive([_recording(rng, 10), _recording(rng, 10)])


def test_a_blend_keeps_the_repetitions_holds_the_last_pose_and_slerps_at_rest_at_both_ends():
    rng = np.random.default_rng(5)
    reps = [_recording(rng, 30), _recording(rng, 25), _recording(rng, 40)]
    joined = join_with_blends(reps, hold_seconds=0.05, lead_seconds=0.1)
    motion, cuts = joined.recording.motion, joined.cuts
    assert cuts[0][0] == 10 and joined.recording.frames == cuts[-1][1] + 1 + 10
    for rep, (first, last) in zip(reps, cuts):
        assert np.array_equal(motion[first : last + 1], rep.motion)
    skeleton = suit_skeleton()
    for k in range(2):
        end, start = cuts[k][1], cuts[k + 1][0]
        assert np.array_equal(motion[end + 1 : end + 6], np.repeat(motion[end : end + 1], 5, axis=0))  # the hold
        move = motion[end + 5 : start + 1]  # from the held pose to the next first pose
        q = joint_quaternions(skeleton, move)
        steps = geodesic_angle(q[1:], q[:-1]).max(axis=1)
        assert steps[0] < steps[len(steps) // 2] and steps[-1] < steps[len(steps) // 2]  # at rest at both ends
        # every joint on scipy's slerp between the two poses
        u = np.arange(len(move)) / (len(move) - 1)
        s = u * u * (3 - 2 * u)
        for j in (1, 7, 12):
            ends = Rotation.from_quat(q[[0, -1], j][:, [1, 2, 3, 0]])
            expected = Slerp([0, 1], ends)(s).as_quat()[:, [3, 0, 1, 2]]
            assert geodesic_angle(q[:, j], expected).max() < 1e-6


def test_the_return_lasts_as_long_as_its_largest_turn_takes():
    rng = np.random.default_rng(6)
    a, b = _recording(rng, 20), _recording(rng, 20)
    b.motion[0] = a.motion[-1]
    b.motion[0, 3 + 3 * 5 + 2] += 100.0  # one joint turns 100°: 0.4 s at 250°/s
    joined = join_with_blends([a, b], hold_seconds=0.0)
    assert joined.cuts[1][0] - joined.cuts[0][1] - 1 == 40


def test_every_demo_take_holds_its_groups_files_frame_for_frame(demo_dataset):
    manifest = manifest_of(demo_dataset)
    assert sorted(t["group"] for t in manifest["takes"]) == sorted(g["path"] for g in manifest["groups"])
    for entry in manifest["takes"]:
        text = (demo_dataset / entry["file"]).read_text().splitlines()
        first_frame_line = text.index("Frame Time: 0.01") + 1
        rows = text[first_frame_line:]
        assert len(rows) == entry["frames"] == read_bvh(demo_dataset / entry["file"]).frames
        cuts = [(r["first_frame"], r["last_frame"]) for r in entry["repetitions"]]
        assert cuts[0][0] == 50 and all(b[0] > a[1] for a, b in zip(cuts, cuts[1:]))  # rests between
        for rep, (first, last) in zip(entry["repetitions"], cuts):
            lines = (demo_dataset / entry["group"] / rep["file"]).read_text().splitlines()
            assert rows[first : last + 1] == lines[lines.index("Frame Time: 0.01") + 1 :]
            assert rep["start_s"] == pytest.approx(first * 0.01) and rep["end_s"] == pytest.approx(last * 0.01)


def test_takes_are_no_recordings_of_a_group(demo_dataset, tmp_path):
    dataset = scan_dataset(demo_dataset)
    assert not any(g.path.startswith("takes") for g in dataset.groups)
    assert all(not f.name.endswith(".take.bvh") for g in dataset.groups for f in g.files)
    folder = tmp_path / "mixed"
    folder.mkdir()
    source = demo_dataset / "kicks" / "mae_geri_right" / "sample0.bvh"
    (folder / "kick.TAKE.bvh").write_bytes(source.read_bytes())
    assert scan_dataset(tmp_path).groups == []
    (folder / "sample0.bvh").write_bytes(source.read_bytes())
    assert [f.name for f in recording_files(folder)] == ["sample0.bvh"]
    assert [g.path for g in scan_dataset(tmp_path).groups] == ["mixed"]


def test_a_blend_join_keeps_shared_boundaries_as_consecutive_cuts():
    rng = np.random.default_rng(7)
    a, b, c = _recording(rng, 12), _recording(rng, 9), _recording(rng, 10)
    b.motion[0] = a.motion[-1]  # a and b share a frame, b and c do not
    joined = join_with_blends([a, b, c], hold_seconds=0.02)
    (a0, a1), (b0, b1), (c0, c1) = joined.cuts
    assert (a0, a1, b0, b1) == (0, 11, 11, 19) and c0 > b1 + 2
    assert np.array_equal(joined.recording.motion[b0 : b1 + 1], b.motion)
    assert np.array_equal(joined.recording.motion[c0 : c1 + 1], c.motion)

"""The four templates in 3D against the demo dataset's ground truth (its manifest), and the fourth
flag rule (docs/method.md §13) on the demo's failures and on 3D failures injected into its recordings."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mocap_studio.core.dataset import scan_dataset
from mocap_studio.core.edits import RotationJointEdit, apply_edit
from mocap_studio.core.engine import average_group
from mocap_studio.core.group_input import GroupInput
from mocap_studio.core.metrics3d import aligned_errors
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.core.rotations import other_euler_branch
from support.rotation_support import motion_quaternions

ALL = AveragingParameters(methods=("la", "na", "la-rot", "na-rot"))  # no LCAC


@pytest.fixture(scope="module")
def demo(demo_dataset):
    manifest = json.loads((demo_dataset / "manifest.json").read_text())
    groups = {g.path: g for g in scan_dataset(demo_dataset).groups}
    results = {path: average_group(group, ALL) for path, group in groups.items()}
    return manifest, groups, results


def truth_motion(entry: dict, result) -> np.ndarray:
    skeleton = result.skeleton_template.skeleton
    motion = np.zeros((result.frames, skeleton.channel_count))
    for channel, values in entry["truth"].items():
        motion[:, skeleton.channel_index(channel)] = values
    return motion


def aligned_to_truth(result, method: str, truth: np.ndarray) -> float:
    """Aligned MPJPE of a template to the true template (docs/method.md §13, the truth as the one recording),
    the rotations composed by scipy."""
    skeleton = result.skeleton_template.skeleton
    q_template = motion_quaternions(skeleton, result.template(method).motion)
    q_truth = motion_quaternions(skeleton, truth)
    positions = result.poses.positions
    return aligned_errors(positions(q_template), q_template, [positions(q_truth)], [q_truth]).mpjpe


def test_rotation_templates_on_the_failing_groups_are_as_close_to_the_truth_as_the_paper_on_the_others(demo):
    manifest, _, results = demo
    failing = {f["group"] for f in manifest["correction_failures"]}
    assert len(failing) == 2
    error = {}
    for entry in manifest["groups"]:
        result = results[entry["path"]]
        truth = truth_motion(entry, result)
        error[entry["path"]] = {m: aligned_to_truth(result, m, truth) for m in ALL.methods}
    clean = [p for p in error if p not in failing]
    for paper, rotation in (("la", "la-rot"), ("na", "na-rot")):
        worst_clean_paper = max(error[p][paper] for p in clean)
        for path in failing:
            assert error[path][rotation] <= worst_clean_paper, (path, rotation, error[path], worst_clean_paper)
            assert error[path][rotation] < error[path][paper], (path, rotation, error[path])


def test_the_demos_gimbal_flips_are_channel_failures_not_3d_ones(demo):
    """Near gimbal lock the two Euler branches averaged channel by channel still give nearly the
    pose (the outer angles move together): LA's flipped thigh is a few degrees from the truth, so
    the 3D rule rightly stays silent, while the channel rules find every injected failure."""
    manifest, _, results = demo
    failures = {(f["group"], f["channel"]) for f in manifest["correction_failures"]}
    flagged = {(p, c) for p, r in results.items() for c in r.flagged_channels()}
    assert failures <= flagged
    assert not [f for r in results.values() for f in r.flags if f.kind == "geodesic_3d"]
    for entry in manifest["groups"]:
        joints = {c.split(".")[0] for g, c in failures if g == entry["path"]}
        result = results[entry["path"]]
        for joint in joints:
            order = [f"{joint}.{a}" for a in ("Rz", "Ry", "Rx")]
            truth = Rotation.from_euler("ZYX", np.stack([entry["truth"][c] for c in order], 1), degrees=True)
            la = Rotation.from_euler("ZYX", np.stack([result.curves["la"][c] for c in order], 1), degrees=True)
            angle = np.degrees((truth.inv() * la).magnitude())
            assert angle.mean() < 5.0, (entry["path"], joint, angle.mean())


INJECTED = {  # a joint far from gimbal lock (|Ry| < 25° throughout) in every group
    "blocks/gedan_barai_left": "RightArm",
    "kicks/mae_geri_right": "LeftForearm",
    "kicks/mawashi_geri_right": "RightLeg",
    "kicks/yoko_geri_left": "LeftArm",
    "punches/tsuki_right": "Chest",
    "stances/kiba_dachi": "LeftLeg",
}


def with_other_branch(group, joint: str, recordings=(2, 5, 7)) -> GroupInput:
    """The group with the middle half of three recordings (never the reference) rewritten on the
    other Euler branch of ``joint``: the same poses, which Alg. 2/3 cannot unwrap."""
    records = list(group.recordings)
    skeleton = records[0].skeleton
    columns = [skeleton.channel_index(f"{joint}.{a}") for a in ("Rz", "Ry", "Rx")]
    for k in recordings:
        motion = records[k].motion.copy()
        stretch = slice(len(motion) // 4, 3 * len(motion) // 4)
        motion[stretch][:, columns] = other_euler_branch(motion[stretch][:, columns])
        records[k] = records[k].with_motion(motion)
    return GroupInput.from_recordings(records, group.path)


def test_the_3d_rule_finds_every_3d_failure_injected_into_the_demo(demo):
    manifest, groups, _ = demo
    assert sorted(INJECTED) == sorted(g["path"] for g in manifest["groups"])
    for path, joint in INJECTED.items():
        result = average_group(with_other_branch(groups[path], joint))
        found = {f.channel.split(".")[0] for f in result.flags if f.kind == "geodesic_3d"}
        assert found == {joint}, (path, found)
        flag = next(f for f in result.flags if f.kind == "geodesic_3d")
        assert flag.method == "la" and flag.recordings and joint in flag.reason
        # the repair takes LA-rot's joint: LA's joint is then as far as LA-rot's from the recordings
        record = apply_edit(result, RotationJointEdit.on(result, joint))
        limit = result.parameters.geodesic_threshold
        assert record.before_3d["la"][joint].geodesic > record.after_3d["la"][joint].geodesic + limit

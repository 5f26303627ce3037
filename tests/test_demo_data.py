"""The demo dataset: deterministic, shaped like the suit's recordings, and its manifest tells the truth.

The truth is checked with the project's own preprocessing (SPEC §3) and LA (SPEC §4): every channel
group averages to its canonical curve except the ones the manifest says were made to fail, which
fail the way the paper's 7 wrongly corrected channel groups did.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mocap_studio.cli.main import main
from mocap_studio.core import demo_data
from mocap_studio.core.angles import CORRECTION_TOLERANCE, angular_difference, circular_mean
from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.dataset import load_group, scan_dataset
from mocap_studio.core.demo_data import (
    DEMO_VERSION,
    GENERATOR,
    MANIFEST_NAME,
    REPETITIONS,
    ensure_demo_dataset,
    other_euler_branch,
    write_demo_dataset,
)
from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.kinematics import forward_kinematics
from mocap_studio.core.la import fit_local_level
from mocap_studio.core.preprocessing import preprocess_channel, resample_motion

FEW_DEGREES = 5.0  # "within a few degrees" of the truth
FAR_OFF = 20.0  # a failed channel group's LA is at least this far from the truth (RMSD, eq. 6)


def manifest_of(root: Path) -> dict:
    return json.loads((root / MANIFEST_NAME).read_text(encoding="utf-8"))


def rmsd(template: np.ndarray, truth: np.ndarray) -> float:
    return float(np.sqrt(np.mean(angular_difference(template, truth) ** 2)))


def all_files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def demo_seed1(tmp_path_factory) -> Path:
    return write_demo_dataset(tmp_path_factory.mktemp("demo1") / "demo", seed=1)


@pytest.fixture(params=["seed0", "seed1"])
def demo_any(request, demo_dataset, demo_seed1) -> Path:
    return demo_dataset if request.param == "seed0" else demo_seed1


def group_channels(root: Path):
    """Per technique group: (manifest entry, {channel: ChannelStages}) on the common L-frame axis."""
    manifest = manifest_of(root)
    for entry in manifest["groups"]:
        group = load_group(root / entry["path"], root)
        assert not group.errors and not group.warnings
        skeleton = group.recordings[0].skeleton
        resampled = np.stack([resample_motion(r.motion, entry["frames"]) for r in group.recordings])
        stages = {
            channel: preprocess_channel(resampled[:, :, skeleton.channel_index(channel)]) for channel in entry["truth"]
        }
        yield entry, stages


# --- determinism and layout -------------------------------------------------------------------


def test_same_seed_same_bytes_in_every_file(tmp_path):
    first = all_files(write_demo_dataset(tmp_path / "a", seed=5))
    second = all_files(write_demo_dataset(tmp_path / "b", seed=5))
    assert list(first) == list(second)
    assert len(first) >= 5 * REPETITIONS + 1
    for name in first:
        assert first[name] == second[name], name


def test_different_seed_different_data(tmp_path, demo_dataset):
    other = all_files(write_demo_dataset(tmp_path / "other", seed=11))
    ours = all_files(demo_dataset)
    assert list(other) == list(ours)  # same layout
    recordings = [name for name in ours if name.endswith(".bvh")]
    assert all(other[name] != ours[name] for name in recordings)
    assert manifest_of(tmp_path / "other")["seed"] == 11 and manifest_of(demo_dataset)["seed"] == 0


def test_layout_groups_and_manifest(demo_dataset):
    manifest = manifest_of(demo_dataset)
    assert manifest["generator"] == GENERATOR and manifest["version"] == DEMO_VERSION
    paths = [g["path"] for g in manifest["groups"]]
    assert len(paths) >= 5
    for kind in ("kicks/", "punches/", "blocks/", "stances/"):
        assert any(p.startswith(kind) for p in paths), kind
    assert all("/" in p for p in paths)  # nested folders, so the dataset is a tree
    dataset = scan_dataset(demo_dataset)
    assert sorted(g.path for g in dataset.groups) == sorted(paths)
    for group in dataset.groups:
        assert [f.name for f in group.files] == [f"sample{k}.bvh" for k in range(REPETITIONS)]
        assert not group.errors and not group.warnings
        assert all(r.frame_time == 0.01 and not r.warnings for r in group.recordings)
    for entry in manifest["groups"]:
        files = [r["file"] for r in entry["recordings"]]
        assert files == [f"sample{k}.bvh" for k in range(REPETITIONS)]
        assert set(entry["truth"]) == set(read_bvh(demo_dataset / entry["path"] / "sample0.bvh").skeleton.rotation_channel_names)
        assert all(len(curve) == entry["frames"] for curve in entry["truth"].values())


def test_file_header_is_the_suits(demo_dataset):
    text = (demo_dataset / "kicks" / "mae_geri_right" / "sample0.bvh").read_text()
    assert "Frame Time: 0.01\n" in text
    assert "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation" in text
    assert text.count("CHANNELS 3 Zrotation Yrotation Xrotation") == 19
    assert text.count("End Site") == 1
    skeleton = read_bvh(demo_dataset / "kicks" / "mae_geri_right" / "sample0.bvh").skeleton
    assert len(skeleton.joints) == 20
    assert [len(j.end_sites) for j in skeleton.joints if j.end_sites] == [1]
    assert skeleton.joints[skeleton.joint_index("Head")].end_sites


def test_skeleton_equals_the_real_recordings(shared_data, demo_dataset):
    real = read_bvh(shared_data / "shorin_ryu" / "session1" / "mae_geri_right" / "sample0.bvh").skeleton
    ours = read_bvh(demo_dataset / "kicks" / "mae_geri_right" / "sample0.bvh").skeleton
    assert ours.joint_names == real.joint_names
    assert real.first_difference(ours) is None  # hierarchy, channel order, End Sites
    np.testing.assert_allclose(ours.offsets, real.offsets, atol=1e-6)
    for a, b in zip(ours.joints, real.joints):
        np.testing.assert_allclose(np.array(a.end_sites), np.array(b.end_sites), atol=1e-6)


def test_durations_within_15_percent_and_warps_differ(demo_any):
    for entry in manifest_of(demo_any)["groups"]:
        frames = np.array([r["frames"] for r in entry["recordings"]])
        nominal = entry["nominal_frames"]
        assert 100 <= nominal <= 200
        assert np.all(np.abs(frames / nominal - 1.0) <= 0.15), (entry["path"], frames)
        assert entry["frames"] == frames.max()
        assert len(set(frames.tolist())) > 1
        for recording in entry["recordings"]:
            frames_on_disk = read_bvh(demo_any / entry["path"] / recording["file"]).frames
            assert frames_on_disk == recording["frames"]
        warps = np.array([r["time_warp"] for r in entry["recordings"]])
        assert np.all(np.abs(warps).sum(axis=1) < 1.0)  # w' = 1 + Σ a_j cos(jπv) > 0: monotone
        assert np.ptp(warps, axis=0).min() > 0.01  # nonlinear and different per repetition


def test_time_warp_is_smooth_monotone_and_fixes_the_ends():
    u = demo_data.time_warp(151, (0.08, -0.06))
    assert u[0] == 0.0 and u[-1] == pytest.approx(1.0)
    assert np.all(np.diff(u) > 0)
    assert np.abs(u - np.linspace(0, 1, 151)).max() > 0.01  # not the identity


# --- the angle-correction behaviour the manifest promises -------------------------------------


def test_hips_yaw_crosses_180_and_correction_repairs_it(demo_any):
    crossing = [(entry, stages) for entry, stages in group_channels(demo_any) if "Hips.Rz" in entry["channels_crossing_180"]]
    assert crossing, "no group whose Hips.Rz crosses ±180"
    for entry, stages in crossing:
        hips = stages["Hips.Rz"]
        wraps = np.abs(np.diff(hips.raw, axis=1)).max(axis=1)
        assert np.all(wraps > 300), "every repetition's file jumps across ±180"
        assert np.abs(np.diff(hips.rescaled, axis=1)).max() < CORRECTION_TOLERANCE
        truth = np.array(entry["truth"]["Hips.Rz"])
        assert rmsd(hips.rescaled.mean(axis=0), truth) < FEW_DEGREES
        assert rmsd(fit_local_level(hips.rescaled.T).mean, truth) < FEW_DEGREES


def test_injected_failures_fail_and_every_other_channel_group_passes(demo_any):
    manifest = manifest_of(demo_any)
    failures = {(f["group"], f["channel"]): f for f in manifest["correction_failures"]}
    assert len(failures) >= 2
    passed = failed = 0
    for entry, stages in group_channels(demo_any):
        for channel, stage in stages.items():
            truth = np.array(entry["truth"][channel])
            la = fit_local_level(stage.rescaled.T).mean
            plain = stage.rescaled.mean(axis=0)
            where = f"{entry['path']} {channel}"
            if (entry["path"], channel) in failures:
                assert rmsd(la, truth) > FAR_OFF, where
                assert rmsd(plain, truth) > FAR_OFF, where
                # LCAC's input: the circular mean of sin/cos of the raw angles finds the majority branch
                assert rmsd(circular_mean(stage.raw, axis=0), truth) < FEW_DEGREES, where
                failed += 1
            else:
                assert rmsd(la, truth) < FEW_DEGREES, where
                assert rmsd(plain, truth) < FEW_DEGREES, where
                assert np.abs(np.diff(stage.rescaled, axis=1)).max() <= CORRECTION_TOLERANCE, where
                assert np.abs(stage.rescaled - np.median(stage.rescaled, axis=0)).max() <= 180.0, where
                passed += 1
    assert failed == len(failures)
    assert passed >= 5 * 57


def test_failures_are_a_minority_never_the_reference(demo_any):
    manifest = manifest_of(demo_any)
    for failure in manifest["correction_failures"]:
        entry = next(g for g in manifest["groups"] if g["path"] == failure["group"])
        flipped = [r["file"] for r in entry["recordings"] if r["flipped_frames"]]
        assert failure["recordings"] == flipped
        assert 3 <= len(flipped) <= 4 and "sample0.bvh" not in flipped
        assert "gimbal flip" in failure["mechanism"]


def test_gimbal_flip_keeps_the_pose_and_is_undone_by_the_other_branch(demo_any):
    manifest = manifest_of(demo_any)
    checked = 0
    for failure in manifest["correction_failures"]:
        joint = failure["channel"].split(".")[0]
        entry = next(g for g in manifest["groups"] if g["path"] == failure["group"])
        for info in entry["recordings"]:
            if not info["flipped_frames"]:
                continue
            recording = read_bvh(demo_any / entry["path"] / info["file"])
            start, stop = info["flipped_frames"]
            assert 0 < start < stop < recording.frames
            columns = [recording.skeleton.channel_index(f"{joint}.{axis}") for axis in ("Rz", "Ry", "Rx")]
            unflipped = recording.motion.copy()
            for column, values in zip(columns, other_euler_branch(*(unflipped[start:stop, c] for c in columns))):
                unflipped[start:stop, column] = values
            # same pose, frame by frame, for every joint and End Site
            np.testing.assert_allclose(
                forward_kinematics(recording.skeleton, recording.motion).positions,
                forward_kinematics(recording.skeleton, unflipped).positions,
                atol=1e-9,
            )
            # the file jumps by ~180 into and out of the segment; the other branch is continuous there
            for column in (columns[0], columns[2]):
                for edge in (start, stop):
                    written = angular_difference(recording.motion[edge, column], recording.motion[edge - 1, column])
                    restored = angular_difference(unflipped[edge, column], unflipped[edge - 1, column])
                    assert written > 150 and restored < 30
            checked += 1
    assert checked >= 3


def test_engine_flags_exactly_the_injected_failures_and_lcac_repairs_them(demo_dataset):
    from mocap_studio.core.edits import LcacEdit, apply_edit
    from mocap_studio.core.engine import average_group

    manifest = manifest_of(demo_dataset)
    injected = {(f["group"], f["channel"]) for f in manifest["correction_failures"]}
    truths = {g["path"]: g["truth"] for g in manifest["groups"]}
    flagged = set()
    for group in scan_dataset(demo_dataset).groups:
        result = average_group(group)
        flagged |= {(group.path, flag.channel) for flag in result.flags}
        for path, channel in sorted(injected):
            if path != group.path:
                continue
            truth = np.array(truths[path][channel])
            assert rmsd(result.curves["la"][channel], truth) > FAR_OFF
            apply_edit(result, LcacEdit.on(result, channel))
            assert rmsd(result.curves["la"][channel], truth) < FEW_DEGREES, (path, channel)
    assert flagged == injected


# --- the technique looks like itself in 3D ------------------------------------------------------


def positions(root: Path, path: str, file: str = "sample0.bvh") -> dict[str, np.ndarray]:
    recording = read_bvh(root / path / file)
    pose = forward_kinematics(recording.skeleton, recording.motion)
    return {name: pose.positions[:, i] for i, name in enumerate(pose.names)}


def test_front_kick_lifts_and_extends_the_leg(demo_dataset):
    p = positions(demo_dataset, "kicks/mae_geri_right")
    foot, hips = p["RightFoot"], p["Hips"]
    peak = np.argmax(foot[:, 1])
    assert foot[peak, 1] - foot[0, 1] > 50  # the ankle rises above knee height
    assert foot[peak, 2] - hips[peak, 2] > 60  # forward (the suit faces +Z)
    thigh_to_ankle = np.linalg.norm(foot[peak] - p["RightThigh"][peak])
    assert thigh_to_ankle > 0.95 * (42.358652 + 39.357303)  # the knee is straight at the peak
    assert np.ptp(p["LeftFoot"][:, 1]) < 5  # the standing foot stays on the floor
    for hand in ("LeftHand", "RightHand"):  # guard: fists in front of the chest
        assert np.all(p[hand][:, 2] - p["Chest"][:, 2] > 15)


def test_side_kick_goes_sideways_at_hip_height(demo_dataset):
    p = positions(demo_dataset, "kicks/yoko_geri_left")
    foot, hips = p["LeftFoot"], p["Hips"]
    horizontal = np.linalg.norm((foot - hips)[:, [0, 2]], axis=1)
    peak = np.argmax(horizontal)
    assert horizontal[peak] > 70 and foot[peak, 1] > hips[peak, 1] - 15
    assert foot[peak, 0] < -40  # facing the back (−Z), the body's left is −X
    assert np.ptp(p["RightFoot"][:, 1]) < 5


def test_roundhouse_kick_swings_the_straight_leg_up_around_the_turned_hips(demo_dataset):
    p = positions(demo_dataset, "kicks/mawashi_geri_right")
    foot, hips = p["RightFoot"], p["Hips"]
    peak = np.argmax(foot[:, 1])
    assert foot[peak, 1] > hips[peak, 1] - 10  # the ankle at hip height
    assert np.linalg.norm(foot[peak] - p["RightThigh"][peak]) > 0.95 * (42.358652 + 39.357303)
    assert np.ptp(p["LeftFoot"][:, 1]) < 5


def test_punch_extends_the_arm_and_pulls_the_other_back(demo_dataset):
    p = positions(demo_dataset, "punches/tsuki_right")
    reach = np.linalg.norm(p["RightHand"] - p["RightArm"], axis=1)
    impact = np.argmax(reach)
    assert reach[impact] > 0.97 * (25.771955 + 25.197169) and reach[0] < 0.75 * reach[impact]
    assert p["RightHand"][impact, 2] - p["Chest"][impact, 2] > 40
    assert abs(p["RightHand"][impact, 1] - p["RightArm"][impact, 1]) < 12  # at shoulder height
    assert p["LeftHand"][impact, 2] - p["Chest"][impact, 2] < p["LeftHand"][0, 2] - p["Chest"][0, 2] - 30


def test_block_sweeps_the_forearm_from_the_ear_down_past_the_thigh(demo_dataset):
    p = positions(demo_dataset, "blocks/gedan_barai_left")
    hand = p["LeftHand"]
    high, low = np.argmax(hand[:, 1]), np.argmin(hand[:, 1])
    assert high < low
    assert hand[high, 1] > p["LeftArm"][high, 1] + 5  # wound up above the shoulder
    assert hand[low, 1] < p["Chest"][low, 1] - 25  # swept down
    assert hand[low, 0] - p["Hips"][low, 0] > 20  # to the left, outside the thigh


def test_stance_lowers_the_hips_and_keeps_the_feet_down(demo_dataset):
    p = positions(demo_dataset, "stances/kiba_dachi")
    assert p["Hips"][0, 1] - p["Hips"][:, 1].min() > 15
    for foot in ("LeftFoot", "RightFoot"):
        assert np.ptp(p[foot][:, 1]) < 10
    width = np.abs(p["LeftFoot"][:, 0] - p["RightFoot"][:, 0])
    assert width[-1] - width[0] > 40


# --- writing, refusing, caching, CLI ------------------------------------------------------------


def test_refuses_a_folder_that_is_not_a_demo_dataset(tmp_path):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    with pytest.raises(MocapInputError, match="not a demo dataset"):
        write_demo_dataset(foreign)
    assert [p.name for p in foreign.iterdir()] == ["notes.txt"]
    (tmp_path / "file").write_text("x")
    with pytest.raises(MocapInputError, match="not a folder"):
        write_demo_dataset(tmp_path / "file")
    with pytest.raises(MocapInputError, match="cannot write"):
        write_demo_dataset(tmp_path / "file" / "demo")
    with pytest.raises(MocapInputError, match="seed"):
        write_demo_dataset(tmp_path / "new", seed=-1)


def test_replaces_a_previous_demo_dataset_and_leaves_no_temporary_folder(tmp_path):
    out = write_demo_dataset(tmp_path / "demo", seed=2)
    (out / "kicks" / "stale.bvh").write_text("from an older run")
    write_demo_dataset(out, seed=3)
    assert manifest_of(out)["seed"] == 3
    assert not (out / "kicks" / "stale.bvh").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["demo"]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert manifest_of(write_demo_dataset(empty, seed=2))["seed"] == 2


def test_an_interrupted_run_leaves_no_half_dataset(tmp_path, monkeypatch):
    written = []
    real_write = demo_data._write_file

    def failing_write(path, data):
        if len(written) == 12:
            raise OSError(28, "No space left on device", str(path))
        written.append(path)
        real_write(path, data)

    monkeypatch.setattr(demo_data, "_write_file", failing_write)
    with pytest.raises(MocapInputError, match="No space left"):
        write_demo_dataset(tmp_path / "demo")
    assert list(tmp_path.iterdir()) == []
    monkeypatch.setattr(demo_data, "_write_file", real_write)
    previous = all_files(write_demo_dataset(tmp_path / "demo", seed=4))
    written.clear()
    monkeypatch.setattr(demo_data, "_write_file", failing_write)
    with pytest.raises(MocapInputError):
        write_demo_dataset(tmp_path / "demo", seed=5)
    assert all_files(tmp_path / "demo") == previous  # the old dataset, whole
    assert [p.name for p in tmp_path.iterdir()] == ["demo"]


def test_ensure_demo_dataset_uses_the_cache_folder_and_generates_only_when_missing(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    folder = ensure_demo_dataset(seed=0)
    assert folder == tmp_path / "cache" / "mocap-studio" / f"demo-v{DEMO_VERSION}-seed0"
    manifest = folder / MANIFEST_NAME
    stamp = manifest.stat().st_mtime_ns
    assert ensure_demo_dataset(seed=0) == folder and manifest.stat().st_mtime_ns == stamp
    (folder / "punches" / "tsuki_right" / "sample4.bvh").unlink()
    ensure_demo_dataset(seed=0)
    assert (folder / "punches" / "tsuki_right" / "sample4.bvh").is_file()
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert demo_data.demo_cache_folder(7) == tmp_path / "home" / ".cache" / "mocap-studio" / f"demo-v{DEMO_VERSION}-seed7"


def test_cli_writes_and_info_reads_it(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo-data", str(out), "--seed", "2"]) == 0
    printed = capsys.readouterr().out
    assert re.search(r"wrote ([5-9]|\d\d) technique groups × 10 recordings", printed)
    assert str(out / MANIFEST_NAME) in printed
    assert main(["info", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert len(summary["groups"]) >= 5
    for group in summary["groups"]:
        assert len(group["recordings"]) == 10 and not group["errors"] and not group["warnings"]
        assert all(r["frame_time"] == 0.01 for r in group["recordings"])


def test_cli_refusal_is_one_line_and_exit_2(tmp_path, capsys):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    assert main(["demo-data", str(foreign)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(foreign) in err and "Traceback" not in err


def test_generator_does_not_load_qt():
    code = "import sys, mocap_studio.core.demo_data, mocap_studio.cli.demo_data; print('PySide6' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "False"

"""What the demo generator writes: deterministic files shaped like the suit's recordings, a
manifest that tells the truth about them, and the techniques looking like themselves in 3D.

How the engine does on this data (accuracy against the truth, flagging, LCAC) is
tests/test_demo_accuracy.py.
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
from mocap_studio.core.angles import angular_difference, circular_mean, wrap
from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.dataset import scan_dataset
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
from support import naive
from support.demo import manifest_of, rmsd

FEW_DEGREES = 5.0  # "within a few degrees" of the truth


def all_files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def raw_channel(root: Path, entry: dict, channel: str) -> np.ndarray:
    """(K, L) values of one channel as the files hold them, on the group's common L-frame axis."""
    rows = []
    for info in entry["recordings"]:
        recording = read_bvh(root / entry["path"] / info["file"])
        rows.append(naive.resample(list(recording.channel(channel)), entry["frames"]))
    return np.array(rows)


# --- determinism and layout -------------------------------------------------------------------


@pytest.mark.slow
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
        assert set(entry["truth"]) == set(
            read_bvh(demo_dataset / entry["path"] / "sample0.bvh").skeleton.rotation_channel_names
        )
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


def test_hips_yaw_crosses_180_in_the_truth_and_wraps_in_the_files(demo_any):
    manifest = manifest_of(demo_any)
    crossing = [entry for entry in manifest["groups"] if "Hips.Rz" in entry["channels_crossing_180"]]
    assert crossing, "no group whose Hips.Rz crosses ±180"
    for entry in crossing:
        truth = np.array(entry["truth"]["Hips.Rz"])
        assert truth.min() < 180.0 < truth.max() and np.abs(np.diff(truth)).max() < 30  # continuous
        raw = raw_channel(demo_any, entry, "Hips.Rz")
        assert np.all((raw >= -180.0) & (raw < 180.0))
        assert np.all(np.abs(np.diff(raw, axis=1)).max(axis=1) > 300), "every repetition's file jumps across ±180"


def test_injected_failures_are_a_minority_branch(demo_any):
    """Where a gimbal flip was injected, the recordings still agree on the rotation: the circular
    mean of the raw angles (LCAC's sin/cos view) lies on the truth."""
    manifest = manifest_of(demo_any)
    assert len(manifest["correction_failures"]) >= 2
    for failure in manifest["correction_failures"]:
        entry = next(g for g in manifest["groups"] if g["path"] == failure["group"])
        raw = raw_channel(demo_any, entry, failure["channel"])
        assert rmsd(circular_mean(raw, axis=0), entry["truth"][failure["channel"]]) < FEW_DEGREES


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


# --- the technique errors the manifest promises ---------------------------------------------------


def truth_at(entry: dict, channel: str, u) -> np.ndarray:
    """The manifest's true curve of a channel at canonical phases u (linear between its samples)."""
    return np.interp(u, np.linspace(0.0, 1.0, entry["frames"]), entry["truth"][channel])


def held_errors(root: Path):
    """(group entry, error, the file's entry, the recording, its canonical phases) per repetition
    holding a technique error."""
    for entry in manifest_of(root)["groups"]:
        for error in entry["technique_errors"]:
            for held in error["recordings"]:
                info = next(r for r in entry["recordings"] if r["file"] == held["file"])
                recording = read_bvh(root / entry["path"] / held["file"])
                yield entry, error, held, recording, demo_data.time_warp(recording.frames, tuple(info["time_warp"]))


def test_technique_errors_are_in_the_files_where_the_manifest_says(demo_dataset):
    """A bend is ``amount`` degrees on its channel at the middle of its stretch and nothing before
    it; a late joint follows the truth delayed by up to ``amount`` seconds, and is off by more
    than the noise when read on time."""
    found = [(error["kind"], held["file"]) for _, error, held, _, _ in held_errors(demo_dataset)]
    assert {kind for kind, _ in found} == {"bend", "late"} and len(found) >= 3
    assert "sample0.bvh" not in {file for _, file in found}  # never the reference
    noise = 2.0 + 3 * 0.8  # the largest offset plus three standard deviations of the worst noise
    for entry, error, held, recording, u in held_errors(demo_dataset):
        start, stop = held["frames"]
        assert np.all((u[start:stop] > error["stretch_u"][0]) & (u[start:stop] < error["stretch_u"][1]))
        assert u[start - 1] <= error["stretch_u"][0] and u[stop] >= error["stretch_u"][1]
        assert held["seconds"] == pytest.approx([start * 0.01, (stop - 1) * 0.01])
        if error["kind"] == "bend":
            channel = error["channel"]
            written = wrap(recording.channel(channel) - truth_at(entry, channel, u))  # signed
            middle = int(np.argmin(np.abs(u - np.mean(error["stretch_u"]))))
            assert abs(written[middle] - error["amount"]) < noise
            assert np.abs(written[:start]).max() < noise
            continue
        t = np.linspace(0.0, 1.0, recording.frames) * (recording.frames - 1) * 0.01
        profile = np.where(
            (u > error["stretch_u"][0]) & (u < error["stretch_u"][1]),
            np.sin(np.pi * (u - error["stretch_u"][0]) / np.ptp(error["stretch_u"])) ** 2,
            0.0,
        )
        late_u = np.interp(t - error["amount"] * profile, t, u)  # the phase the on-time body had then
        for axis in ("Rz", "Ry", "Rx"):
            channel = f"{error['joint']}.{axis}"
            assert angular_difference(recording.channel(channel), truth_at(entry, channel, late_u)).max() < noise
        on_time = [
            angular_difference(
                recording.channel(f"{error['joint']}.{axis}"), truth_at(entry, f"{error['joint']}.{axis}", u)
            )
            for axis in ("Rz", "Ry", "Rx")
        ]
        assert max(d[start:stop].max() for d in on_time) > 2 * noise


def test_the_front_kicks_lean_is_further_back(demo_dataset):
    """The words the manifest gives a bend are the anatomy: the head goes back (−Z: the front
    kick faces +Z) against the truth at the same phase."""
    checked = 0
    for entry, error, _, recording, u in held_errors(demo_dataset):
        if error["kind"] != "bend":
            continue
        assert entry["path"] == "kicks/mae_geri_right" and error["words"] == "further back"
        middle = int(np.argmin(np.abs(u - np.mean(error["stretch_u"]))))
        written = recording.motion[middle : middle + 1]
        truth = written.copy()
        for channel in entry["truth"]:
            truth[0, recording.skeleton.channel_index(channel)] = truth_at(entry, channel, u[middle])
        names = recording.skeleton.joint_names
        lean = []
        for motion in (written, truth):
            p = forward_kinematics(recording.skeleton, motion).positions[0]
            lean.append(p[names.index("Head"), 2] - p[names.index("Hips"), 2])
        assert lean[0] < lean[1] - 10.0
        checked += 1
    assert checked == 2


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


@pytest.mark.slow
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


@pytest.mark.slow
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


@pytest.mark.slow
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


@pytest.mark.slow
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
    assert (
        demo_data.demo_cache_folder(7) == tmp_path / "home" / ".cache" / "mocap-studio" / f"demo-v{DEMO_VERSION}-seed7"
    )


@pytest.mark.slow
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


@pytest.mark.slow
def test_generator_does_not_load_qt():
    code = "import sys, mocap_studio.core.demo_data, mocap_studio.cli.demo_data; print('PySide6' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "False"

"""Dataset tree: groups, validation with the first difference, duplicates, unreadable files."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from mocap_studio.core.dataset import load_group, scan_dataset

from bvh_samples import MALFORMED, VALID


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def other_motion(shift: float) -> str:
    head, motion = VALID.split("Frame Time: 0.02\n")
    rows = [" ".join(str(float(v) + shift) for v in line.split()) for line in motion.strip().splitlines()]
    return head + "Frame Time: 0.02\n" + "\n".join(rows) + "\n"


def test_tree_of_groups_with_errors_and_warnings(tmp_path):
    write(tmp_path / "kicks" / "mae" / "sample0.bvh", VALID)
    write(tmp_path / "kicks" / "mae" / "sample1.bvh", other_motion(1))
    write(tmp_path / "kicks" / "mae" / "sample10.bvh", VALID)  # duplicate of sample0
    write(tmp_path / "kicks" / "mae" / "sample2.bvh", MALFORMED["non-numeric value"])
    write(tmp_path / "kicks" / "mae" / "sample3.bvh", VALID.replace("JOINT Leg", "JOINT Arm"))
    write(tmp_path / "punches" / "tsuki" / "a.bvh", VALID)
    write(tmp_path / "notes" / "readme.txt", "not a recording")
    dataset = scan_dataset(tmp_path)
    assert [g.path for g in dataset.groups] == ["kicks/mae", "punches/tsuki"]
    mae = dataset.groups[0]
    assert [r.source.name for r in mae.recordings] == ["sample0.bvh", "sample1.bvh", "sample10.bvh"]
    errors = {e.file: e for e in mae.errors}
    assert errors["kicks/mae/sample2.bvh"].line is not None and "'two'" in errors["kicks/mae/sample2.bvh"].message
    assert "joint 3 is 'Arm', expected 'Leg'" in errors["kicks/mae/sample3.bvh"].message
    assert any("sample10.bvh" in w and "sample0.bvh" in w for w in mae.warnings)


def test_group_folder_itself(tmp_path):
    write(tmp_path / "sample0.bvh", VALID)
    group = load_group(tmp_path)
    assert group.path == "." and len(group.recordings) == 1


@pytest.mark.real_data
def test_info_json_on_real_session(real_session1):
    proc = subprocess.run(
        [sys.executable, "-m", "mocap_studio", "info", str(real_session1), "--json"], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["root"] == str(real_session1)
    assert len(data["groups"]) == 12
    for group in data["groups"]:
        assert len(group["recordings"]) == 10 and group["errors"] == []
        for r in group["recordings"]:
            assert r["frame_time"] == 0.01 and r["frames"] > 0 and r["warnings"]
            assert r["file"].startswith(group["path"] + "/")
    mae = next(g for g in data["groups"] if g["path"] == "mae_geri_left")
    assert any("sample9.bvh" in w and "sample0.bvh" in w for w in mae["warnings"])
    others = [g for g in data["groups"] if g["path"] != "mae_geri_left"]
    assert all(g["warnings"] == [] for g in others)


def test_info_json_on_a_file(tmp_path):
    write(tmp_path / "a.bvh", VALID)
    proc = subprocess.run([sys.executable, "-m", "mocap_studio", "info", str(tmp_path / "a.bvh"), "--json"], capture_output=True, text=True)
    data = json.loads(proc.stdout)
    assert set(data) == {"file", "frames", "frame_time", "joints", "channels", "warnings"}
    assert data["joints"] == ["Hips", "Chest", "Leg"] and data["frames"] == 3


def test_info_on_missing_path_is_one_line_exit_2(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "mocap_studio", "info", str(tmp_path / "nope")], capture_output=True, text=True)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr

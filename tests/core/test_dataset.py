"""Dataset tree: groups, validation with the first difference, duplicates, unreadable files."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mocap_studio.core.dataset import dataset_summary, load_group, scan_dataset
from support.bvh_samples import MALFORMED, VALID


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


def test_takes_are_listed_apart_and_are_no_recording_of_their_folder(tmp_path):
    write(tmp_path / "kicks" / "mae" / "sample0.bvh", VALID)
    write(tmp_path / "kicks" / "mae.take.bvh", VALID)  # beside the group: the folder holds no recording
    write(tmp_path / "kicks" / "mae" / "again.TAKE.bvh", VALID)  # in it: not one of its recordings
    write(tmp_path / "sessions" / "b2.take.bvh", VALID)
    write(tmp_path / "sessions" / "b10.take.bvh", VALID)
    dataset = scan_dataset(tmp_path)
    assert [g.path for g in dataset.groups] == ["kicks/mae"]
    assert [r.source.name for r in dataset.groups[0].recordings] == ["sample0.bvh"]
    assert [p.relative_to(tmp_path).as_posix() for p in dataset.takes] == [
        "kicks/mae.take.bvh",
        "kicks/mae/again.TAKE.bvh",
        "sessions/b2.take.bvh",
        "sessions/b10.take.bvh",
    ]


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
    proc = subprocess.run(
        [sys.executable, "-m", "mocap_studio", "info", str(tmp_path / "a.bvh"), "--json"],
        capture_output=True,
        text=True,
    )
    data = json.loads(proc.stdout)
    assert set(data) == {"file", "frames", "frame_time", "joints", "channels", "warnings"}
    assert data["joints"] == ["Hips", "Chest", "Leg"] and data["frames"] == 3


def test_info_on_missing_path_is_one_line_exit_2(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "mocap_studio", "info", str(tmp_path / "nope")], capture_output=True, text=True
    )
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr


def test_a_symlinked_group_folder_is_followed_and_a_cycle_is_listed_not_walked(tmp_path):
    elsewhere = tmp_path / "elsewhere" / "kick"
    write(elsewhere / "s0.bvh", VALID)
    write(elsewhere / "s1.bvh", other_motion(1))
    root = tmp_path / "data"
    write(root / "punch" / "p0.bvh", VALID)
    (root / "linked kick").symlink_to(elsewhere, target_is_directory=True)
    (root / "punch" / "again").symlink_to(root / "punch", target_is_directory=True)  # a cycle
    (root / "alias").symlink_to(root / "punch", target_is_directory=True)  # the same folder twice
    dataset = scan_dataset(root)
    assert [g.path for g in dataset.groups] == ["linked kick", "punch"]
    assert [r.source.name for r in dataset.group("linked kick").recordings] == ["s0.bvh", "s1.bvh"]
    skipped = {s.file: s.message for s in dataset.skipped}
    assert set(skipped) == {"alias", "punch/again"}
    assert all("'punch'" in message for message in skipped.values())
    summary = dataset_summary(dataset)
    assert {s["file"] for s in summary["skipped"]} == {"alias", "punch/again"}


def test_the_real_folder_wins_over_a_link_to_it_whatever_the_order(tmp_path):
    write(tmp_path / "zz real" / "s0.bvh", VALID)
    (tmp_path / "aa link").symlink_to(tmp_path / "zz real", target_is_directory=True)
    dataset = scan_dataset(tmp_path)
    assert [g.path for g in dataset.groups] == ["zz real"]
    assert [s.file for s in dataset.skipped] == ["aa link"]


def test_a_dangling_bvh_link_is_listed_as_an_error_of_its_group(tmp_path):
    write(tmp_path / "g" / "s0.bvh", VALID)
    write(tmp_path / "g" / "s1.bvh", other_motion(1))
    (tmp_path / "g" / "s2.bvh").symlink_to(tmp_path / "gone" / "s2.bvh")
    (tmp_path / "only links").mkdir()
    (tmp_path / "only links" / "x.bvh").symlink_to(tmp_path / "nowhere.bvh")
    dataset = scan_dataset(tmp_path)
    assert [g.path for g in dataset.groups] == ["g", "only links"]
    group = dataset.group("g")
    assert [r.source.name for r in group.recordings] == ["s0.bvh", "s1.bvh"]
    assert [f.name for f in group.files] == ["s0.bvh", "s1.bvh", "s2.bvh"]
    (error,) = group.errors
    assert error.file == "g/s2.bvh" and "broken link" in error.message and "gone" in error.message
    assert dataset.group("only links").errors[0].file == "only links/x.bvh"


def _non_utf8_dataset(tmp_path):
    root = os.fsdecode(os.fsencode(tmp_path) + b"/data\xe9set")
    group = os.path.join(root, os.fsdecode(b"caf\xe9 kick"))
    write(Path(group) / "s0.bvh", VALID)
    write(Path(group) / "s1.bvh", other_motion(1))
    write(Path(group) / os.fsdecode(b"s\xff2.bvh"), other_motion(2))
    write(Path(group) / "bad.bvh", MALFORMED["non-numeric value"])
    return Path(root)


def test_non_utf8_folder_and_file_names_are_shown_with_escaped_bytes(tmp_path):
    dataset = scan_dataset(_non_utf8_dataset(tmp_path))
    (group,) = dataset.groups
    assert group.path == "caf\\xe9 kick" and group.name == "caf\\xe9 kick"
    assert [group.relative(r.source) for r in group.recordings] == [
        "caf\\xe9 kick/s0.bvh",
        "caf\\xe9 kick/s1.bvh",
        "caf\\xe9 kick/s\\xff2.bvh",
    ]
    assert group.errors[0].file == "caf\\xe9 kick/bad.bvh"
    text = json.dumps(dataset_summary(dataset), ensure_ascii=False)
    text.encode("utf-8")  # no lone surrogate anywhere
    assert "data\\\\xe9set" in text
    assert dataset.group("caf\\xe9 kick") is group


@pytest.mark.slow
def test_non_utf8_dataset_scanned_listed_and_averaged_by_the_cli(tmp_path):
    root = _non_utf8_dataset(tmp_path)
    (root / "caf\udce9 kick" / "bad.bvh").unlink()
    env = {**os.environ, "PYTHONIOENCODING": "utf-8"}  # a strict stdout, as under most UTF-8 locales

    def cli(*args):
        proc = subprocess.run(
            [sys.executable, "-m", "mocap_studio", *args],
            capture_output=True,
            text=True,
            env=env,
            cwd=tmp_path,
            errors="replace",
        )
        assert "Traceback" not in proc.stderr, proc.stderr
        return proc

    assert cli("info", str(root)).returncode == 0
    assert "caf\\xe9 kick" in cli("info", str(root)).stdout
    assert json.loads(cli("info", str(root), "--json").stdout)["groups"][0]["path"] == "caf\\xe9 kick"
    proc = cli("info", str(root / "caf\udce9 kick" / "s\udcff2.bvh"))
    assert proc.returncode == 0 and "s\\xff2.bvh" in proc.stdout
    proc = cli("average", str(root), "--method", "la", "--out", "out", "--report", "r.json", "--quiet")
    assert proc.returncode == 0
    report = json.loads((tmp_path / "r.json").read_text(encoding="utf-8"))
    assert report["groups"][0]["path"] == "caf\\xe9 kick"
    assert (tmp_path / "out" / "caf\\xe9 kick" / "template_la.bvh").is_file()
    assert cli("evaluate", "r.json", "--figures", "figs").returncode == 0


@pytest.mark.slow
def test_average_one_value_of_1e100_fails_only_its_group_naming_file_line_and_channel(tmp_path, capsys):
    from mocap_studio.cli.main import main

    write(tmp_path / "data" / "a" / "s0.bvh", VALID)
    write(tmp_path / "data" / "a" / "s1.bvh", other_motion(1).replace("11.0 21.0", "1e100 21.0", 1))
    write(tmp_path / "data" / "b" / "s0.bvh", VALID)
    write(tmp_path / "data" / "b" / "s1.bvh", other_motion(1))
    out = tmp_path / "out"
    code = main(
        [
            "average",
            str(tmp_path / "data"),
            "--method",
            "both",
            "--out",
            str(out),
            "--report",
            str(tmp_path / "r.json"),
            "--quiet",
        ]
    )
    assert code == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert all(line.startswith("mocap-studio average: a: ") for line in lines)
    assert "a/s1.bvh:28" in lines[0] and "Hips.Rz" in lines[0] and "frame 0" in lines[0]
    assert (out / "b" / "template_la.bvh").is_file() and not (out / "a").exists()
    report = json.loads((tmp_path / "r.json").read_text())
    assert [g["path"] for g in report["groups"]] == ["a", "b"]


@pytest.mark.slow
def test_average_a_skeleton_nested_a_thousand_joints_deep(tmp_path, capsys):
    from mocap_studio.cli.main import main
    from mocap_studio.core.bvh import read_bvh
    from support.bvh_samples import nested_chain

    text = nested_chain(1000, frames=4)
    write(tmp_path / "deep" / "s0.bvh", text)
    lines = text.splitlines()
    lines[-1] = " ".join("7" for _ in lines[-1].split())
    write(tmp_path / "deep" / "s1.bvh", "\n".join(lines) + "\n")
    out = tmp_path / "out"
    assert main(["average", str(tmp_path / "deep"), "--method", "la", "--out", str(out), "--quiet"]) == 0
    assert len(read_bvh(out / "template_la.bvh").skeleton.joints) == 1000


# ---- names that are not UTF-8 through the CLI and the review tree ---------------------

STRICT_STDOUT = {**os.environ, "PYTHONIOENCODING": "utf-8"}


@pytest.mark.slow
def test_average_with_a_non_utf8_out_folder_prints_it(tmp_path):
    root = _non_utf8_dataset(tmp_path)
    (root / "caf\udce9 kick" / "bad.bvh").unlink()
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mocap_studio",
            "average",
            str(root),
            "--method",
            "la",
            "--out",
            os.fsdecode(b"out\xe9"),
        ],
        capture_output=True,
        text=True,
        errors="replace",
        env=STRICT_STDOUT,
        cwd=tmp_path,
    )
    assert proc.returncode == 0 and "Traceback" not in proc.stderr and "out\\xe9" in proc.stdout


def test_average_report_root_of_a_non_utf8_dataset_is_valid_unicode(tmp_path):
    from mocap_studio.cli.main import main

    root = _non_utf8_dataset(tmp_path)
    (root / "caf\udce9 kick" / "bad.bvh").unlink()
    assert (
        main(
            [
                "average",
                str(root),
                "--method",
                "la",
                "--out",
                str(tmp_path / "out"),
                "--report",
                str(tmp_path / "r.json"),
                "--quiet",
            ]
        )
        == 0
    )
    report = json.loads((tmp_path / "r.json").read_text(encoding="utf-8"))
    report["root"].encode("utf-8")


@pytest.mark.slow
def test_compare_non_utf8_file_names(tmp_path):
    root = _non_utf8_dataset(tmp_path)
    group = root / "caf\udce9 kick"
    proc = subprocess.run(
        [sys.executable, "-m", "mocap_studio", "compare", str(group / "s0.bvh"), str(group / "s\udcff2.bvh")],
        capture_output=True,
        text=True,
        errors="replace",
        env=STRICT_STDOUT,
    )
    assert proc.returncode == 0 and "Traceback" not in proc.stderr


def test_review_tree_names_of_a_non_utf8_dataset_are_valid_unicode(tmp_path):
    from mocap_studio.review.workspace import build_tree

    tree = build_tree(scan_dataset(_non_utf8_dataset(tmp_path)))
    for node in tree.walk():
        node.name.encode("utf-8")
        node.path.encode("utf-8")


@pytest.mark.slow
def test_info_text_lists_the_folders_not_scanned(tmp_path):
    write(tmp_path / "punch" / "p0.bvh", VALID)
    (tmp_path / "punch" / "again").symlink_to(tmp_path / "punch", target_is_directory=True)
    proc = subprocess.run([sys.executable, "-m", "mocap_studio", "info", str(tmp_path)], capture_output=True, text=True)
    assert proc.returncode == 0 and "punch/again" in proc.stdout


def test_review_tree_lists_the_folders_not_scanned(tmp_path):
    from mocap_studio.review.tree import build_tree

    write(tmp_path / "punch" / "p0.bvh", VALID)
    (tmp_path / "punch" / "again").symlink_to(tmp_path / "punch", target_is_directory=True)
    (tmp_path / "alias").symlink_to(tmp_path / "punch", target_is_directory=True)
    tree = build_tree(scan_dataset(tmp_path))
    skipped = {n.path: n for n in tree.walk() if n.kind == "skipped"}
    assert set(skipped) == {"alias", "punch/again"}
    assert skipped["punch/again"] in next(n for n in tree.walk() if n.kind == "group").children
    assert skipped["alias"] in tree.children and "already scanned" in skipped["alias"].errors[0]


# ---- the majority decides a group's skeleton and frame time --------------------------------------


def write_mixed_group(folder, takes=10, walks=2):
    """Ten takes of one skeleton and two of another, the two named first (``a_walk*``)."""
    for i in range(takes):
        write(folder / f"take{i}.bvh", other_motion(i))
    for i in range(walks):
        write(folder / f"a_walk{i}.bvh", other_motion(0.5 + i).replace("JOINT Leg", "JOINT Arm"))


def test_the_majority_skeleton_decides_and_the_outliers_are_named_in_one_line(tmp_path):
    write_mixed_group(tmp_path / "g")
    group = load_group(tmp_path / "g", tmp_path)
    assert sorted(r.source.name for r in group.recordings) == sorted(f"take{i}.bvh" for i in range(10))
    assert sorted(e.file for e in group.errors) == ["g/a_walk0.bvh", "g/a_walk1.bvh"]
    assert all("joint 3 is 'Arm', expected 'Leg'" in e.message and "10 of 12" in e.message for e in group.errors)
    (line,) = [w for w in group.warnings if "skeleton" in w]
    assert "2 of 12 recordings" in line and "g/a_walk0.bvh" in line and "g/a_walk1.bvh" in line
    assert "\n" not in line


def test_the_majority_frame_time_makes_the_template_and_the_outlier_is_named(tmp_path):
    from mocap_studio.core.bvh import write_bvh
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.group_input import GroupInput
    from mocap_studio.core.recording import Recording
    from support.review_datasets import small_skeleton, synthetic_recording

    rng = np.random.default_rng(0)
    skeleton = small_skeleton()
    for k in range(4):  # 1.4 s kicks at 100 Hz
        write_bvh(synthetic_recording(skeleton, 140 + k, rng), tmp_path / "g" / f"kick{k}.bvh")
    slow = synthetic_recording(skeleton, 42, rng)  # one 1.4 s kick at 30 Hz, listed first
    write_bvh(Recording(skeleton, 1 / 30, slow.motion), tmp_path / "g" / "a_30hz.bvh")
    group = load_group(tmp_path / "g", tmp_path)
    (line,) = [w for w in group.warnings if "frame time" in w]
    assert "1 of 5 recordings" in line and "g/a_30hz.bvh" in line and "100 Hz" in line
    group_input = GroupInput.from_group(group)
    assert {r.frame_time for r in group_input.recordings} == {0.01}
    result = average_group(group_input)
    assert result.frame_time == 0.01
    assert 1.3 < result.frames * result.frame_time < 1.5  # not a 4.7 s template of 1.4 s kicks


@pytest.mark.parametrize("value", ["1e300", "1e-320", "1e-9", "86400"])
def test_an_absurd_frame_time_is_refused_naming_file_and_line(tmp_path, value):
    from mocap_studio.core.bvh import read_bvh
    from mocap_studio.core.errors import BvhError

    path = tmp_path / "absurd.bvh"
    write(path, VALID.replace("Frame Time: 0.02", f"Frame Time: {value}"))
    with pytest.raises(BvhError) as caught:
        read_bvh(path)
    line = VALID.splitlines().index("Frame Time: 0.02") + 1
    assert caught.value.describe().startswith(f"{path}:{line}: Frame Time {value}")


def test_a_fifo_named_like_a_recording_is_an_error_of_its_group_not_a_hang(tmp_path):
    import threading

    write(tmp_path / "g" / "take0.bvh", VALID)
    write(tmp_path / "g" / "take1.bvh", other_motion(1))
    os.mkfifo(tmp_path / "g" / "take2.bvh")
    found = []
    thread = threading.Thread(target=lambda: found.append(scan_dataset(tmp_path)), daemon=True)
    thread.start()
    thread.join(30)
    assert not thread.is_alive(), "the scan blocked on the FIFO"
    (group,) = found[0].groups
    (error,) = group.errors
    assert error.file == "g/take2.bvh" and "not a regular file" in error.message

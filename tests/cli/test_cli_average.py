"""`mocap-studio average` and `evaluate`: files, report shape, exit codes, nothing half-written."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from mocap_studio.core.bvh import read_bvh, write_bvh
from support.cli_support import cli
from support.synthetic import synthetic_group

REPORT_CHANNEL_KEYS = {"name", "rmsd_la", "rmsd_na", "dtwn_la", "dtwn_na", "flags", "lcac"}


def test_average_writes_templates_and_report(dataset, tmp_path):
    out, report = tmp_path / "out", tmp_path / "report.json"
    proc = cli("average", dataset, "--methods", "both", "--out", out, "--report", report, "--csv")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(report.read_text())
    assert data["root"] == str(dataset) and data["method"] == "both" and data["channels"] == "all"
    assert [g["path"] for g in data["groups"]] == ["kicks/clean", "kicks/flipped"]
    for g in data["groups"]:
        assert g["recordings"] and g["frames"] and g["errors"] == []
        assert all(REPORT_CHANNEL_KEYS <= set(c) for c in g["channels"])
        for method in ("la", "na"):
            template = read_bvh(out / g["path"] / f"template_{method}.bvh")
            assert template.frames == g["frames"]
            assert (out / g["path"] / f"template_{method}.csv").exists()
    for key in ("rmsd_la", "rmsd_na", "dtwn_la", "dtwn_na"):
        assert set(data["summary"][key]) == {"max", "min", "mean", "sd", "median"}
    flipped = data["groups"][1]["channels"]
    assert any(c["flags"] for c in flipped if c["name"] == "Arm.Rz")
    assert not list(out.rglob("*.part"))


def test_one_method_reports_null_for_the_other(dataset, tmp_path):
    report = tmp_path / "r.json"
    assert (
        cli(
            "average", dataset / "kicks" / "clean", "--methods", "la", "--out", tmp_path / "o", "--report", report
        ).returncode
        == 0
    )
    data = json.loads(report.read_text())
    assert data["groups"][0]["path"] == "."
    channel = data["groups"][0]["channels"][0]
    assert channel["rmsd_na"] is None and channel["rmsd_la"] is not None
    assert data["summary"]["rmsd_na"] is None
    assert (tmp_path / "o" / "template_la.bvh").exists() and not (tmp_path / "o" / "template_na.bvh").exists()


def test_lcac_flagged_records_edits_with_metrics_before(dataset, tmp_path):
    report = tmp_path / "r.json"
    assert cli("average", dataset, "--lcac", "flagged", "--out", tmp_path / "o", "--report", report).returncode == 0
    channels = {c["name"]: c for c in json.loads(report.read_text())["groups"][1]["channels"]}
    edit = channels["Arm.Rz"]["lcac"][0]
    assert edit["metrics_before"]["la"]["rmsd"] > channels["Arm.Rz"]["rmsd_la"]
    assert edit["metrics_after"]["la"]["rmsd"] == pytest.approx(channels["Arm.Rz"]["rmsd_la"])
    assert edit["automatic"] is True and edit["reference"] == 0 and edit["companion"] == "Arm.Ry"
    assert channels["Arm.Rz"]["edits"][0]["kind"] == "lcac"


def test_a_failing_group_is_reported_and_the_rest_go_on(dataset, tmp_path):
    (dataset / "kicks" / "clean" / "sample2.bvh").write_text("HIERARCHY\nROOT Hips\n{\n")
    lonely = dataset / "stances" / "alone"
    lonely.mkdir(parents=True)
    write_bvh(synthetic_group(1)[0], lonely / "sample0.bvh")
    report = tmp_path / "r.json"
    proc = cli("average", dataset, "--out", tmp_path / "o", "--report", report)
    assert proc.returncode == 1
    groups = {g["path"]: g for g in json.loads(report.read_text())["groups"]}
    assert groups["kicks/clean"]["errors"][0]["file"] == "kicks/clean/sample2.bvh"
    assert "at least 2" in groups["stances/alone"]["errors"][0]["message"]
    assert groups["kicks/flipped"]["errors"] == [] and groups["kicks/flipped"]["channels"]
    assert "Traceback" not in proc.stderr and "sample2.bvh" in proc.stderr
    assert not (tmp_path / "o" / "kicks" / "clean").exists()
    skipped = tmp_path / "skipped.json"
    skip = cli("average", dataset / "kicks", "--out", tmp_path / "o2", "--skip-bad-files", "--report", skipped)
    assert skip.returncode == 0 and (tmp_path / "o2" / "clean" / "template_la.bvh").exists()
    clean = json.loads(skipped.read_text())["groups"][0]
    assert clean["recordings"] == ["clean/sample0.bvh", "clean/sample1.bvh", "clean/sample3.bvh", "clean/sample4.bvh"]
    assert any(w.startswith("left out clean/sample2.bvh: ") for w in clean["warnings"])


@pytest.mark.parametrize(
    "args",
    [
        ("--methods", "xx"),
        ("--channel-set", "legs"),
        ("--reference", "0"),
        ("--median-window", "4"),
        ("--dba-iterations", "2.5"),
        ("--method", "xx"),
        ("--channels", "legs"),
    ],
)
def test_bad_arguments_exit_2(dataset, tmp_path, args):
    proc = cli("average", dataset, "--out", tmp_path / "o", *args)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_missing_folder_exit_2(tmp_path):
    proc = cli("average", tmp_path / "nothing")
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1


def test_evaluate_prints_table1_and_writes_heatmaps(dataset, tmp_path):
    report = tmp_path / "r.json"
    cli("average", dataset, "--out", tmp_path / "o", "--report", report)
    proc = cli("evaluate", report, "--figures", tmp_path / "figs")
    assert proc.returncode == 0, proc.stderr
    assert "61.76" in proc.stdout and "mean ± SD" in proc.stdout
    pngs = sorted(p.name for p in (tmp_path / "figs").glob("*.png"))
    # with both methods, the 3D flag measured their rotation-space twins and NA-rot's medoid too
    measured = [
        f"heatmap3d_{f}_{t}.png"
        for f in ("mpjpe_aligned", "mpjpe_plain")
        for t in ("la", "la_rot", "medoid", "na", "na_rot")
    ]
    assert pngs == sorted(
        measured + ["heatmap_dtwn_la.png", "heatmap_dtwn_na.png", "heatmap_rmsd_la.png", "heatmap_rmsd_na.png"]
    )
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    proc = cli("evaluate", bad)
    assert proc.returncode == 2 and "bad.json:1" in proc.stderr


def test_interrupted_run_leaves_no_half_written_file_and_says_what_finished(tmp_path):
    import signal
    import time

    root = tmp_path / "many"
    for g in range(12):
        for i, rec in enumerate(synthetic_group(6, seed=g)):
            write_bvh(rec, root / f"group{g:02d}" / f"sample{i}.bvh")
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "mocap_studio", "average", str(root), "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    while not list(out.rglob("template_na.bvh")) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    if proc.returncode == 0:
        pytest.skip("the run finished before it could be interrupted")
    assert proc.returncode == 130 and "Traceback" not in stderr
    assert "interrupted" in stderr
    # the groups it names are those written whole (their record is written last); with worker
    # processes they finish in any order
    # the signal may come between a group's templates and its record: then none is whole ("none")
    listed = stderr.split("groups finished and written: ")[1].strip()
    named = [] if listed == "none" else listed.split(", ")
    assert sorted(named) == sorted(p.parent.name for p in out.rglob("group_record.json"))
    assert not list(out.rglob("*.part"))
    for template in out.rglob("*.bvh"):
        read_bvh(template)  # every file there is complete


def test_a_group_of_mixed_skeletons_blames_the_minority_in_one_line(tmp_path):
    """Ten takes and two walks of another skeleton named first: the walks are the bad files, and
    with --skip-bad-files the ten takes are averaged, the two walks named on one line."""
    from dataclasses import replace

    import numpy as np

    from support.review_datasets import small_skeleton, synthetic_recording

    rng = np.random.default_rng(1)
    skeleton = small_skeleton()
    other = replace(skeleton, joints=(*skeleton.joints[:-1], replace(skeleton.joints[-1], name="LeftShin")))
    group = tmp_path / "ds" / "kicks"
    for k in range(10):
        write_bvh(synthetic_recording(skeleton, 50 + k, rng), group / f"take{k}.bvh")
    for k in range(2):
        walk = synthetic_recording(skeleton, 50, rng)
        write_bvh(walk.with_motion(walk.motion, skeleton=other), group / f"a_walk{k}.bvh")
    refused = cli("average", tmp_path / "ds", "--out", tmp_path / "out1", "--methods", "la")
    assert refused.returncode == 1
    assert "a_walk0.bvh" in refused.stderr and "take3.bvh" not in refused.stderr, refused.stderr
    report = tmp_path / "report.json"
    done = cli(
        "average",
        tmp_path / "ds",
        "--out",
        tmp_path / "out2",
        "--methods",
        "la",
        "--skip-bad-files",
        "--report",
        report,
    )
    assert done.returncode == 0, done.stderr
    (line,) = [s for s in done.stderr.splitlines() if "another skeleton" in s]
    assert "2 of 12 recordings" in line and "kicks/a_walk0.bvh" in line and "kicks/a_walk1.bvh" in line
    assert len(json.loads(report.read_text())["groups"][0]["recordings"]) == 10


def test_a_fifo_named_like_a_recording_fails_its_file_not_the_run(dataset, tmp_path):
    import os

    os.mkfifo(dataset / "kicks" / "clean" / "sample9.bvh")
    run = [sys.executable, "-m", "mocap_studio", "average", str(dataset), "--out", str(tmp_path / "out")]
    refused = subprocess.run([*run, "--methods", "la"], capture_output=True, text=True, timeout=300)
    assert refused.returncode == 1
    assert "sample9.bvh: cannot read file: a FIFO, not a regular file" in refused.stderr, refused.stderr
    done = subprocess.run([*run, "--methods", "la", "--skip-bad-files"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr

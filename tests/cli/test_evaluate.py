"""`mocap-studio evaluate` with the 3D measures: the table per template and the techniques × joints
heatmaps, from a report of `average --methods all`."""

from __future__ import annotations

import json

import pytest

from mocap_studio.archive.record import RECORD_NAME  # beside every group's templates
from mocap_studio.core.figures import HEATMAPS_3D, heatmap_3d_png
from mocap_studio.core.report import format_summary_3d, summary_3d
from support.cli_support import cli


@pytest.fixture()
def report(dataset, tmp_path):  # noqa: F811
    path = tmp_path / "r.json"
    proc = cli("average", dataset, "--methods", "all", "--csv", "--out", tmp_path / "o", "--report", path)
    assert proc.returncode == 0, proc.stderr
    return path


def test_all_methods_write_four_templates_each_and_the_report_measures_them(report, tmp_path):
    for group in ("kicks/clean", "kicks/flipped"):
        names = sorted(p.name for p in (tmp_path / "o" / group).iterdir() if p.name != RECORD_NAME)
        assert names == sorted(f"template_{m}.{x}" for m in ("la", "na", "la_rot", "na_rot") for x in ("bvh", "csv"))
    data = json.loads(report.read_text())
    assert data["method"] == "all" and data["parameters"]["methods"] == ["la", "na", "la-rot", "na-rot"]
    assert list(data["summary_3d"]) == ["la", "na", "la-rot", "na-rot", "medoid"]
    assert all(g["templates"] == ["la", "na", "la-rot", "na-rot"] for g in data["groups"])


def test_evaluate_prints_the_3d_table_and_draws_a_heatmap_per_template(report, tmp_path):
    proc = cli("evaluate", report, "--figures", tmp_path / "figs")
    assert proc.returncode == 0, proc.stderr
    groups = json.loads(report.read_text())["groups"]
    assert "3D (docs/method.md §13) over 2 techniques × joints = 4 cells" in proc.stdout
    assert format_summary_3d(summary_3d(groups)) in proc.stdout
    drawn = sorted(p.name for p in (tmp_path / "figs").glob("heatmap3d_*.png"))
    assert drawn == sorted(
        f"heatmap3d_{f}_{t}.png" for f in HEATMAPS_3D for t in ("la", "na", "la_rot", "na_rot", "medoid")
    )
    assert heatmap_3d_png(groups, "la-rot", "mpjpe_plain")[:8] == b"\x89PNG\r\n\x1a\n"
    assert heatmap_3d_png(groups, "nothing", "mpjpe_plain") is None


def test_a_report_of_version_1_still_evaluates(report, tmp_path):
    data = json.loads(report.read_text())
    for group in data["groups"]:
        for key in (
            "errors_3d",
            "joints",
            "templates",
            "joints_averaged_per_channel",
            "method_details",
            "lcac_rejected",
        ):
            group.pop(key)
    data["version"] = 1
    old = tmp_path / "old.json"
    old.write_text(json.dumps(data))
    proc = cli("evaluate", old, "--figures", tmp_path / "figs")
    assert proc.returncode == 0 and "3D" not in proc.stdout and "mean ± SD" in proc.stdout
    assert not list((tmp_path / "figs").glob("heatmap3d_*.png"))


def test_average_lcac_auto_and_a_rotation_method_alone(dataset, tmp_path):  # noqa: F811
    path = tmp_path / "auto.json"
    assert cli("average", dataset, "--lcac", "auto", "--out", tmp_path / "a", "--report", path).returncode == 0
    flipped = json.loads(path.read_text())["groups"][1]
    [edit] = [e for c in flipped["channels"] for e in c["edits"]]  # one flagged channel, Arm.Rz: kept
    assert edit["channel"] == "Arm.Rz" and edit["automatic"] and edit["targets"] == ["la", "na"]
    assert edit["errors_3d_after"]["la"]["geodesic"] < edit["errors_3d_before"]["la"]["geodesic"]
    assert cli("average", dataset, "--methods", "na-rot", "--out", tmp_path / "n").returncode == 0
    assert sorted(p.name for p in (tmp_path / "n" / "kicks" / "clean").iterdir() if p.name != RECORD_NAME) == [
        "template_na_rot.bvh"
    ]

"""The 3D part of the JSON report (docs/method.md §13): per group, template and joint, the summary over
groups × joints, the bad-input list, lcac auto's rejections; and the review's matrices of it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mocap_studio.core.engine import average_group
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.core.report import (
    FIGURES_3D,
    build_report,
    format_summary_3d,
    group_report,
    joint_matrix,
    summary_3d,
    write_report,
)
from mocap_studio.review import dataset_metrics
from support.synthetic import synthetic_group

ALL = AveragingParameters(methods=("la", "na", "la-rot", "na-rot"))


@pytest.fixture(scope="module")
def results():
    return {
        f"kicks/{i}": average_group(synthetic_group(5, seed=i, flip=(1,) if i else ()), ALL, group_path=f"kicks/{i}")
        for i in range(3)
    }


def figure_of(errors, figure: str) -> np.ndarray:
    """Per joint, read from the PoseErrors themselves: mean over recordings of the (K, J) figures."""
    name, measure = figure.split("_")
    per = getattr(errors.by(measure), f"{name}_per_joint")
    return per.mean(axis=0)


def test_a_group_reports_every_template_and_the_medoid_per_joint_and_as_a_whole(results):
    result = results["kicks/1"]
    entry = json.loads(json.dumps(group_report(result), allow_nan=False))
    assert entry["templates"] == ["la", "na", "la-rot", "na-rot"]
    assert list(entry["errors_3d"]) == ["la", "na", "la-rot", "na-rot", "medoid"]
    assert [j["name"] for j in entry["joints"]] == result.joint_names == ["Hips", "Arm"]
    measured = {**result.pose_errors, "medoid": result.medoid_errors}
    for template, errors in measured.items():
        for figure in FIGURES_3D:
            per_joint = figure_of(errors, figure)
            assert [j[template][figure] for j in entry["joints"]] == pytest.approx(list(per_joint), abs=1e-12)
            assert entry["errors_3d"][template][figure] == pytest.approx(per_joint.mean(), abs=1e-12)
    assert entry["joints"][0]["la"]["mpjpe_aligned"] == 0.0  # the root sits at the origin
    assert entry["method_details"]["na-rot"]["medoid"] == result.method_details["na-rot"]["medoid"]
    assert entry["joints_averaged_per_channel"] == [] and entry["lcac_rejected"] == []
    channel = entry["channels"][0]
    assert {"rmsd_la-rot", "dtwn_la-rot", "rmsd_na-rot", "dtwn_na-rot"} <= set(channel)


def test_the_summary_is_table_1s_statistics_over_groups_and_joints(results):
    groups = [group_report(r) for r in results.values()]
    summary = summary_3d(groups)
    assert list(summary) == ["la", "na", "la-rot", "na-rot", "medoid"]
    for template in summary:
        for figure in FIGURES_3D:
            cells = np.concatenate(
                [figure_of({**r.pose_errors, "medoid": r.medoid_errors}[template], figure) for r in results.values()]
            )
            got = summary[template][figure]
            assert got["max"] == pytest.approx(cells.max()) and got["min"] == pytest.approx(cells.min())
            assert got["mean"] == pytest.approx(cells.mean()) and got["sd"] == pytest.approx(cells.std(ddof=1))
            assert got["median"] == pytest.approx(np.median(cells))
    text = format_summary_3d(summary)
    assert text.splitlines()[0].split() == ["LA", "NA", "LA-rot", "NA-rot", "medoid"]
    assert f"{summary['na-rot']['mpjpe_aligned']['mean']:.2f} ± {summary['na-rot']['mpjpe_aligned']['sd']:.2f}" in text


def test_the_report_file_holds_the_summary_and_the_review_has_the_same_matrices(results, tmp_path):
    groups = [group_report(r) for r in results.values()]
    report = build_report("data", ALL, groups, {})
    write_report(report, tmp_path / "r.json")
    back = json.loads((tmp_path / "r.json").read_text())
    assert back["version"] == 2 and back["summary_3d"] == summary_3d(groups)  # floats round-trip exactly
    rows, columns, matrix = joint_matrix(back["groups"], "na-rot", "geodesic_aligned")
    assert rows == list(results) and columns == ["Hips", "Arm"]
    review = dataset_metrics.joint_matrix(results, "na-rot", "geodesic_aligned")
    assert review[0] == rows and review[1] == columns
    np.testing.assert_allclose(review[2], matrix)
    assert dataset_metrics.dataset_summary_3d(results) == back["summary_3d"]


def test_groups_without_a_template_leave_it_out_of_the_summary():
    only_la = average_group(
        synthetic_group(4), AveragingParameters(methods=("la",), geodesic_threshold=None), group_path="a"
    )
    entry = group_report(only_la)
    assert list(entry["errors_3d"]) == ["la"] and list(summary_3d([entry])) == ["la"]
    rows, _, matrix = joint_matrix([entry, {"path": "failed", "channels": []}], "na", "mpjpe_plain")
    assert rows == ["a"] and np.isnan(matrix).all()


def test_lcac_auto_rejections_are_reported():
    recordings = synthetic_group(6, seed=3, flip=(1, 3))
    result = average_group(
        recordings, AveragingParameters(lcac="auto", outlier_factor=1.0, outlier_floor=0.0), group_path="g"
    )
    rejected = group_report(result)["lcac_rejected"]
    assert rejected and rejected[0]["channels"] == ["Hips.Rz", "Hips.Ry"] and rejected[0]["method"] == "la"
    assert rejected[0]["errors_3d_after"]["geodesic"] >= rejected[0]["errors_3d_before"]["geodesic"]
    edits = {c["name"]: c["edits"] for c in group_report(result)["channels"]}
    arm = edits["Arm.Rz"][0]
    assert arm["errors_3d_after"]["la"]["geodesic"] < arm["errors_3d_before"]["la"]["geodesic"]
    assert arm["errors_3d_before"]["na"]["measure"] == "aligned"


def test_the_workspace_gives_the_window_the_3d_matrices(tmp_path, monkeypatch):
    from mocap_studio.review.workspace import Workspace
    from support.review_datasets import write_small_dataset

    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    workspace = Workspace()
    workspace.open_dataset(write_small_dataset(tmp_path / "ds"))
    result = workspace.average_now("session1/kick_left")
    rows, columns, matrix = workspace.joint_matrix("na", "mpjpe_aligned")
    assert rows == ["session1/kick_left"] and columns == result.joint_names
    np.testing.assert_array_equal(matrix[0], result.pose_errors["na"].aligned.mpjpe_joint)
    assert list(workspace.summary_3d()) == ["la", "na", "la-rot", "na-rot", "medoid"]

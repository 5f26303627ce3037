"""In the window: the metrics pane shows the 3D measures of docs/method.md §13 (aligned and
plain MPJPE, geodesic error per joint, per template; a techniques × joints heatmap) and a click
on a joint opens that group and joint in the review. The numbers must be the JSON report's."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt

from support.gui_support import average, make_window
from support.review_synthetic import synthetic_recordings, write_group

pytestmark = pytest.mark.gui


@pytest.fixture
def two_groups(tmp_path):
    root = tmp_path / "ds"
    write_group(root / "swing", synthetic_recordings(4, 30, seed=2))
    write_group(root / "kick", synthetic_recordings(5, 34, seed=3, noisy_joint="RightThigh"))
    return root


def cell_text(table, row, column) -> str:
    item = table.item(row, column)
    return item.text() if item is not None else ""


def click_cell(qtbot, table, row, column) -> None:
    table.scrollToItem(table.item(row, column))
    rect = table.visualItemRect(table.item(row, column))
    qtbot.mouseClick(table.viewport(), Qt.LeftButton, pos=rect.center())


def test_a_groups_3d_errors_per_joint_and_a_click_opens_the_joint(qtbot, tmp_path, two_groups, private_window_config):
    from mocap_studio.core.report import group_report

    window = make_window(qtbot, tmp_path)
    window.open_dataset(two_groups)
    result = average(qtbot, window, "kick")
    if not getattr(result, "pose_errors", None):
        pytest.skip("this build measures no 3D errors")
    window.view.set_page("metrics")
    table = window.metrics_pane.joints_3d.table
    report = group_report(result)
    figure_box = window.metrics_pane.joints_3d.figure_box
    for figure in ("mpjpe_aligned", "mpjpe_plain", "geodesic_aligned", "geodesic_plain"):
        figure_box.setCurrentIndex(figure_box.findData(figure))
        templates = [table.horizontalHeaderItem(c).text() for c in range(1, table.columnCount())]
        assert templates == ["LA", "NA", "LA-rot", "NA-rot", "medoid"]
        keys = ["la", "na", "la-rot", "na-rot", "medoid"]
        assert cell_text(table, 0, 0) == "whole body"
        for c, key in enumerate(keys, start=1):
            assert float(cell_text(table, 0, c)) == pytest.approx(report["errors_3d"][key][figure], abs=0.006)
        for row, joint in enumerate(report["joints"], start=1):
            assert cell_text(table, row, 0) == joint["name"]
            for c, key in enumerate(keys, start=1):
                assert float(cell_text(table, row, c)) == pytest.approx(joint[key][figure], abs=0.006)
    row = 1 + [j["name"] for j in report["joints"]].index("RightThigh")
    click_cell(qtbot, table, row, 2)
    assert window.view.page == "review" and window.view.group == "kick"
    assert window.view.channel.startswith("RightThigh.") and window.plots.channel() == window.view.channel


def test_the_techniques_by_joints_heatmap_and_summary_are_the_reports(
    qtbot, tmp_path, two_groups, private_window_config
):
    from mocap_studio.core import report as reports

    window = make_window(qtbot, tmp_path)
    window.open_dataset(two_groups)
    results = {g: average(qtbot, window, g) for g in ("kick", "swing")}
    if not getattr(results["kick"], "pose_errors", None):
        pytest.skip("this build measures no 3D errors")
    pane = window.metrics_pane
    window.view.set_page("metrics")
    pane.tabs.setCurrentIndex(1)
    pane.heatmap_choice.setCurrentIndex(pane.heatmap_choice.findData("geodesic_aligned"))
    pane.heatmap_template.setCurrentIndex(pane.heatmap_template.findData("na-rot"))
    groups = [reports.group_report(results[g]) for g in window.workspace.group_paths()]
    rows, joints, matrix = reports.joint_matrix(groups, "na-rot", "geodesic_aligned")
    heatmap = pane.heatmap
    assert [heatmap.verticalHeaderItem(r).text() for r in range(heatmap.rowCount())] == rows
    assert [heatmap.horizontalHeaderItem(c).text() for c in range(heatmap.columnCount())] == joints
    for r in range(len(rows)):
        for c in range(len(joints)):
            assert float(cell_text(heatmap, r, c)) == pytest.approx(matrix[r, c], abs=0.051)
    summary = reports.summary_3d(groups)
    table = pane.summary_3d
    assert [table.verticalHeaderItem(r).text() for r in range(table.rowCount())] == [
        "LA",
        "NA",
        "LA-rot",
        "NA-rot",
        "medoid",
    ]
    cell = summary["na-rot"]["mpjpe_plain"]
    assert cell_text(table, 3, 1) == f"{cell['mean']:.2f} ± {cell['sd']:.2f}"
    # the paper's metrics judge the paper's templates only
    pane.heatmap_choice.setCurrentIndex(pane.heatmap_choice.findData("rmsd"))
    assert pane.heatmap_template.currentData() == "la"
    assert not pane.heatmap_template.model().item(pane.heatmap_template.findData("la-rot")).isEnabled()
    pane.heatmap_choice.setCurrentIndex(pane.heatmap_choice.findData("mpjpe_aligned"))
    pane.heatmap_template.setCurrentIndex(pane.heatmap_template.findData("la-rot"))
    column = [heatmap.horizontalHeaderItem(c).text() for c in range(heatmap.columnCount())].index("LeftForearm")
    click_cell(qtbot, heatmap, rows.index("swing"), column)
    assert window.view.page == "review" and window.view.group == "swing"
    assert window.view.channel.startswith("LeftForearm.")
    assert np.isfinite(matrix).all()

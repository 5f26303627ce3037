"""Another producer's skeleton works like the suit's in every view of the window.

Bandai Namco's run takes (22 joints named ``Hips``, ``UpperArm_L``…, six channels each, ZXY order,
30 fps, the rest pose lying along +X) are opened and averaged as a user does, then: the channel
list and plots draw one of its channels for all four templates, the 3D view stands its sources and
templates up where forward kinematics puts them, the metrics pane lists its joints in 3D and a
click there opens the joint, and the Compare tab aligns one take against the LA template picked
through its file buttons.
"""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt

from support.gui_support import average, make_window
from support.paths import SHARED_DATA
from support.review_synthetic import drawn_centres

pytestmark = pytest.mark.gui

BANDAI_RUN = SHARED_DATA / "bandai_namco_1" / "run"
TAKES = 4


@pytest.fixture
def bandai_dataset(tmp_path):
    """A dataset folder of links to four of Bandai's run takes (the data stays where it is)."""
    if not BANDAI_RUN.is_dir():
        pytest.skip(f"Bandai Namco's run group not found at {BANDAI_RUN}")
    group = tmp_path / "bandai" / "run"
    group.mkdir(parents=True)
    for path in sorted(BANDAI_RUN.glob("*.bvh"))[:TAKES]:
        (group / path.name).symlink_to(path)
    return group.parent


def click_tab(qtbot, window, title: str) -> None:
    bar = window.tabs.tabBar()
    index = next(i for i in range(bar.count()) if bar.tabText(i) == title)
    qtbot.mouseClick(bar, Qt.LeftButton, pos=bar.tabRect(index).center())


def click_list_item(qtbot, widget, text: str) -> None:
    item = widget.findItems(text, Qt.MatchExactly)[0]
    widget.scrollToItem(item)
    qtbot.mouseClick(widget.viewport(), Qt.LeftButton, pos=widget.visualItemRect(item).center())


def check_plots(qtbot, window, result) -> None:
    from mocap_studio.review.plot_data import channel_plot_data

    channel = "LowerArm_L.Xrotation" if "LowerArm_L.Xrotation" in result.channels else "LowerArm_L.Rx"
    click_list_item(qtbot, window.plots.channel_list, channel)
    assert window.view.channel == channel and window.plots.channel() == channel
    expected = channel_plot_data(result, channel)
    assert set(expected.templates) >= {"la", "na"}
    for method, curve in expected.templates.items():
        item = window.plots.template_items[method]
        assert item.isVisible(), method
        np.testing.assert_allclose(item.getData()[1], curve)


def check_3d(qtbot, window, result) -> None:
    from mocap_studio.core.kinematics import forward_kinematics

    viewer = window.viewer
    qtbot.waitUntil(lambda: viewer.result is result, timeout=60000)
    scene = viewer.scene
    assert len(scene.sources) == TAKES and [t.key for t in scene.templates if t.visible] == ["la", "na"]
    frame = viewer.frame()
    template = result.template("la")
    skeleton = scene.skeleton("la")
    fk = forward_kinematics(template.skeleton, template.motion).positions[frame]
    shift = skeleton.shift_at(frame)
    np.testing.assert_allclose(
        drawn_centres(viewer.renderer.skeletons["la"].mesh), fk + skeleton.offset - shift, atol=1e-6
    )
    for s in scene.sources:  # standing up (the rest pose lies along +X): taller than wide
        body = s.positions(frame)[s.body]
        assert np.ptp(body[:, 1]) > 0.8 * np.ptp(body[:, [0, 2]], axis=0).max(), s.key


def check_metrics(qtbot, window, result) -> None:
    click_tab(qtbot, window, "Metrics")
    table = window.metrics_pane.joints_3d.table
    joints = [table.item(r, 0).text() for r in range(table.rowCount())]
    assert joints[0] == "whole body" and "LowerLeg_R" in joints and "UpperArm_L" in joints
    row = joints.index("LowerLeg_R")
    assert float(table.item(row, 1).text()) >= 0.0
    table.scrollToItem(table.item(row, 1))
    qtbot.mouseClick(table.viewport(), Qt.LeftButton, pos=table.visualItemRect(table.item(row, 1)).center())
    assert window.view.page == "review" and window.view.channel.startswith("LowerLeg_R.")


def check_compare(qtbot, window, result, tmp_path, monkeypatch) -> None:
    from PySide6.QtWidgets import QFileDialog

    from mocap_studio.core.bvh import write_bvh

    view = window.compare_view
    template_path = tmp_path / "template_la.bvh"
    write_bvh(result.template("la"), template_path)
    recording_path = sorted(BANDAI_RUN.glob("*.bvh"))[TAKES]  # a take the template did not see
    chosen = iter([str(template_path), str(recording_path)])
    monkeypatch.setattr(QFileDialog, "getOpenFileName", lambda *a, **k: (next(chosen), "BVH files (*.bvh)"))
    click_tab(qtbot, window, "Compare")
    with qtbot.waitSignal(view.comparisonShown, timeout=60000):
        qtbot.mouseClick(view.open_template_button, Qt.LeftButton)
        qtbot.mouseClick(view.open_recording_button, Qt.LeftButton)
    ranked = {view.ranking_table.item(r, 0).text() for r in range(view.ranking_table.rowCount())}
    assert {"UpperArm_L", "LowerLeg_R"} <= ranked
    assert view.scene.frames > 0 and view.status.text() == ""


def test_bandai_run_in_every_view(qtbot, tmp_path, bandai_dataset, private_window_config, monkeypatch):
    window = make_window(qtbot, tmp_path)
    window.open_dataset(bandai_dataset)
    result = average(qtbot, window, "run", timeout_ms=600000)
    check_plots(qtbot, window, result)
    if window.viewer is not None and window.viewer.available():
        check_3d(qtbot, window, result)
    if getattr(result, "pose_errors", None):
        check_metrics(qtbot, window, result)
    if window.compare_view is not None:
        check_compare(qtbot, window, result, tmp_path, monkeypatch)

"""Recognition and compare views under a real (Xvfb) or offscreen Qt platform."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import has_display

pytestmark = [
    pytest.mark.gui,
    pytest.mark.skipif(not has_display(), reason="needs a display (run under xvfb-run) or QT_QPA_PLATFORM=offscreen"),
]


@pytest.fixture(scope="module")
def leg_sets(tmp_path_factory):
    from test_classifier import synthetic_set

    base = tmp_path_factory.mktemp("gui_sets")
    return synthetic_set(base / "a", 1), synthetic_set(base / "b", 2, scale=0.9)


@pytest.fixture
def view(qtbot):
    from mocap_studio.gui.recognition_view import RecognitionView

    widget = RecognitionView(parent=None)
    qtbot.addWidget(widget)
    widget.resize(1200, 900)
    widget.show()
    yield widget
    widget.shutdown()


def fill_form(view, *, train=None, test=None, protocol=None, method=None, features=None, classes=None) -> None:
    """Type and choose in the form as a user does."""
    if train is not None:
        view.train_edit.setText(str(train))
    if test is not None:
        view.test_edit.setText(str(test))
    for box, value in ((view.protocol_box, protocol), (view.method_box, method), (view.features_box, features)):
        if value is not None:
            assert box.findData(value) >= 0, value
            box.setCurrentIndex(box.findData(value))
    if classes is not None:
        view.classes_edit.setText(classes)


def run_and_wait(qtbot, view, timeout=60000):
    with qtbot.waitSignal(view.busyChanged, timeout=timeout, check_params_cb=lambda busy: not busy):
        view.run()


def test_leave_one_out_fills_the_heatmap_and_a_cell_opens_beside_its_template(qtbot, view, leg_sets, tmp_path):
    view.set_dataset_root(leg_sets[0])
    assert view.train_edit.text() == str(leg_sets[0])
    fill_form(view, protocol="loo", method="la", features="paper")
    assert not view.test_edit.isEnabled()
    run_and_wait(qtbot, view)
    run = view.current_run
    assert run is not None and run.evaluation.accuracy == 1.0
    n = len(run.evaluation.classes)
    assert view.heatmap.rowCount() == view.heatmap.columnCount() == n == 3
    assert [view.heatmap.item(i, i).text() for i in range(n)] == ["4"] * 3
    assert view.heatmap.item(0, 1).text() == ""  # zero cells blank, as in the paper's table
    assert "100.0%" in view.accuracy_label.text()

    view.select_cell(1, 1)
    assert view.cell_list.count() == 4 and view.show_button.isEnabled()
    view.show_selected()
    qtbot.waitUntil(lambda: view.compare_view.scene is not None, timeout=30000)
    scene = view.compare_view.scene
    file = view.cell_list.currentItem().data(0x0100).file  # Qt.UserRole
    assert scene.recording.source.name == file.split("/")[-1]
    # leave-one-out: the template beside the recording was made without it
    assert "3 recordings without it" in view.compare_view.title.text()
    view.compare_view.playback.set_frame(scene.frames // 2)
    assert view.compare_view.cursor.value() == pytest.approx(scene.frames // 2 * 0.01)
    path = tmp_path / "compare.png"
    view.compare_view.screenshot(path)
    from PySide6.QtGui import QImage

    image = QImage(str(path))
    figures = view.compare_view.figures_widget
    corner = figures.mapTo(view.compare_view, figures.rect().topLeft())
    colours = {
        image.pixel(x, y)
        for x in range(corner.x() + 5, corner.x() + figures.width() - 5, 4)
        for y in range(corner.y() + 5, corner.y() + figures.height() - 5, 4)
    }
    assert len(colours) > 20  # the skeletons were drawn (3D under Xvfb, 2D offscreen), not a blank pane


def test_cross_set_and_a_second_run_reuses_templates(qtbot, view, leg_sets):
    fill_form(view, train=leg_sets[0], test=leg_sets[1], protocol="cross-set", features="improved", classes="kick")
    assert view.test_edit.isEnabled()
    run_and_wait(qtbot, view)
    evaluation = view.current_run.evaluation
    assert evaluation.protocol == "cross-set" and evaluation.classes == ["front_kick", "side_kick"]
    assert view.heatmap.rowCount() == 2
    cached = len(view.template_cache)
    run_and_wait(qtbot, view)
    assert len(view.template_cache) == cached  # same templates, nothing averaged again


def test_bad_input_is_a_message_not_a_crash(qtbot, view, tmp_path):
    fill_form(view, train=tmp_path / "missing", protocol="loo")
    run_and_wait(qtbot, view)
    assert "no such folder" in view.status.text() and not view.busy
    fill_form(view, train=tmp_path, protocol="cross-set")
    view.test_edit.setText("")
    view.run()
    assert "test set" in view.status.text() and not view.busy


def test_cancel_leaves_the_view_usable(qtbot, view, leg_sets):
    fill_form(view, train=leg_sets[0], test="", protocol="loo", method="na", features="paper", classes="")
    with qtbot.waitSignal(view.busyChanged, timeout=60000, check_params_cb=lambda busy: not busy):
        view.run()
        view.cancel()
    assert not view.busy and view.run_button.isEnabled()
    assert "Cancelled" in view.status.text() or view.current_run is not None


def test_compare_view_on_its_own(qtbot, tmp_path):
    from mocap_studio.core.recording import Recording
    from mocap_studio.gui.compare_view import CompareView
    from test_compare import kick
    from test_features import legs_skeleton

    widget = CompareView(parent=None)
    qtbot.addWidget(widget)
    widget.set_dataset_root(tmp_path)
    template = kick(100)
    student = template.motion.copy()
    student[30:60, template.skeleton.channel_index("RightLeg.Rx")] += 40.0
    with qtbot.waitSignal(widget.comparisonShown, timeout=30000):
        widget.compare(template, template.with_motion(student), template_name="master", recording_name="student")
    assert widget.ranking_table.item(0, 0).text() == "RightLeg"
    assert "student" in widget.title.text() and "master" in widget.title.text()
    widget.playback.set_frame(45)
    values = widget.scene.point_deviation(45)
    names = list(widget.scene.student_pose.names)
    assert values[names.index("RightLeg")] == pytest.approx(40.0, abs=1e-4)
    assert np.isnan(values[names.index("RightFoot.End")])  # End Sites have no angle of their own
    widget.ranking_table.selectRow(0)
    assert widget.selected_curve.xData is not None and len(widget.selected_curve.xData) == 100
    widget.view_box.setCurrentIndex(widget.view_box.findData("side"))
    widget.transport.play_button.click()
    qtbot.waitUntil(lambda: widget.playback.frame != 45, timeout=5000)
    widget.transport.play_button.click()
    assert not widget.playback.playing
    other = Recording(legs_skeleton(with_arm=False), 0.01, np.zeros((10, legs_skeleton(False).channel_count)))
    widget.compare(template, other)
    qtbot.waitUntil(lambda: "cannot compare" in widget.status.text(), timeout=30000)
    assert widget.scene.recording.frames == 100  # what was shown stays

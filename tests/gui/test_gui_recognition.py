"""The Recognition tab driven as a user does: configure, run, drop a recording, edit the roles,
compare with a template in the Compare tab. Under a real (Xvfb) or offscreen Qt platform."""

from __future__ import annotations

import numpy as np
import pytest

from support.paths import has_display

pytestmark = [
    pytest.mark.gui,
    pytest.mark.skipif(not has_display(), reason="needs a display (run under xvfb-run) or QT_QPA_PLATFORM=offscreen"),
]


@pytest.fixture(scope="module")
def leg_sets(tmp_path_factory):
    from support.recognition_sets import synthetic_set

    base = tmp_path_factory.mktemp("gui_sets")
    return synthetic_set(base / "a", 1), synthetic_set(base / "b", 2, scale=0.9)


@pytest.fixture
def view(qtbot):
    from mocap_studio.gui.recognition_view import RecognitionView

    widget = RecognitionView(parent=None)
    qtbot.addWidget(widget)
    widget.resize(1400, 900)
    widget.show()
    yield widget
    widget.shutdown()


@pytest.fixture
def window(qtbot, tmp_path, private_window_config):
    from support.gui_support import make_window

    window = make_window(qtbot, tmp_path, views=("recognition_view", "compare_view"))
    yield window
    window.close()


def fill_form(
    view,
    *,
    train=None,
    test=None,
    protocol=None,
    method=None,
    features=None,
    mode=None,
    k=None,
    sets=None,
    classes=None,
) -> None:
    """Type and choose in the form as a user does."""
    from mocap_studio.gui.recognition_form import choose

    form = view.form
    for edit, value in ((form.train_edit, train), (form.test_edit, test), (form.classes_edit, classes)):
        if value is not None:
            edit.setText(str(value))
    for box, value in (
        (form.protocol_box, protocol),
        (form.method_box, method),
        (form.features_box, features),
        (form.mode_box, mode),
    ):
        if value is not None:
            choose(box, value)
    if k is not None:
        form.k_spin.setValue(k)
    if sets is not None:
        form.sets_box.setEditText(sets)


def run_and_wait(qtbot, view, timeout=60000):
    with qtbot.waitSignal(view.busyChanged, timeout=timeout, check_params_cb=lambda busy: not busy):
        view.run_button.click()


def drop_file(qtbot, view, path, timeout=60000) -> bool:
    """Drag ``path`` over the view and drop it, as a file manager does; whether it was taken."""
    from PySide6.QtCore import QMimeData, QPoint, QPointF, Qt, QUrl
    from PySide6.QtGui import QDragEnterEvent, QDropEvent
    from PySide6.QtWidgets import QApplication

    mime = QMimeData()
    mime.setUrls([QUrl.fromLocalFile(str(path))])
    centre = view.rect().center()
    enter = QDragEnterEvent(QPoint(centre), Qt.CopyAction, mime, Qt.LeftButton, Qt.NoModifier)
    QApplication.sendEvent(view, enter)
    if not enter.isAccepted():
        return False
    drop = QDropEvent(QPointF(centre), Qt.CopyAction, mime, Qt.LeftButton, Qt.NoModifier)
    with qtbot.waitSignal(view.busyChanged, timeout=timeout, check_params_cb=lambda busy: not busy):
        QApplication.sendEvent(view, drop)
    return drop.isAccepted()


def test_leave_one_out_fills_the_heatmap(qtbot, view, leg_sets):
    view.model.open_dataset(leg_sets[0])
    assert view.form.train_edit.text() == str(leg_sets[0])
    fill_form(view, protocol="loo", method="la", features="paper")
    assert not view.form.test_edit.isEnabled()
    run_and_wait(qtbot, view)
    run = view.model.run
    assert run is not None and run.evaluation.accuracy == 1.0
    n = len(run.evaluation.classes)
    assert view.heatmap.rowCount() == view.heatmap.columnCount() == n == 3
    assert [view.heatmap.item(i, i).text() for i in range(n)] == ["4"] * 3
    assert view.heatmap.item(0, 1).text() == ""  # zero cells blank, as in the paper's table
    assert "100.0%" in view.accuracy_label.text() and "leave-one-out" in view.accuracy_label.text()
    view.select_cell(1, 1)
    assert view.cell_list.count() == 4 and view.show_button.isEnabled()


def test_every_setting_of_the_form_reaches_the_run(qtbot, view, leg_sets):
    fill_form(view, train=leg_sets[0], protocol="loso", features="legs", mode="knn", k=3, sets="none")
    assert view.form.k_spin.isEnabled() and not view.form.method_box.isEnabled()  # knn averages nothing
    settings = view.model.settings
    assert (settings.protocol, settings.features, settings.templates, settings.k, settings.sets) == (
        "loso",
        "legs",
        "knn",
        3,
        "none",
    )
    run_and_wait(qtbot, view)
    assert "leave-one-set-out needs recordings in at least two sets" in view.status.text()  # one set: said, not raised
    fill_form(view, protocol="loo")
    run_and_wait(qtbot, view)
    options = view.model.run.evaluation.options
    assert (options.base, options.templates, options.k) == ("legs", "knn", 3)
    assert "3 nearest recordings" in view.accuracy_label.text()


def test_cross_set_and_a_second_run_reuses_templates(qtbot, view, leg_sets):
    fill_form(view, train=leg_sets[0], test=leg_sets[1], protocol="cross-set", features="improved", classes="kick")
    assert view.form.test_edit.isEnabled()
    run_and_wait(qtbot, view)
    evaluation = view.model.run.evaluation
    assert evaluation.protocol == "cross-set" and evaluation.classes == ["front_kick", "side_kick"]
    assert view.heatmap.rowCount() == 2
    cached = len(view.model.template_cache)
    run_and_wait(qtbot, view)
    assert len(view.model.template_cache) == cached  # same templates, nothing averaged again


def test_bad_input_is_a_message_not_a_crash(qtbot, view, tmp_path):
    fill_form(view, train=tmp_path / "missing", protocol="loo")
    run_and_wait(qtbot, view)
    assert "no such folder" in view.status.text() and not view.model.busy
    fill_form(view, train=tmp_path, protocol="cross-set", test="")
    view.run_button.click()
    assert "test set" in view.status.text() and not view.model.busy
    broken = tmp_path / "broken.bvh"
    broken.write_text("HIERARCHY\nROOT Hips\n")
    fill_form(view, train=tmp_path / "missing", protocol="loo")
    assert drop_file(qtbot, view, broken)
    assert "Could not classify the recording" in view.status.text() and view.model.verdict is None


def test_cancel_leaves_the_view_usable(qtbot, view, leg_sets):
    fill_form(view, train=leg_sets[0], test="", protocol="loo", method="na", features="paper", mode="set", classes="")
    with qtbot.waitSignal(view.busyChanged, timeout=60000, check_params_cb=lambda busy: not busy):
        view.run_button.click()
        view.cancel_button.click()
    assert not view.model.busy and view.run_button.isEnabled()
    assert "Cancelled" in view.status.text() or view.model.run is not None


def test_a_folder_dropped_on_the_tab_is_left_to_the_window(qtbot, view, leg_sets):
    assert not drop_file(qtbot, view, leg_sets[0])  # the window opens folders as datasets


def expected_full_template(members, method):
    """The definition, not the code under test: the engine's average of the members' recordings
    turned to face one way (heading-frame features)."""
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.results import AveragingParameters
    from mocap_studio.recognition.facing import face_forward

    recordings = [face_forward(m.recording, m.roles) for m in members]
    return average_group(recordings, AveragingParameters(methods=(method,))).template(method)


def test_a_dropped_recording_is_ranked_and_compared_with_the_winner_in_the_compare_tab(qtbot, window, leg_sets):
    view, compare = window.recognition_view, window.compare_view
    window.view.set_page("recognition")
    fill_form(view, train=leg_sets[0], protocol="loo", features="legs", method="la", mode="set")
    run_and_wait(qtbot, view)
    probe = leg_sets[1] / "side_kick" / "sample2.bvh"
    assert drop_file(qtbot, view, probe)
    verdict = view.model.verdict
    assert verdict.decision.predicted == "side_kick"
    panel = view.recording_panel
    assert panel.table.rowCount() == 3 and panel.table.item(0, 0).text() == "side kick"
    distances = [float(panel.table.item(r, 1).text()) for r in range(3)]
    assert distances == sorted(distances)
    assert f"{verdict.decision.margin:.2f}" in panel.verdict_label.text() and "side kick" in panel.verdict_label.text()

    with qtbot.waitSignal(compare.comparisonShown, timeout=60000):
        panel.compare_button("side_kick").click()
    assert window.view.page == "compare" and window.tabs.currentWidget() is compare
    assert "side_kick LA template (4 recordings)" in compare.title.text() and "sample2.bvh" in compare.title.text()
    members = verdict.decision.templates["side_kick"].members
    np.testing.assert_allclose(compare.scene.template.motion, expected_full_template(members, "la").motion, atol=1e-9)
    from mocap_studio.recognition.facing import face_forward  # legs: the recording turned as the members were

    assert verdict.roles is not None and verdict.roles.joints["left_knee"] == "LeftLeg"
    np.testing.assert_allclose(compare.scene.recording.motion, face_forward(verdict.recording, verdict.roles).motion)


def test_a_cell_of_the_matrix_goes_beside_its_template_in_the_compare_tab(qtbot, window, leg_sets):
    view, compare = window.recognition_view, window.compare_view
    window.view.set_page("recognition")
    fill_form(view, train=leg_sets[0], protocol="loo", features="paper", method="la", mode="set")
    run_and_wait(qtbot, view)
    view.select_cell(1, 1)
    file = view.cell_list.currentItem().data(0x0100).file  # Qt.UserRole
    with qtbot.waitSignal(compare.comparisonShown, timeout=60000):
        view.show_button.click()
    assert window.tabs.currentWidget() is compare
    assert compare.scene.recording.source.name == file.split("/")[-1]
    assert "3 recordings without it" in compare.title.text()  # leave-one-out: made without it


def test_roles_editor_changes_a_role_saves_the_file_and_the_next_run_uses_it(
    qtbot, view, leg_sets, tmp_path, monkeypatch
):
    from mocap_studio.recognition.roles import read_roles_file

    fill_form(view, train=leg_sets[0], protocol="loo", features="paper")
    view.form.edit_roles_button.click()
    qtbot.waitUntil(lambda: getattr(view, "roles_editor", None) is not None, timeout=30000)
    editor = view.roles_editor
    assert editor.combo("left_knee").currentText() == "LeftLeg"
    assert editor.table.item(editor.table.rowCount() - 1, 2).text() == "missing"  # the legs skeleton has no wrists
    editor.combo("left_knee").setCurrentText("Hips")  # a knee above its hip
    assert "left_knee" in editor.problem_label.text() and not editor.save_button.isEnabled()
    editor.combo("left_knee").setCurrentText("LeftLeg")  # the naming's own joint again: no choice of the user's
    editor.combo("chest").setCurrentText("SpineMid")
    assert editor.problem_label.text() == "" and editor.save_button.isEnabled()
    assert editor.table.item(1, 2).text() == "yours"
    path = tmp_path / "my_roles.json"
    monkeypatch.setattr("PySide6.QtWidgets.QFileDialog.getSaveFileName", lambda *a, **k: (str(path), ""))
    editor.save_button.click()
    assert read_roles_file(path).roles == {"chest": ("SpineMid",)}  # only what differs from the naming
    assert view.form.roles_edit.text() == str(path)
    run_and_wait(qtbot, view)
    assert view.model.run.train.items[0].roles.joints["chest"] == "SpineMid"


def test_compare_view_on_its_own(qtbot, tmp_path):
    from mocap_studio.core.recording import Recording
    from mocap_studio.gui.compare_view import CompareView
    from support.recognition_sets import kick, legs_skeleton

    widget = CompareView(parent=None)
    qtbot.addWidget(widget)
    widget.model.open_dataset(tmp_path)
    template = kick(100)
    student = template.motion.copy()
    student[30:60, template.skeleton.channel_index("RightLeg.Rx")] += 40.0
    with qtbot.waitSignal(widget.comparisonShown, timeout=30000):
        widget.model.compare(template, template.with_motion(student), template_name="master", recording_name="student")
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
    widget.model.compare(template, other)
    qtbot.waitUntil(lambda: "cannot compare" in widget.status.text(), timeout=30000)
    assert widget.scene.recording.frames == 100  # what was shown stays


def test_the_tab_fits_a_laptop_screen_and_every_class_name_is_whole(qtbot, view, leg_sets):
    """At 1366 px wide the tab needs well under the screen's width (the docks take the rest); the
    form's long choices shrink, elided. The matrix's column titles are written bottom-up, each
    column as narrow as a cell yet the whole name in the header's height."""
    from mocap_studio.gui.recognition_form import ShrinkingComboBox

    assert view.minimumSizeHint().width() <= 800
    form = view.form
    for box in (form.protocol_box, form.features_box, form.method_box, form.mode_box, form.sets_box):
        assert isinstance(box, ShrinkingComboBox) and box.minimumSizeHint().width() < box.sizeHint().width()
    view.model.open_dataset(leg_sets[0])
    fill_form(view, protocol="loo", method="la", features="paper")
    run_and_wait(qtbot, view)
    header = view.heatmap.horizontalHeader()
    names = [view.heatmap.horizontalHeaderItem(c).text() for c in range(view.heatmap.columnCount())]
    assert all("\n" not in n for n in names)
    assert header.sizeHint().height() >= max(header.fontMetrics().horizontalAdvance(n) for n in names)

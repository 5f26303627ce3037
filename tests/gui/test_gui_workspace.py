"""The review window driven through its widgets on small synthetic datasets (pytest-qt, Xvfb)."""

from __future__ import annotations

import numpy as np
import pytest

from support.gui_support import average, make_window, wait_idle
from support.review_datasets import write_broken_dataset, write_group

pytestmark = [pytest.mark.gui, pytest.mark.usefixtures("private_window_config")]

GROUP = "session1/kick_left"


@pytest.fixture
def window(qtbot, tmp_path):
    return make_window(qtbot, tmp_path)


def test_empty_window_shows_the_welcome_pane_and_remembers_datasets(qtbot, tmp_path, dataset):
    first = make_window(qtbot, tmp_path, name="shared.ini")
    assert first.stack.currentWidget() is first.welcome
    assert first.welcome.recent.count() == 0
    first.open_dataset(dataset)
    assert first.stack.currentWidget() is first.review_splitter
    assert str(dataset) in first.windowTitle()
    first.resize(first.minimumSizeHint().width() + 37, first.minimumSizeHint().height() + 21)
    expected = first.size()
    first.close()
    second = make_window(qtbot, tmp_path, name="shared.ini")
    assert second.recent.paths() == [str(dataset.resolve())]
    assert second.welcome.recent.item(0).data(0x0100) == str(dataset.resolve())
    assert second.size() == expected  # geometry restored from QSettings
    second.welcome.openPathRequested.emit(str(dataset))  # what a double-click on the recent entry does
    assert second.workspace.dataset is not None


def test_a_dropped_folder_opens(window, dataset):
    from PySide6.QtCore import QMimeData, QPointF, Qt, QUrl
    from PySide6.QtGui import QDropEvent

    mime = QMimeData()
    mime.setUrls([QUrl.fromLocalFile(str(dataset))])
    event = QDropEvent(QPointF(50, 50), Qt.CopyAction, mime, Qt.LeftButton, Qt.NoModifier)
    window.dropEvent(event)
    assert window.workspace.dataset.root == dataset


def test_tree_shows_counts_frames_states_and_broken_files(window, tmp_path, qtbot):
    broken = write_broken_dataset(tmp_path / "broken")
    window.open_dataset(tmp_path / "broken")
    group_item = window.tree.group_items["mixed"]
    texts = {group_item.child(i).text(0): group_item.child(i) for i in range(group_item.childCount())}
    assert group_item.text(1) == "4 rec. · 3 broken"
    for rel in broken:
        item = texts[rel.split("/")[-1]]
        assert item.text(1) == "unreadable"
        assert rel in item.toolTip(0)  # the message with file and line
    assert texts["sample1.bvh"].text(1) == "63 frames"
    assert group_item.text(2) == "not averaged"
    logged = " ".join(window.log_pane.errors())
    assert all(rel in logged for rel in broken)
    result = average(qtbot, window, "mixed")  # the readable rest of the group works
    assert len(result.recording_names) == 4
    assert group_item.text(2).startswith(("averaged", "flagged"))


def test_plots_show_every_stage_and_the_templates_and_update_in_place(window, dataset, qtbot):
    from mocap_studio.review.plot_data import BAND_SD, STAGES

    window.open_dataset(dataset)
    result = average(qtbot, window, GROUP)
    plots = window.plots
    items = {stage: list(plots.recording_items[stage]) for stage in STAGES}
    la_item = plots.template_items["la"]
    for channel in ("Chest.Rz", "LeftArm.Ry"):
        window.view.select_channel(channel)
        assert plots.channel() == channel
        for stage in STAGES:
            assert plots.recording_items[stage] == items[stage]  # the same items, fed new data
            assert len(items[stage]) == 5
            expected = getattr(result.stages[channel], stage)
            for k, item in enumerate(items[stage]):
                x, y = item.getData()
                np.testing.assert_array_equal(y, expected[k])
                np.testing.assert_allclose(x, np.arange(result.frames) * result.frame_time)
        assert plots.template_items["la"] is la_item
        np.testing.assert_array_equal(la_item.getData()[1], result.curves["la"][channel])
        np.testing.assert_array_equal(plots.template_items["na"].getData()[1], result.curves["na"][channel])
        sd = np.sqrt(result.la_variance[channel])
        np.testing.assert_allclose(plots._band_high.getData()[1], result.curves["la"][channel] + BAND_SD * sd)
        assert [label.text for _, label in plots.legend.items] == [
            f"X{k + 1} sample{k}" for k in range(5)
        ]  # number and file
    # the joint and axis pickers and the channel list choose channels too
    plots.joint_box.setCurrentText("Head")
    plots.axis_box.setCurrentText("Rx")
    assert window.workspace.current_channel == "Head.Rx"
    plots.channel_list.setCurrentRow(result.channels.index("LeftLeg.Rz"))
    assert window.workspace.current_channel == "LeftLeg.Rz"


def test_time_cursor_snaps_to_frames_and_arrows_step(window, dataset, qtbot):
    from PySide6.QtCore import Qt

    window.open_dataset(dataset)
    result = average(qtbot, window, GROUP)
    seen = []
    window.plots.frameChanged.connect(seen.append)
    window.plots.cursors[1].setValue(0.234)  # what a drag does
    assert seen[-1] == 23 and window.plots.frame() == 23
    assert all(c.value() == pytest.approx(23 * result.frame_time) for c in window.plots.cursors)
    qtbot.waitActive(window)
    window.tree.setFocus()
    before = window.plots.frame()
    qtbot.keyClick(window.tree, Qt.Key_Right)
    qtbot.waitUntil(lambda: window.plots.frame() == before + 1, timeout=2000)
    qtbot.keyClick(window.tree, Qt.Key_Left)
    qtbot.keyClick(window.tree, Qt.Key_Left)
    qtbot.waitUntil(lambda: window.plots.frame() == before - 1, timeout=2000)
    # in the note field the arrows move the text cursor, not the frame
    window.notes_pane.setEnabled(True)
    window.notes_pane.note.setFocus()
    qtbot.keyClick(window.notes_pane.note, Qt.Key_Left)
    qtbot.wait(50)
    assert window.plots.frame() == before - 1


def test_worker_errors_are_messages_not_crashes(window, tmp_path, qtbot):
    root = tmp_path / "errors"
    write_group(root / "lonely", count=1)
    write_group(root / "fine", count=3)
    window.open_dataset(root)
    window.view.select_group("lonely")
    window.average_current()
    wait_idle(qtbot, window)
    assert "at least 2" in window.last_message
    assert window.tree.group_items["lonely"].text(2) == "error"
    assert any("at least 2" in m for m in window.log_pane.errors())
    average(qtbot, window, "fine")  # the window carries on


def test_average_all_with_progress_and_cancel(window, dataset, qtbot):
    window.open_dataset(dataset)
    progress = []
    window.controller.progress.connect(lambda group, done, total, message: progress.append((group, done, total)))
    window.average_all()
    assert window.averaging_status.progress.isVisible()
    wait_idle(qtbot, window)
    assert {g for g, _, _ in progress} == set(window.workspace.group_paths())
    assert all(window.workspace.result(g) is not None for g in window.workspace.group_paths())
    assert not window.averaging_status.progress.isVisible()
    # cancel: a new parameter set, average all, cancel at once: nothing is half-installed
    from dataclasses import replace

    window.workspace.set_parameters(replace(window.workspace.parameters, correction_tolerance=150.0))
    window.average_all()
    window.averaging_status.cancel_button.click()
    wait_idle(qtbot, window)
    states = [window.workspace.group_state(g).value for g in window.workspace.group_paths()]
    assert "running" not in states
    assert states.count("stale") >= 2  # at most the group that was already running finished


def test_parameters_mark_results_stale_and_rerun(window, dataset, qtbot):
    window.open_dataset(dataset)
    average(qtbot, window, GROUP)
    pane = window.parameters_pane
    pane.editors["correction_tolerance"].setValue(100.0)
    pane.editors["channel_set"].setCurrentText("all")
    assert pane.apply_button.isEnabled()
    pane.apply_button.click()
    assert window.workspace.parameters.correction_tolerance == 100.0
    assert window.tree.group_items[GROUP].text(2) == "stale"
    assert "Re-run" in pane.stale_label.text()
    pane.rerun_button.click()
    wait_idle(qtbot, window)
    assert window.workspace.result(GROUP).parameters.correction_tolerance == 100.0
    assert pane.stale_label.text() == ""


def test_flag_unflag_lcac_and_undo_from_the_flags_pane(window, dataset, qtbot):
    window.open_dataset(dataset)
    result = average(qtbot, window, GROUP)
    pane = window.flags_pane
    window.view.select_channel("Head.Ry")
    pane.flag_button.click()
    channels = [pane.flag_list.topLevelItem(i).data(0, 0x0100) for i in range(pane.flag_list.topLevelItemCount())]
    assert "Head.Ry" in channels
    assert "⚑" in window.plots.channel_list.item(result.channels.index("Head.Ry")).text()

    before = result.curves["na"]["Head.Ry"].copy()
    pane.select_channels(["Head.Ry"])
    assert pane.companion.itemData(0) == "" and "default" in pane.companion.itemText(0)
    pane.targets.setCurrentIndex(2)  # NA only
    pane.apply_button.click()
    # the flag by hand is an edit too, before the LCAC
    assert [(e.kind, e.channel) for e in result.edits] == [("flag", "Head.Ry"), ("lcac", "Head.Ry")]
    assert result.edits[1].targets == ("na",)
    assert pane.edit_list.count() == 2
    assert window.plots.before_items["na"].isVisible()  # before and after at once
    np.testing.assert_array_equal(window.plots.before_items["na"].getData()[1], before)
    assert "✎" in window.tree.group_items[GROUP].text(2)

    undo_button = pane.edit_list.itemWidget(pane.edit_list.item(1)).findChildren(type(pane.apply_button))[0]
    undo_button.click()
    assert [e.kind for e in result.edits] == ["flag"] and pane.edit_list.count() == 1
    np.testing.assert_array_equal(result.curves["na"]["Head.Ry"], before)
    assert not window.plots.before_items["na"].isVisible()
    assert pane.redo_button.isEnabled()
    pane.redo_button.click()
    assert len(result.edits) == 2

    pane.select_channels(["Head.Ry"])
    pane.unflag_button.click()
    assert "Head.Ry" not in result.flagged_channels()


def test_lcac_on_several_channels_with_a_chosen_companion(window, dataset, qtbot):
    window.open_dataset(dataset)
    result = average(qtbot, window, GROUP)
    for channel in ("Chest.Rz", "Chest.Rx"):
        window.workspace.set_manual_flag(channel, True)
    pane = window.flags_pane
    pane.select_channels(["Chest.Rz", "Chest.Rx"])
    window.view.select_channel(
        "Chest.Rz"
    )  # a ctrl-click on a row shows its channel: LCAC acts on the selection it is in
    pane.companion.setCurrentIndex(pane.companion.findData("Chest.Ry"))
    pane.apply_button.click()
    lcac = [e for e in result.edits if e.kind == "lcac"]  # after the two flags by hand
    assert sorted((e.channel, e.companion) for e in lcac) == [("Chest.Rx", "Chest.Ry"), ("Chest.Rz", "Chest.Ry")]


def test_metrics_table_sorts_by_value_and_cells_open_group_and_channel(window, dataset, qtbot):
    window.open_dataset(dataset)
    first = average(qtbot, window, GROUP)
    average(qtbot, window, "session2/punch")
    window.view.select_group(GROUP)
    table = window.metrics_pane.group_table
    assert table.rowCount() == len(first.channels)
    table.sortItems(1)  # RMSD LA ascending
    values = [table.item(r, 1).value for r in range(table.rowCount())]
    assert values == sorted(values)
    assert values[0] == min(m.rmsd for m in first.metrics["la"].values())
    window.metrics_pane.refresh_dataset()
    heatmap = window.metrics_pane.heatmap
    assert heatmap.rowCount() == 2 and heatmap.columnCount() == len(first.channels)
    column = first.channels.index("Head.Rz")
    window.metrics_pane.heatmap.cellClicked.emit(1, column)
    assert window.workspace.current_group == "session2/punch"
    assert window.plots.channel() == "Head.Rz"
    assert window.metrics_pane.table1.item(0, 0).text() != "—"


def test_review_status_and_note_survive_closing_the_window(qtbot, tmp_path, dataset):
    first = make_window(qtbot, tmp_path)
    first.open_dataset(dataset)
    result = average(qtbot, first, GROUP)
    first.view.select_channel("Chest.Rz")
    first.flags_pane.select_channels([])
    first.flags_pane.apply_button.click()  # LCAC on the channel shown
    assert len(result.edits) == 1
    first.notes_pane.status_buttons["needs work"].click()
    qtbot.keyClicks(first.notes_pane.note, "hips jerky at 0.4 s")
    first.close()  # flushes the note; the session was saved after every edit

    second = make_window(qtbot, tmp_path, name="other.ini")
    second.open_dataset(dataset)
    assert second.workspace.current_group == GROUP
    assert second.notes_pane.note.toPlainText() == "hips jerky at 0.4 s"
    assert second.notes_pane.status_buttons["needs work"].isChecked()
    assert second.tree.group_items[GROUP].text(3) == "needs work"
    restored = average(qtbot, second, GROUP)
    assert [e.channel for e in restored.edits] == ["Chest.Rz"]
    assert second.flags_pane.edit_list.count() == 1
    np.testing.assert_allclose(restored.curves["la"]["Chest.Rz"], result.curves["la"]["Chest.Rz"])


def test_exports(window, dataset, qtbot, tmp_path):
    from PySide6.QtGui import QImage

    from mocap_studio.core.bvh import read_bvh

    window.open_dataset(dataset)
    result = average(qtbot, window, GROUP)
    written = window.exports.templates(tmp_path / "out", "bvh")
    assert [p.parent for p in written] == [tmp_path / "out" / GROUP] * 2
    np.testing.assert_allclose(read_bvh(written[0]).motion, result.template("la").motion, atol=1e-5)
    window.workspace.export_report(tmp_path / "report.json")
    for what in ("plots", "metrics", "window"):
        path = window.exports.png(what, tmp_path / f"{what}.png")
        image = QImage(str(path))
        assert not image.isNull() and image.width() > 200 and image.height() > 100


def test_bad_commands_give_messages(window, tmp_path):
    window.guarded(lambda: window.open_dataset(tmp_path / "missing"))
    assert "not a folder" in window.last_message
    window.guarded(window.average_current)
    assert window.last_message


KILLED_SESSION_SCRIPT = """
import os, sys
from pathlib import Path
from PySide6.QtCore import QSettings
from mocap_studio.gui.app import application
app = application()
from mocap_studio.gui.main_window import MainWindow
from mocap_studio.gui.smoke_test import pump, wait_until
window = MainWindow(settings=QSettings(sys.argv[2], QSettings.IniFormat), auto_average=False, optional_views=())
window.quiet = True
window.show()
window.open_dataset(sys.argv[1])
window.view.select_group("session1/kick_left")
window.average_current()
wait_until(lambda: not window.controller.busy, 60, "averaging")
window.view.select_channel("Head.Rz")
window.flags_pane.apply_button.click()
window.notes_pane.status_buttons["approved"].click()
window.notes_pane.note.setPlainText("checked in 3D")
window.notes_pane.flush()
assert len(window.workspace.result().edits) == 1
os._exit(9)  # killed: no close event, no final save
"""


def test_a_killed_window_loses_nothing_shown_as_done(qtbot, tmp_path, dataset):
    import os
    import subprocess
    import sys

    script = tmp_path / "killed.py"
    script.write_text(KILLED_SESSION_SCRIPT)
    env = dict(os.environ, XDG_CONFIG_HOME=str(tmp_path / "config"))
    run = subprocess.run(
        [sys.executable, str(script), str(dataset), str(tmp_path / "killed.ini")],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert run.returncode == 9, run.stderr
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    assert window.workspace.status(GROUP) == "approved"
    assert window.notes_pane.note.toPlainText() == "checked in 3D"
    result = average(qtbot, window, GROUP)
    assert [(e.channel, e.targets) for e in result.edits] == [("Head.Rz", ("la", "na"))]
    assert window.plots.channel() == "Head.Rz"

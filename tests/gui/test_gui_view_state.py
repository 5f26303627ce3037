"""The window shows the view model and changes it only through its commands: what a user chose
(group, channel, frame, camera, templates) comes back when the dataset is opened again, and
typing that is saved late lands on the group it was typed for."""

from __future__ import annotations

import pytest

from support.gui_support import average, make_window

pytestmark = [pytest.mark.gui, pytest.mark.usefixtures("private_window_config")]

PUNCH = "session2/punch"  # not the first group: a lost selection would fall back to the first


def choose_in_list(widget, text):
    matches = [i for i in range(widget.count()) if widget.item(i).text().split(" ")[0] == text]
    widget.setCurrentRow(matches[0])


def test_what_was_shown_comes_back_when_the_dataset_is_opened_again(qtbot, tmp_path, dataset):
    first = make_window(qtbot, tmp_path, name="first.ini")
    first.open_dataset(dataset)
    first.tree.setCurrentItem(first.tree.group_items[PUNCH])  # a click in the tree
    assert first.view.group == PUNCH
    result = average(qtbot, first, PUNCH)
    choose_in_list(first.plots.channel_list, "Head.Ry")
    first.plots.cursors[0].setValue(17 * result.frame_time)  # a drag of the time cursor
    viewer = first.viewer
    drawn = viewer is not None and viewer.available()
    if drawn:
        qtbot.waitUntil(lambda: viewer.result is result, timeout=10000)  # the controls work once the scene is there
        next(b for b in viewer.options.camera_buttons.buttons() if b.text() == "Top").click()
        box = viewer.options.template_box
        box.setCurrentIndex(box.findText("NA only"))
    assert (first.view.channel, first.view.playback.frame) == ("Head.Ry", 17)
    first.close()

    second = make_window(qtbot, tmp_path, name="second.ini")
    second.open_dataset(dataset)
    assert second.tree.currentItem() is second.tree.group_items[PUNCH]
    average(qtbot, second, PUNCH)
    assert second.plots.channel() == "Head.Ry" and second.plots.channel_list.currentItem().text().startswith("Head.Ry")
    assert second.plots.frame() == 17
    if drawn:
        qtbot.waitUntil(lambda: second.viewer.result is second.workspace.result(PUNCH), timeout=10000)
        assert second.viewer.frame() == 17
        checked = [b.text() for b in second.viewer.options.camera_buttons.buttons() if b.isChecked()]
        assert checked == ["Top"] and second.viewer.options.template_box.currentText() == "NA only"
        assert [t.key for t in second.viewer.scene.templates if t.visible] == ["na"]


def test_a_note_typed_before_switching_groups_stays_with_its_group(qtbot, tmp_path, dataset):
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    first = window.view.group
    qtbot.keyClicks(window.notes_pane.note, "left arm late")  # saved a moment after the last key
    window.tree.setCurrentItem(window.tree.group_items[PUNCH])  # before that moment
    assert window.workspace.note(first) == "left arm late"
    assert window.workspace.note(PUNCH) == "" and window.notes_pane.note.toPlainText() == ""


def test_the_tabs_and_the_view_model_agree(qtbot, tmp_path, dataset):
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    window.tabs.setCurrentWidget(window.metrics_pane)
    assert window.view.page == "metrics"
    window.open_cell(PUNCH, "Chest.Rz")  # a click on a heatmap cell
    assert window.tabs.currentWidget() is window.stack and window.view.page == "review"
    assert (window.view.group, window.view.channel) == (PUNCH, "Chest.Rz")

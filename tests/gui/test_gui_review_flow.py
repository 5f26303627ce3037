"""Driven as a coach drives the window (clicks and keys, pytest-qt under Xvfb): LCAC on
the channel on screen, a reopened dataset at a glance, the culprit recording found, honest
legends, no silent waits, triage keys, and the printable report."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt

from support.gui_support import average, make_window, wait_idle
from support.review_datasets import write_group

pytestmark = [pytest.mark.gui, pytest.mark.usefixtures("private_window_config")]

GROUP, OTHER = "session1/kick_left", "session1/kick_right"


@pytest.fixture
def window(qtbot, tmp_path):
    return make_window(qtbot, tmp_path)


def click_row(qtbot, widget, item):
    qtbot.mouseClick(widget.viewport(), Qt.LeftButton, pos=widget.visualItemRect(item).center())


def flag_row(pane, channel):
    return next(
        pane.flag_list.topLevelItem(i)
        for i in range(pane.flag_list.topLevelItemCount())
        if pane.flag_list.topLevelItem(i).data(0, Qt.UserRole) == channel
    )


def click_scene(qtbot, graphics, scene_point):
    qtbot.mouseClick(graphics.viewport(), Qt.LeftButton, pos=graphics.mapFromScene(scene_point))


def hover_scene(graphics, scene_point):
    """The pointer over a point, no button down (QTest.mouseMove moves no pointer under Xvfb)."""
    from PySide6.QtCore import QEvent
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication

    pos = QPointF(graphics.mapFromScene(scene_point))
    event = QMouseEvent(
        QEvent.MouseMove,
        pos,
        QPointF(graphics.viewport().mapToGlobal(pos.toPoint())),
        Qt.NoButton,
        Qt.NoButton,
        Qt.NoModifier,
    )
    QApplication.sendEvent(graphics.viewport(), event)


def test_lcac_changes_the_channel_on_screen_and_says_so_before_the_click(window, dataset, qtbot):
    window.open_dataset(dataset)
    result = average(qtbot, window, GROUP)
    for channel in ("Chest.Rz", "Head.Ry"):
        window.workspace.set_manual_flag(channel, True)
    pane, plots = window.flags_pane, window.plots
    click_row(qtbot, pane.flag_list, flag_row(pane, "Chest.Rz"))  # a flagged row
    assert window.view.channel == "Chest.Rz" and pane.selected_channels() == ["Chest.Rz"]
    row = result.channels.index("Head.Rx")
    click_row(qtbot, plots.channel_list, plots.channel_list.item(row))  # then another channel in the list
    assert plots.channel() == "Head.Rx"
    assert pane.apply_button.text() == "Apply LCAC to Head.Rx" and "Head.Rx" in pane.lcac_target.text()
    assert pane.selected_channels() == []  # the hidden selection is gone
    pane.apply_button.click()
    assert [(e.kind, e.channel) for e in result.edits if e.kind == "lcac"] == [("lcac", "Head.Rx")]

    click_row(qtbot, pane.flag_list, flag_row(pane, "Head.Ry"))
    other = average(qtbot, window, OTHER)  # another group: nothing selected there by name
    window.workspace.set_manual_flag("Head.Ry", True, OTHER)
    assert window.view.group == OTHER and pane.selected_channels() in ([], [window.view.channel])
    assert pane.lcac_channels() == [window.view.channel]
    assert other.group_path == OTHER


def test_a_reopened_dataset_shows_every_group_at_once_on_the_last_group_channel_and_frame(
    qtbot, tmp_path, dataset, monkeypatch
):
    first = make_window(qtbot, tmp_path, name="one.ini")
    first.open_dataset(dataset)
    first.average_all()
    wait_idle(qtbot, first)
    first.tree.scrollToItem(first.tree.group_items[OTHER])
    click_row(qtbot, first.tree, first.tree.group_items[OTHER])  # as a coach leaves it: a group, a channel, a frame
    channels = first.plots.channel_list
    channels.scrollToItem(channels.item(first.workspace.result(OTHER).channels.index("Chest.Rz")))
    click_row(qtbot, channels, channels.item(first.workspace.result(OTHER).channels.index("Chest.Rz")))
    first.flags_pane.apply_button.click()
    first.view.playback.set_frame(0)
    for _ in range(17):
        qtbot.keyClick(first, Qt.Key_Right)
    assert (first.view.group, first.view.channel, first.view.playback.frame) == (OTHER, "Chest.Rz", 17)
    labels = {g: first.tree.group_items[g].text(2) for g in first.workspace.group_paths()}
    first.close()

    from mocap_studio.gui.averaging_queue import AveragingController

    asked = []
    monkeypatch.setattr(AveragingController, "request", lambda self, groups: asked.extend(groups))
    second = make_window(qtbot, tmp_path, name="two.ini", auto_average=True)
    second.open_dataset(dataset)
    assert {g: second.tree.group_items[g].text(2) for g in second.workspace.group_paths()} == labels
    assert all(not text.startswith("not averaged") for text in labels.values())
    assert "✎1" in second.tree.group_items[OTHER].text(2)  # the edit mark, at once
    assert asked == []  # nothing averaged again
    assert (second.view.group, second.plots.channel(), second.view.playback.frame) == (OTHER, "Chest.Rz", 17)
    assert second.plots.plot_stack.currentWidget() is second.plots.graphics
    assert "LCAC on Chest.Rz" in second.plots.title.text()


def _curve_point(plots, stage, k, frame):
    box = plots.plots[stage].getViewBox()
    values = plots.recording_items[stage][k].getData()[1]
    return box.mapViewToScene(QPointF(frame * plots._result.frame_time, float(values[frame])))


def _frame_where_apart(plots, stage, k):
    """The frame where recording k's curve is farthest from every other one (an unambiguous click)."""
    values = np.array([item.getData()[1] for item in plots.recording_items[stage]])
    gaps = np.min(np.abs(np.delete(values, k, axis=0) - values[k]), axis=0)
    return int(np.argmax(gaps[1:-1])) + 1


def test_the_culprit_recording_is_found_from_its_curve_legend_and_reason_and_left_out(
    window, dataset, qtbot, tmp_path, monkeypatch
):
    window.open_dataset(dataset)
    result = average(qtbot, window, GROUP)
    plots, view = window.plots, window.view
    assert all(label.text.startswith(f"X{k + 1} ") for k, (_, label) in enumerate(plots.legend.items))
    names = [label.text.split(" ", 1)[1] for _, label in plots.legend.items]
    assert names == [n.rsplit("/", 1)[-1].removesuffix(".bvh") for n in result.recording_names]  # names, not only X3
    frame = _frame_where_apart(plots, "rescaled", 2)
    from mocap_studio.gui.plot_items import HOVER_WIDTH, NORMAL_WIDTH

    hover_scene(plots.graphics, _curve_point(plots, "rescaled", 2, frame))
    qtbot.waitUntil(lambda: plots.hovered == 2, timeout=3000)  # the pointer over a curve names it
    assert plots.recording_items["raw"][2].opts["pen"].widthF() == HOVER_WIDTH
    assert plots.recording_items["raw"][0].opts["pen"].widthF() == NORMAL_WIDTH and plots.end_labels[2].isVisible()
    click_scene(qtbot, plots.graphics, _curve_point(plots, "rescaled", 2, frame))
    assert view.focus == 2  # the curve clicked
    pens = [item.opts["pen"] for item in plots.recording_items["raw"]]
    assert pens[2].widthF() > pens[0].widthF() and pens[0].color().alpha() < pens[2].color().alpha()  # dimmed others
    sample = plots.legend.items[3][0]
    click_scene(qtbot, plots.graphics, sample.mapToScene(sample.boundingRect().center()))
    assert view.focus == 3  # its legend entry
    assert plots.recording_bar.combo.currentIndex() == 4

    window.workspace.set_manual_flag("Chest.Rz", True)
    view.select_channel("Chest.Rz")
    flag = result.flags_of("Chest.Rz")
    pane = window.flags_pane
    if flag and flag[0].recordings:
        k = flag[0].recordings[0]
        assert f"href='rec:{k}'" in pane.reasons.text()
        pane.reasons.linkActivated.emit(f"rec:{k}")
        assert view.focus == k

    view.focus_recording(1)
    qtbot.keyClick(window, Qt.Key_S)  # solo
    assert view.solo and not plots.recording_items["raw"][0].isVisible() and plots.recording_items["raw"][1].isVisible()
    qtbot.keyClick(window, Qt.Key_Escape)
    assert view.focus is None and all(item.isVisible() for item in plots.recording_items["raw"])

    from mocap_studio.gui import review_commands

    monkeypatch.setattr(review_commands, "ask_text", lambda *a: "duplicate of X1")
    view.focus_recording(1)
    left_out = result.recording_names[1]
    plots.recording_bar.exclude_button.click()
    wait_idle(qtbot, window)
    again = window.workspace.result(GROUP)
    assert (
        again is not None
        and left_out not in again.recording_names
        and len(again.recording_names) == len(result.recording_names) - 1
    )
    saved = window.workspace.session.to_json()["groups"][GROUP]["edits"]
    assert {"kind": "exclude_recording", "recording": left_out, "reason": "duplicate of X1"} in saved
    report = window.exports.review_report(tmp_path / "review.html").read_text()
    assert left_out in report and "duplicate of X1" in report


def test_legends_show_what_is_drawn_and_a_flat_channel_keeps_its_degrees(window, tmp_path, qtbot):
    from PySide6.QtGui import QImage, QPainter

    from mocap_studio.core.bvh import read_bvh, write_bvh

    paths = write_group(tmp_path / "flat" / "g", count=4)
    for path in paths:  # one channel barely moves: a thousandth of a degree
        recording = read_bvh(path)
        column = recording.skeleton.channel_index("Head.Rx")
        recording.motion[:, column] = 0.001 * np.sin(np.arange(recording.frames) / 5.0)
        write_bvh(recording, path)
    window.open_dataset(tmp_path / "flat")
    average(qtbot, window, "g")
    window.view.select_channel("Head.Rx")
    plots = window.plots
    qtbot.wait(50)
    for plot in plots.plots.values():
        axis = plot.getAxis("left")
        assert "x0.001" not in axis.labelString() and "e-" not in axis.labelString()
        low, high = plot.getViewBox().viewRange()[1]
        assert high - low >= 1.99  # shown on degrees, not on thousandths of one
    titles = [label.text for _, label in plots.template_legend.items]
    assert titles[:2] == ["LA (Kalman)", "NA (DBA)"]
    for sample, _ in plots.template_legend.items[:2]:
        image = QImage(22, 22, QImage.Format_ARGB32)
        image.fill(0)
        painter = QPainter(image)
        sample.paint(painter)
        painter.end()
        colour = sample.item.opts["pen"].color()
        pixel = image.pixelColor(10, 11)
        assert (pixel.red(), pixel.green(), pixel.blue()) == (
            colour.red(),
            colour.green(),
            colour.blue(),
        )  # a line, no "hidden" eye
    assert plots.frame_axis.tickStrings([0.0, 0.1], 1, 0.1) == ["1", f"{round(0.1 / plots._result.frame_time) + 1}"]


def test_no_silent_waits_first_run_empty_folder_and_a_single_recording(qtbot, tmp_path, dataset, monkeypatch):
    import threading

    from mocap_studio.gui import averaging_status

    release = threading.Event()
    monkeypatch.setattr(averaging_status, "WARM_UP", averaging_status._WarmUpThread())

    def slow_warm_up(progress):
        progress(0.31, "NA (DTW barycenter averaging)")
        return release.wait(20) and 0.0

    monkeypatch.setattr(averaging_status, "warm_up_engine", slow_warm_up)
    window = make_window(qtbot, tmp_path)
    qtbot.waitUntil(lambda: window.welcome.preparing_label.isVisible(), timeout=5000)
    qtbot.waitUntil(lambda: window.welcome.preparing_bar.value() == 31, timeout=5000)
    text = window.welcome.preparing_label.text()
    assert "first run only" in text and "step 2 of 4, compiling NA (DTW barycenter averaging); about" in text
    assert " left." in text
    release.set()
    qtbot.waitUntil(lambda: not window.welcome.preparing_label.isVisible(), timeout=5000)

    window.open_dataset(dataset)
    average(qtbot, window, GROUP)
    assert window.plots.recording_items["raw"][0].getData()[0] is not None
    (tmp_path / "empty").mkdir()
    window.open_dataset(tmp_path / "empty")
    assert "no BVH recordings" in window.last_message
    assert window.plots.plot_stack.currentWidget() is window.plots.message
    assert "no BVH recordings" in window.plots.message.text()
    assert all(len(item.getData()[0] or []) == 0 for item in window.plots.recording_items["raw"])

    write_group(tmp_path / "single" / "alone", count=1)
    write_group(tmp_path / "single" / "pair", count=2)
    window.open_dataset(tmp_path / "single")
    window.view.select_group("alone")
    assert window.plots.plot_stack.currentWidget() is window.plots.message
    assert "1 readable recording" in window.plots.message.text()
    assert window.plots.legend.items == [] and window.plots.template_legend.items == []


def test_triage_from_the_keyboard_and_a_help_menu(window, dataset, qtbot):
    window.open_dataset(dataset)
    average(qtbot, window, GROUP)
    average(qtbot, window, OTHER)
    workspace, view = window.workspace, window.view
    for group, channel in ((GROUP, "Chest.Rz"), (GROUP, "Head.Ry"), (OTHER, "Chest.Rx")):
        workspace.set_manual_flag(channel, True, group)
    view.select_group(GROUP)
    view.select_channel(workspace.result(GROUP).channels[0])
    stops = [(g, c) for g in (GROUP, OTHER) for c in workspace.flagged_channels(g)]
    qtbot.keyClick(window, Qt.Key_N)
    assert (view.group, view.channel) == stops[0 if stops[0][1] != workspace.result(GROUP).channels[0] else 1]
    here = stops.index((view.group, view.channel))
    qtbot.keyClick(window, Qt.Key_N)
    assert (view.group, view.channel) == stops[here + 1]
    qtbot.keyClick(window, Qt.Key_N, Qt.ShiftModifier)
    assert (view.group, view.channel) == stops[here]
    for _ in range(len(stops) - here - 1):
        qtbot.keyClick(window, Qt.Key_N)
    assert (view.group, view.channel) == stops[-1] and view.group == OTHER  # into the next group

    from mocap_studio.core.edits import resolution_of

    qtbot.keyClick(window, Qt.Key_R)
    assert resolution_of(workspace.edits(OTHER), view.channel) is not None
    assert window.flags_pane.resolve_button.text() == "Reopen"
    qtbot.keyClick(window, Qt.Key_A)
    assert workspace.status(OTHER) == "approved" and window.tree.group_items[OTHER].text(3) == "approved"
    qtbot.keyClick(window, Qt.Key_W)
    assert workspace.status(OTHER) == "needs work"

    from mocap_studio.gui.window_menus import shortcut_rows

    menus = [a.text().replace("&", "") for a in window.menuBar().actions()]
    assert menus[-1] == "Help"
    rows = dict((what, keys) for keys, what in shortcut_rows(window))
    assert rows["Next flagged channel"] == "N" and rows["Previous flagged channel"] == "Shift+N"
    window.actions_.about.trigger()
    assert window.last_message == "About MoCap Studio"


def test_the_review_report_from_the_window_and_the_command_line(window, dataset, qtbot, tmp_path):
    import base64
    import subprocess
    import sys

    window.open_dataset(dataset)
    result = average(qtbot, window, GROUP)
    workspace = window.workspace
    workspace.set_manual_flag("Chest.Rz", True)
    workspace.apply_lcac("Chest.Rz")
    window.review_commands.resolve(["Chest.Rz"], True)
    workspace.set_status("needs work")
    workspace.set_note("the kick's chest rotation jumps; LCAC fixes it")
    text = window.exports.review_report(tmp_path / "r.html").read_text()
    lcac = next(r for r in result.applied if r.edit.kind == "lcac")
    before, after = lcac.before["la"]["Chest.Rz"].rmsd, lcac.after["la"]["Chest.Rz"].rmsd
    assert f"RMSD {before:.2f}° → {after:.2f}°" in text
    assert "needs work" in text and "LCAC fixes it" in text and ">resolved<" in text
    assert "Table 1" in text and "RMSD, LA (degrees)" in text
    images = text.count("src='data:image/png;base64,")
    assert images >= 5  # four heatmaps and the still of the averaged group
    assert "http" not in text.replace("https://", "").split("<style>")[0]  # nothing fetched from elsewhere
    first = text.split("base64,", 1)[1].split("'", 1)[0]
    assert base64.b64decode(first)[:8] == b"\x89PNG\r\n\x1a\n"

    window.close()  # the session is saved; the command line reads it and the cached results
    from mocap_studio.core.edits import resolution_of
    from mocap_studio.review.workspace import Workspace

    reread = Workspace()
    reread.autosave = False
    reread.open_dataset(dataset)
    assert resolution_of(reread.edits(GROUP), "Chest.Rz") is not None  # the resolution (no note) survives
    assert not list(dataset.glob("*set-aside*"))  # and nothing of the session was put aside
    out = tmp_path / "r.pdf"
    run = subprocess.run(
        [sys.executable, "-m", "mocap_studio", "report", str(dataset), "--out", str(out), "--no-average"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    assert out.read_bytes()[:5] == b"%PDF-" and out.stat().st_size > 20000
    bad = subprocess.run(
        [sys.executable, "-m", "mocap_studio", "report", str(dataset), "--out", str(tmp_path / "r.txt")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and ".html or .pdf" in bad.stderr

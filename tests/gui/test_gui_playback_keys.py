"""The playback keys act on the page on top, as a user presses them.

Before, Space on the Compare tab played the hidden Review tab's 3D view and the arrows moved
nothing the user could see.
"""

from __future__ import annotations

import pytest
from PySide6.QtCore import Qt

from support.gui_support import average, make_window
from support.review_synthetic import synthetic_recordings

pytestmark = pytest.mark.gui


def click_tab(qtbot, window, title: str) -> None:
    bar = window.tabs.tabBar()
    index = next(i for i in range(bar.count()) if bar.tabText(i) == title)
    qtbot.mouseClick(bar, Qt.LeftButton, pos=bar.tabRect(index).center())


def compare_page_with_a_pair(qtbot, window):
    from mocap_studio.recognition.compare_scene import CompareScene

    template, recording = synthetic_recordings(2, 40, seed=1)
    click_tab(qtbot, window, "Compare")
    window.workspace.compare.show(
        CompareScene.build(template, recording), template_name="master", recording_name="student"
    )
    window.activateWindow()
    window.compare_view.setFocus()
    return window.compare_view.playback


def test_space_and_arrows_drive_the_compare_tab_when_it_is_on_top(qtbot, tmp_path, dataset, private_window_config):
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    average(qtbot, window, "session1/kick_left")
    if window.viewer is None or window.compare_view is None:
        pytest.skip("the 3D and compare views are left out here")
    qtbot.waitUntil(lambda: window.viewer.result is window.workspace.result("session1/kick_left"), timeout=30000)
    review = window.view.playback
    compare = compare_page_with_a_pair(qtbot, window)
    assert window.view.page == "compare"
    review_frame = review.frame

    qtbot.keyClick(window.compare_view, Qt.Key_Right)
    qtbot.keyClick(window.compare_view, Qt.Key_Right)
    assert compare.frame == 2
    qtbot.keyClick(window.compare_view, Qt.Key_Left)
    assert compare.frame == 1
    qtbot.keyClick(window.compare_view, Qt.Key_Space)
    assert compare.playing
    assert not review.playing and review.frame == review_frame  # the hidden review stays put
    qtbot.keyClick(window.compare_view, Qt.Key_Space)
    assert not compare.playing

    click_tab(qtbot, window, "Review")  # back on the review page the keys are its own again
    qtbot.keyClick(window.tabs, Qt.Key_Right)
    assert review.frame == review_frame + 1 and compare.frame == 1
    qtbot.keyClick(window.tabs, Qt.Key_Space)
    assert review.playing and not compare.playing
    qtbot.keyClick(window.tabs, Qt.Key_Space)
    assert not review.playing


def test_keys_on_the_metrics_page_move_nothing(qtbot, tmp_path, dataset, private_window_config):
    window = make_window(qtbot, tmp_path)
    window.open_dataset(dataset)
    average(qtbot, window, "session1/kick_left")
    click_tab(qtbot, window, "Metrics")
    frame = window.view.playback.frame
    qtbot.keyClick(window.tabs, Qt.Key_Right)
    qtbot.keyClick(window.tabs, Qt.Key_Space)
    assert window.view.playback.frame == frame and not window.view.playback.playing

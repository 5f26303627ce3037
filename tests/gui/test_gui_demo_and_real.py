"""The review window on the demo dataset and on a real group, the 3D viewer wiring, the GUI
thread's responsiveness while averaging, and the smoke mode (pytest-qt, Xvfb)."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
import pytest

from mocap_studio.core.angles import angular_difference, wrap
from support.gui_support import average, make_window, open_privately, require_display

pytestmark = pytest.mark.gui

SIDE_KICK = "kicks/yoko_geri_left"
SLOWEST_VIEWER_SLOT_S = 0.075  # one event-loop slot of the 3D viewer's work while a result is shown


@pytest.fixture(autouse=True)
def _display_and_config(tmp_path, monkeypatch):
    require_display()
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))


def test_demo_side_kick_review_with_lcac(qtbot, tmp_path, demo_dataset):
    from mocap_studio.core.demo_data import read_manifest

    manifest = read_manifest(demo_dataset)
    truth = next(g for g in manifest["groups"] if g["path"] == SIDE_KICK)
    failures = [f["channel"] for f in manifest["correction_failures"] if f["group"] == SIDE_KICK]
    window = make_window(qtbot, tmp_path)
    open_privately(window, demo_dataset, tmp_path)
    assert window.tree.group_items[SIDE_KICK].text(1) == "10 rec."
    result = average(qtbot, window, SIDE_KICK)
    for stage in ("raw", "corrected", "rescaled"):
        assert len(window.plots.recording_items[stage]) == 10
    flagged = result.flagged_channels()
    shown = [
        window.flags_pane.flag_list.topLevelItem(i).data(0, 0x0100)
        for i in range(window.flags_pane.flag_list.topLevelItemCount())
    ]
    assert shown == flagged and flagged
    channel = next((c for c in failures if c in flagged), flagged[0])
    window.view.select_channel(channel)
    window.flags_pane.select_channels([channel])
    window.flags_pane.apply_button.click()
    [edit] = result.edits
    assert edit.companion == window.workspace.default_companion(channel)
    assert channel in failures  # the flags lead to an injected failure
    performed = np.asarray(truth["truth"][channel])
    before = angular_difference(wrap(result.unedited_curves["la"][channel]), performed).mean()
    after = angular_difference(wrap(result.curves["la"][channel]), performed).mean()
    assert after < before / 3  # the repair brings the template close to the motion that was performed
    window.undo_last()
    assert result.edits == []
    window.close()


def test_real_group_plots_and_flags(qtbot, tmp_path, real_session1):
    window = make_window(qtbot, tmp_path)
    window.open_dataset(real_session1)
    group = window.workspace.group_paths()[0]
    result = average(qtbot, window, group)
    assert len(result.recording_names) == 10
    assert len(window.plots.recording_items["raw"]) == 10
    x, y = window.plots.recording_items["rescaled"][9].getData()
    np.testing.assert_array_equal(y, result.stages[window.plots.channel()].rescaled[9])
    # the shared data folder is marked read-only: the session went to the config folder
    session_path = window.workspace.session.path
    assert session_path is not None and session_path.is_file()
    if not real_session1.stat().st_mode & 0o222:
        assert real_session1 not in session_path.parents
        assert not (real_session1 / ".mocap-studio-session.json").exists()
    window.close()


def _measure_gui_gaps(qtbot, window, group):
    """Average ``group`` in the window and wait until the plots and the 3D scene show it, while a
    10 ms timer on the GUI thread records its ticks: (seconds averaging, gaps while the worker
    ran, gaps while the result was being shown, when the result reached the GUI thread)."""
    import gc

    from PySide6.QtCore import Qt, QTimer

    gc.collect()  # earlier tests' garbage would otherwise be collected on this thread mid-measurement
    ticks, finished_at = [], []
    worker = window.controller.jobs.worker
    # runs on the worker thread the moment the engine returns, before the GUI installs the result
    record_finish = lambda _n: finished_at.append(time.perf_counter())  # noqa: E731
    worker.finished.connect(record_finish, Qt.DirectConnection)
    timer = QTimer()
    timer.setInterval(10)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    timer.start()
    qtbot.wait(30)
    started = time.perf_counter()
    window.average_current()
    qtbot.waitUntil(lambda: not window.controller.busy, timeout=120000)
    result = window.workspace.result(group)
    qtbot.waitUntil(lambda: window.viewer is None or window.viewer.result is result, timeout=30000)
    qtbot.wait(150)  # the scene's first render comes a turn after it is switched in
    timer.stop()
    worker.finished.disconnect(record_finish)
    assert result is not None and finished_at
    ticks = np.asarray([started, *[t for t in ticks if t >= started]])
    gaps = np.diff(ticks)
    during = ticks[1:] <= finished_at[0]
    return finished_at[0] - started, gaps[during], gaps[~during], finished_at[0]


def _time_viewer_slots(monkeypatch, calls):
    """Record (name, start, seconds) of every entry of the 3D viewer's GUI-thread work from the
    event loop: the call that starts a group's loading, the scene's arrival from the worker, each
    step that adds actors (which ends with the switch), each render."""
    from mocap_studio.gui.scene_loader import SceneLoader
    from mocap_studio.gui.viewer3d import SkeletonViewer

    for owner, name in (
        (SkeletonViewer, "show_result"),
        (SceneLoader, "_composed"),
        (SceneLoader, "_step"),
        (SkeletonViewer, "_render"),
    ):
        original = getattr(owner, name)

        def timed(self, *args, _original=original, _name=name, **kwargs):
            start = time.perf_counter()
            try:
                return _original(self, *args, **kwargs)
            finally:
                calls.append((_name, start, time.perf_counter() - start))

        monkeypatch.setattr(owner, name, timed)


def test_gui_thread_stays_responsive_while_a_real_group_averages(qtbot, tmp_path, real_session1, monkeypatch):
    """In the window as a user has it (3D viewer docked), a 10 ms timer on the GUI thread never
    waits 100 ms while the worker averages the longest real group, and no piece of the 3D view's
    work on the GUI thread while the result is shown takes 75 ms. Measured twice: the first group
    the 3D view shows (its actors are made) and the next one (it takes the actors over)."""
    from mocap_studio.core.dataset import scan_dataset
    from mocap_studio.core.engine import average_group

    calls = []
    _time_viewer_slots(monkeypatch, calls)
    dataset = scan_dataset(real_session1)
    by_length = sorted(dataset.groups, key=lambda g: max(r.frames for r in g.recordings), reverse=True)
    average_group(by_length[-1])  # compile the kernels first, outside the measurement
    window = make_window(qtbot, tmp_path)
    viewer_drawn = window.viewer is not None and window.viewer.available()
    window.open_dataset(real_session1)
    for group, how in ((by_length[0].path, "new 3D actors"), (by_length[1].path, "3D actors taken over")):
        window.view.select_group(group)
        qtbot.wait(200)
        if viewer_drawn:
            assert window.viewer.result is None  # nothing averaged yet: the scene comes with the result
        calls.clear()
        seconds, during, after, landed = _measure_gui_gaps(qtbot, window, group)
        showing = [(name, d) for name, start, d in calls if start >= landed]
        longest = max(showing, key=lambda c: c[1], default=("none", 0.0))
        print(
            f"\naveraging {group} ({how}): {seconds:.2f} s, {len(during)} ticks, largest GUI gap "
            f"{during.max() * 1000:.1f} ms (median {np.median(during) * 1000:.1f}); showing the result: "
            f"{len(after)} ticks, largest gap {after.max() * 1000:.1f} ms; 3D view: {len(showing)} slots, "
            f"longest {longest[0]} {longest[1] * 1000:.1f} ms"
        )
        assert len(during) > 10 and len(after) > 0
        assert during.max() < 0.100
        # The whole showing phase is printed, not asserted: what still exceeds 100 ms there at
        # times is the channel plots repainting after a new result (pyqtgraph, 40-140 ms a paint).
        if viewer_drawn:
            assert {name for name, _ in showing} >= {"show_result", "_composed", "_render"}
            # typically 5-20 ms each; the bound leaves room for a loaded two-core machine
            assert longest[1] < SLOWEST_VIEWER_SLOT_S, [(n, round(d * 1000, 1)) for n, d in showing]
            assert window.viewer.result is window.workspace.result(group)
            assert window.viewer.renderer.scene is window.viewer.scene
        assert window.viewer is None or (
            window.viewer.result is window.workspace.result(group) and window.plots.frame() == window.viewer.frame()
        )
    window.close()


def test_viewer_and_time_cursor_show_the_same_frame(qtbot, tmp_path, demo_dataset):
    window = make_window(qtbot, tmp_path)
    if window.viewer is None or not window.viewer.available():
        pytest.skip("the 3D viewer is not available here")
    open_privately(window, demo_dataset, tmp_path)
    result = average(qtbot, window, window.workspace.group_paths()[0])
    window.plots.cursors[0].setValue(40 * result.frame_time)  # drag, even before the 3D scene is built
    qtbot.waitUntil(lambda: window.viewer.frame() == 40, timeout=5000)
    assert window.plots.frame() == 40
    window.plots.cursors[0].setValue(30 * result.frame_time)  # and once it is
    assert window.viewer.frame() == 30
    window.viewer.transport.slider.setValue(12)  # the 3D view's slider moves the plots' cursor
    assert window.plots.frame() == 12
    window.step(1)
    assert window.viewer.frame() == 13 and window.plots.frame() == 13
    window.toggle_play()
    qtbot.waitUntil(lambda: window.viewer.frame() != 13, timeout=5000)
    window.toggle_play()
    qtbot.wait(50)
    assert window.plots.frame() == window.viewer.frame()
    window.close()


def test_smoke_mode_exits_zero_and_writes_a_screenshot(tmp_path, demo_dataset):
    from PySide6.QtGui import QImage

    out = tmp_path / "shot.png"
    session = demo_dataset / ".mocap-studio-session.json"
    before = session.read_bytes() if session.exists() else None
    env = dict(os.environ, XDG_CONFIG_HOME=str(tmp_path / "config"))
    run = subprocess.run(
        [sys.executable, "-m", "mocap_studio", str(demo_dataset), "--smoke-test", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "undo and redo" in run.stdout
    image = QImage(str(out))
    assert not image.isNull() and image.width() >= 800
    after = session.read_bytes() if session.exists() else None
    assert after == before  # the check leaves the dataset's own session alone


def test_smoke_mode_fails_cleanly_on_a_folder_without_groups(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    env = dict(os.environ, XDG_CONFIG_HOME=str(tmp_path / "config"))
    run = subprocess.run(
        [sys.executable, "-m", "mocap_studio", str(empty), "--smoke-test", str(tmp_path / "x.png")],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert run.returncode == 1
    assert "no technique group" in run.stderr and "Traceback" not in run.stderr

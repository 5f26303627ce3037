"""``--smoke-test OUT.png``: drive the window through a review with nobody at the keyboard.

Opens the dataset, averages the first group on the worker thread, applies LCAC to a flagged
channel (or the first channel), undoes and redoes it, plays a few frames in the 3D viewer when
there is one, saves the session, writes a screenshot of the whole window and exits 0. Any
failure exits 1 with the reason on stderr; a watchdog ends a hung run with exit 3.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import threading
import time
from pathlib import Path

from PySide6.QtCore import QElapsedTimer, QSettings
from PySide6.QtWidgets import QApplication

WATCHDOG_SECONDS = float(os.environ.get("MOCAP_STUDIO_SMOKE_TIMEOUT", "300"))
AVERAGING_TIMEOUT_S = 240.0


class SmokeFailure(Exception):
    pass


def wait_until(condition, timeout_s: float, what: str) -> None:
    """Run the event loop until ``condition()`` holds; fail after ``timeout_s``."""
    clock = QElapsedTimer()
    clock.start()
    while not condition():
        if clock.elapsed() > timeout_s * 1000:
            raise SmokeFailure(f"timed out after {timeout_s:g} s waiting for {what}")
        QApplication.processEvents()
        time.sleep(0.005)


def pump(seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        QApplication.processEvents()
        time.sleep(0.005)


def _watchdog(seconds: float) -> threading.Timer:
    def expire():
        print(
            f"mocap-studio smoke test: watchdog expired after {seconds:g} s; something hung",
            file=sys.stderr,
            flush=True,
        )
        os._exit(3)

    timer = threading.Timer(seconds, expire)
    timer.daemon = True
    timer.start()
    return timer


def step(message: str) -> None:
    print(f"smoke: {message}", flush=True)


def run_smoke_test(app, out_png: str, *, path: str | None = None, demo: bool = False) -> int:
    watchdog = _watchdog(WATCHDOG_SECONDS)
    window = None
    settings_dir = None
    try:
        from .main_window import MainWindow

        # a throwaway settings file: the smoke run must not change the user's recent list or layout
        settings_dir = tempfile.mkdtemp(prefix="mocap-studio-smoke-")
        settings = QSettings(str(Path(settings_dir) / "settings.ini"), QSettings.IniFormat)
        window = MainWindow(settings=settings, auto_average=False)
        window.quiet = True
        window.show()
        pump(0.3)
        group = _open_and_average(window, path, demo, Path(settings_dir) / "session.json")
        channel = _lcac_undo_redo(window, group)
        _play(window, group)
        _save_session(window, group, channel)
        window.metrics_pane.refresh_dataset()
        pump(0.5)
        from .window_files import save_window_png

        save_window_png(window, out_png)
        step(f"screenshot {out_png}")
        errors = [m for m in window.log_pane.errors() if "could not" not in m]
        if errors:
            raise SmokeFailure("errors in the log: " + " | ".join(errors[:3]))
        return 0
    except Exception as exc:  # noqa: BLE001 - the exit code is the verdict
        from ..review.workspace import describe_exception

        print(f"mocap-studio smoke test failed: {describe_exception(exc)}", file=sys.stderr, flush=True)
        return 1
    finally:
        if window is not None:
            window.close()
            pump(0.1)
        watchdog.cancel()
        if settings_dir is not None:
            shutil.rmtree(settings_dir, ignore_errors=True)


def _open_and_average(window, path: str | None, demo: bool, session_path: Path) -> str:
    """The dataset open with a throwaway session (repeated checks must not pile edits into the
    user's), and its first averageable group averaged on the worker; returns that group."""
    if demo:
        from ..core.demo_data import ensure_demo_dataset

        path = str(ensure_demo_dataset())
    if not path:
        raise SmokeFailure("give a dataset folder or --demo")
    step(f"opening {path}")
    workspace = window.workspace
    workspace.autosave = False
    window.open_dataset(path)
    workspace.session.path = session_path
    workspace.autosave = True
    groups = [g for g in workspace.dataset.groups if len(g.recordings) >= 2]
    if not groups:
        raise SmokeFailure(f"no technique group with at least two readable recordings in {path}")
    group = groups[0].path
    window.view.select_group(group)
    step(f"averaging {group}")
    started = time.monotonic()
    window.average_current()
    wait_until(lambda: not window.controller.busy, AVERAGING_TIMEOUT_S, f"averaging {group}")
    result = workspace.result(group)
    if result is None:
        raise SmokeFailure(f"averaging {group} failed: {workspace.group_error(group)}")
    step(f"averaged in {time.monotonic() - started:.1f} s; flagged: {', '.join(result.flagged_channels()) or 'none'}")
    return group


def _lcac_undo_redo(window, group: str) -> str:
    """LCAC on a flagged channel (else the worst-fitting one), undone and redone; returns the channel."""
    result = window.workspace.result(group)
    flagged = result.flagged_channels()
    # without a flag, the channel that fits worst is the one an expert would look at first
    channel = flagged[0] if flagged else max(result.channels, key=lambda c: result.metrics[result.methods[0]][c].rmsd)
    window.view.select_channel(channel)
    window.flags_pane.select_channels([channel])
    edits_before = len(result.edits)  # a saved session may have brought edits back already
    edits = window.apply_lcac([channel])
    if len(result.edits) != edits_before + 1 or window.flags_pane.edit_list.count() != edits_before + 1:
        raise SmokeFailure(f"LCAC on {channel} did not show as one edit")
    step(f"LCAC on {channel} with companion {edits[0].companion}")
    edited_curve = result.curves[edits[0].targets[0]][channel].copy()
    window.undo_last()
    if len(result.edits) != edits_before:
        raise SmokeFailure("undo left the edit in place")
    window.redo()
    if len(result.edits) != edits_before + 1 or not (result.curves[edits[0].targets[0]][channel] == edited_curve).all():
        raise SmokeFailure("redo did not bring the edit back")
    step("undo and redo")
    return channel


def _play(window, group: str) -> None:
    """A few frames of playback and steps in the 3D viewer (the time cursor without one)."""
    viewer, playback = window.viewer, window.view.playback
    if viewer is None or not viewer.available():
        window.step(5)
        step("no 3D viewer here; stepped the time cursor")
        return
    wait_until(lambda: viewer.result is window.workspace.result(group), 30, "the 3D scene of the group")
    first = viewer.frame()
    playback.play()
    pump(0.8)
    playback.pause()
    played = viewer.frame()
    if played == first:
        raise SmokeFailure("the 3D viewer did not play")
    for _ in range(3):
        window.step(1)
        pump(0.05)
    if viewer.frame() == played:
        raise SmokeFailure(f"stepping left the 3D viewer on frame {played}")
    if window.plots.frame() != viewer.frame():
        raise SmokeFailure("the plots' time cursor does not follow the 3D viewer")
    step(f"played the 3D viewer from frame {first} to {viewer.frame()}")


def _save_session(window, group: str, channel: str) -> None:
    from ..review.session_reader import load_session

    workspace = window.workspace
    workspace.set_note("smoke test: LCAC applied, undone and redone")
    saved = workspace.save_session()
    restored = load_session(saved).review(group)
    if not any(r.channel == channel for r in restored.edits) or not restored.note.startswith("smoke test"):
        raise SmokeFailure(f"the session at {saved} does not hold the edit and the note")
    step(f"session saved and read back ({saved}, a throwaway copy removed at exit)")

"""The status bar's averaging progress: which group runs, how far it is, and Cancel; and the
engine's warm-up at start (``EngineWarmUp``), shown as "preparing (first run only)".

Never a silent wait: until a job reports its first step the bar says it is starting, and while
the numba kernels still compile (the first start after an install) the label says so.
"""

from __future__ import annotations

import threading
import time

from PySide6.QtCore import QObject, QTimer, Signal
from PySide6.QtWidgets import QLabel, QProgressBar, QPushButton, QStatusBar

from ..review.warm_up import STEPS, describe_progress, warm_up_engine
from . import runtime
from .averaging_queue import AveragingController

PREPARING_TEXT = "Preparing the averaging engine (first run only)…"
SHOW_PREPARING_AFTER_S = 0.4  # a warm start is ready sooner, and shows nothing

# with the 3D view's OpenGL widget in the window every repaint composes the whole window (tens of
# ms under Mesa), so the bar moves at most a few times a second
PROGRESS_INTERVAL_MS = 250


class _WarmUpThread:
    """One warm-up per process, on a daemon thread: it needs no stopping when a window closes
    (a compile cannot be interrupted, and a Qt thread must not outlive its window)."""

    def __init__(self):
        self.started_at: float | None = None
        self.done = threading.Event()
        self.seconds: float | None = None
        self.problem: str | None = None
        self.share_done = 0.0  # of the warm-up's steps (review/warm_up.py)
        self.step = STEPS[0].label
        self._lock = threading.Lock()

    def start(self) -> None:
        with self._lock:
            if self.started_at is None:
                self.started_at = time.monotonic()
                threading.Thread(target=self._run, name="engine warm-up", daemon=True).start()

    def _run(self) -> None:
        runtime.prepare_worker_thread()
        try:
            self.seconds = warm_up_engine(progress=self._progressed)
        except Exception as exc:  # noqa: BLE001 - the real averaging will report the same, clearly
            self.problem = f"{type(exc).__name__}: {exc}"
        finally:
            self.done.set()

    def _progressed(self, share_done: float, step: str) -> None:
        self.share_done, self.step = share_done, step

    def describe(self) -> str:
        elapsed = 0.0 if self.started_at is None else time.monotonic() - self.started_at
        return describe_progress(self.share_done, self.step, elapsed)


WARM_UP = _WarmUpThread()


class EngineWarmUp(QObject):
    """The window's view of the warm-up: ``preparing`` once it has taken a moment, ``ready`` when done."""

    changed = Signal(bool)  # preparing
    progressed = Signal(int, str)  # percent done, what compiles now and the time left

    def __init__(self, parent: QObject | None = None):
        super().__init__(parent)
        self.preparing = False
        self._progress: tuple[int, str] | None = None
        WARM_UP.start()
        self._timer = QTimer(self, interval=100)
        self._timer.timeout.connect(self._poll)
        self._timer.start()
        self._poll()

    def _poll(self) -> None:
        done = WARM_UP.done.is_set()
        slow = WARM_UP.started_at is not None and time.monotonic() - WARM_UP.started_at > SHOW_PREPARING_AFTER_S
        preparing = not done and slow
        if done:
            self._timer.stop()
        if preparing != self.preparing:
            self.preparing = preparing
            self.changed.emit(preparing)
        if preparing:
            progress = (round(100 * WARM_UP.share_done), WARM_UP.describe())
            if progress != self._progress:
                self._progress = progress
                self.progressed.emit(*progress)


class AveragingStatus:
    def __init__(self, controller: AveragingController, bar: QStatusBar, warm_up: EngineWarmUp | None = None):
        self._controller = controller
        self._warm_up = warm_up
        self._started = False  # the running job reported a step
        self._last_queue = (0, 0)
        self.progress = QProgressBar()
        self.progress.setMaximumWidth(320)
        self.progress.setTextVisible(True)
        self.progress.setVisible(False)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setVisible(False)
        self.cancel_button.clicked.connect(controller.cancel)
        self.label = QLabel("")
        self._pending = None
        self._timer = QTimer(bar, singleShot=True, interval=PROGRESS_INTERVAL_MS)
        self._timer.timeout.connect(self._show_progress)
        for widget in (self.label, self.progress, self.cancel_button):
            bar.addPermanentWidget(widget)
        controller.busy_changed.connect(self._busy_changed)
        controller.progress.connect(self._progress)
        controller.queue_changed.connect(self._queue_changed)
        if warm_up is not None:
            warm_up.changed.connect(lambda _preparing: self._queue_changed(*self._last_queue))

    @property
    def preparing(self) -> bool:
        return self._warm_up is not None and self._warm_up.preparing

    def _busy_changed(self, busy: bool) -> None:
        self.progress.setVisible(busy)
        self.cancel_button.setVisible(busy)
        self._started = False
        if busy:  # words until the first step is known, never an empty bar (a moving "busy" bar would
            # repaint the whole window, 3D view included, without pause: the GUI thread would stall)
            self.progress.setRange(0, 1)
            self.progress.setValue(0)
            self.progress.setFormat(f"{self._controller.running_group or ''}: starting…")
        else:
            self.label.setText("")

    def _progress(self, group: str, done: int, total: int, message: str) -> None:
        self._pending = (group, done, total, message)
        if not self._timer.isActive():
            self._timer.start()

    def _show_progress(self) -> None:
        if self._pending is None:
            return
        group, done, total, message = self._pending
        self._pending = None
        self._started = True
        self.progress.setRange(0, max(total, 1))
        self.progress.setValue(done)
        self.progress.setFormat(f"{group}: %p%")
        self.progress.setToolTip(message)

    def _queue_changed(self, done: int, total: int) -> None:
        self._last_queue = (done, total)
        running = self._controller.running_group
        text = f"averaging {running}" if running else ""
        if total > 1:
            text += f"  (group {min(done + 1, total)} of {total})"
        if running and self.preparing and not self._started:
            text += "  —  " + PREPARING_TEXT.lower()
        self.label.setText(text)

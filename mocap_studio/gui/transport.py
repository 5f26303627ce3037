"""Playback controls over a ``review.playback.Playback`` model, shared by the 3D review and the
compare view: play / pause, frame steps, a slider, the frame label, speed and loop. The controls
only call the model's commands and show what its events say; ``PlaybackTicker`` feeds the model
wall-clock time while it plays."""

from __future__ import annotations

import time
from collections.abc import Callable

from PySide6.QtCore import QObject, Qt, QTimer
from PySide6.QtWidgets import QCheckBox, QDoubleSpinBox, QHBoxLayout, QLabel, QSlider, QToolButton, QWidget

from ..review.playback import MAX_SPEED, MIN_SPEED, Playback
from .observe import observe, observe_now, quietly

TICK_MS = 15


class PlaybackTicker(QObject):
    """A timer that lets time pass on ``playback`` while it plays, and stops when it stops."""

    def __init__(self, playback: Playback, parent: QWidget):
        super().__init__(parent)
        self.playback = playback
        self.timer = QTimer(self)
        self.timer.setInterval(TICK_MS)
        self.timer.timeout.connect(self._tick)
        self._last = None
        observe(parent, playback.events.playing, self._playing_changed)

    def _playing_changed(self, playing: bool) -> None:
        if playing:
            self._last = time.monotonic()
            self.timer.start()
        else:
            self.timer.stop()

    def _tick(self) -> None:
        now = time.monotonic()
        dt, self._last = now - (self._last or now), now
        self.playback.advance(dt)


class TransportBar(QWidget):
    """◀|  ▶  |▶  slider  frame label  speed  loop; ``describe(frame)`` words the frame label."""

    def __init__(
        self, playback: Playback, describe: Callable[[int], str], *, steps: bool = True, loop: bool = True, parent=None
    ):
        super().__init__(parent)
        self.playback = playback
        self._describe = describe
        self.ticker = PlaybackTicker(playback, self)
        row = QHBoxLayout(self)
        row.setContentsMargins(6, 0, 6, 0)
        self.play_button = QToolButton(text="▶", toolTip="Play / pause (space)")
        self.play_button.setMinimumWidth(34)
        self.play_button.clicked.connect(playback.toggle)
        self.step_back_button = QToolButton(text="◀|", toolTip="Previous frame (←)")
        self.step_back_button.clicked.connect(lambda: playback.step(-1))
        self.step_button = QToolButton(text="|▶", toolTip="Next frame (→)")
        self.step_button.clicked.connect(lambda: playback.step(1))
        self.slider = QSlider(Qt.Horizontal)
        self.slider.setRange(0, 0)
        self.slider.valueChanged.connect(playback.set_frame)
        self.frame_label = QLabel("—")
        self.frame_label.setMinimumWidth(170)
        self.speed_box = QDoubleSpinBox(
            suffix="×", decimals=2, singleStep=0.05, toolTip="Playback speed; 1× is real time"
        )
        self.speed_box.setRange(MIN_SPEED, MAX_SPEED)
        self.speed_box.valueChanged.connect(playback.set_speed)
        self.loop_box = QCheckBox("Loop")
        self.loop_box.toggled.connect(playback.set_loop)
        buttons = [self.step_back_button, self.play_button, self.step_button] if steps else [self.play_button]
        for widget in buttons:
            row.addWidget(widget)
        row.addWidget(self.slider, 1)
        row.addWidget(self.frame_label)
        row.addWidget(QLabel("Speed"))
        row.addWidget(self.speed_box)
        row.addWidget(self.loop_box)
        self.loop_box.setVisible(loop)
        for widget in (self.step_back_button, self.step_button):
            widget.setVisible(steps)
        events = playback.events
        observe_now(self, events.frame, self._show_frame, playback.frame)
        observe_now(self, events.frames, self._show_axis, playback.frames)
        observe_now(self, events.playing, self._show_playing, playback.playing)
        observe_now(
            self, events.speed, lambda v: quietly(self.speed_box, lambda: self.speed_box.setValue(v)), playback.speed
        )
        observe_now(
            self, events.loop, lambda v: quietly(self.loop_box, lambda: self.loop_box.setChecked(v)), playback.loop
        )

    def _show_frame(self, frame: int) -> None:
        quietly(self.slider, lambda: self.slider.setValue(frame))
        self.frame_label.setText(self._describe(frame) if self.playback.frames else "no group")

    def _show_axis(self, frames: int) -> None:
        quietly(self.slider, lambda: self.slider.setRange(0, max(frames - 1, 0)))
        for widget in (self.play_button, self.step_button, self.step_back_button, self.slider):
            widget.setEnabled(frames > 0)
        self._show_frame(self.playback.frame)

    def _show_playing(self, playing: bool) -> None:
        self.play_button.setText("❚❚" if playing else "▶")

    def refresh(self) -> None:
        """Word the frame label again (what ``describe`` says changed, e.g. another comparison)."""
        self._show_frame(self.playback.frame)

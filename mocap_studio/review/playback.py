"""Playback of the review: which frame is shown, driven by elapsed time.

``PlaybackClock`` is the arithmetic (fractional frames, speed, loop); ``Playback`` is the evented
model the views observe (napari's ``Dims`` plays this part there): the transport controls and
the channel plots' cursor write to it through its commands, the 3D view and the plots draw
the frame it announces. Qt-free on purpose: the widget's timer feeds it wall-clock intervals,
the video export feeds it 1/fps per output frame, and tests feed it whatever they like, so 1× is
real time everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .evented import EventedModel

MIN_SPEED = 0.05
MAX_SPEED = 2.0
DEFAULT_SPEED = 0.25  # the paper's expert watched the templates at a quarter of real time


def clamp_speed(speed: float) -> float:
    if not math.isfinite(speed):
        raise ValueError(f"speed must be a number, got {speed!r}")
    return min(MAX_SPEED, max(MIN_SPEED, float(speed)))


class PlaybackClock:
    """Position on a shared time axis of ``frames`` frames, ``frame_time`` seconds apart.

    The position is kept in fractional frames so that slow speeds (0.05× advances one frame in
    0.2 s at 100 Hz) accumulate exactly instead of rounding every tick down to nothing.
    """

    def __init__(self, frames: int = 1, frame_time: float = 0.01, *, speed: float = DEFAULT_SPEED, loop: bool = True):
        self._position = 0.0
        self.playing = False
        self.loop = loop
        self.speed = speed
        self.reset(frames, frame_time)

    def reset(self, frames: int, frame_time: float) -> None:
        """A new time axis (another group); keeps speed and loop, clamps the frame into range."""
        if frames < 1:
            raise ValueError("a time axis needs at least one frame")
        if not (frame_time > 0 and math.isfinite(frame_time)):
            raise ValueError(f"frame time must be positive, got {frame_time!r}")
        self.frames = int(frames)
        self.frame_time = float(frame_time)
        self._position = float(min(self.frame, self.frames - 1)) if hasattr(self, "frames") else 0.0

    @property
    def speed(self) -> float:
        return self._speed

    @speed.setter
    def speed(self, value: float) -> None:
        self._speed = clamp_speed(value)

    @property
    def frame(self) -> int:
        return int(math.floor(self._position + 1e-9))

    @property
    def position(self) -> float:
        """Fractional frame position (for tests and smooth scrubbing)."""
        return self._position

    @property
    def last_frame(self) -> int:
        return self.frames - 1

    def set_frame(self, frame: int) -> int:
        self._position = float(min(max(int(frame), 0), self.last_frame))
        return self.frame

    def play(self) -> None:
        if not self.loop and self.frame >= self.last_frame:
            self._position = 0.0  # pressing play at the end of a non-looping run starts over
        self.playing = True

    def pause(self) -> None:
        self.playing = False

    def step(self, n: int = 1) -> int:
        """Move by whole frames; wraps when looping, stops at the ends otherwise."""
        target = self.frame + int(n)
        if self.loop:
            target %= self.frames
        return self.set_frame(target)

    def advance(self, dt_seconds: float) -> int:
        """Let ``dt_seconds`` of wall time pass at the current speed; returns the frame now shown."""
        if not self.playing or dt_seconds <= 0:
            return self.frame
        position = self._position + dt_seconds * self.speed / self.frame_time
        if position > self.last_frame + 1 - 1e-9 or (not self.loop and position >= self.last_frame):
            if self.loop:
                position = math.fmod(position, self.frames)
            else:
                position = float(self.last_frame)
                self.playing = False
        self._position = position
        return self.frame


@dataclass(eq=False)
class Playback(EventedModel):
    """The evented playback of one view: frame, fractional position, playing, speed, loop and
    the time axis (``frames`` 0: no group yet).

    Events: ``frame`` when the shown frame changes, ``position`` on every move of the clock
    (fractional frames, for views that draw between frames at slow speeds), ``playing``,
    ``speed``, ``loop``, ``frames``. A frame set before there is a time axis (a restored session)
    is kept and clamped once the axis comes.
    """

    frame: int = 0
    position: float = 0.0
    playing: bool = False
    speed: float = DEFAULT_SPEED
    loop: bool = True
    frames: int = 0
    frame_time: float = 0.01

    def __post_init__(self):
        self._clock: PlaybackClock | None = None

    def set_time_axis(self, frames: int, frame_time: float) -> None:
        """A new group's time axis: the frame is clamped into it and playing goes on; ``frames`` 0
        (no group shown) stops playing and keeps the frame for the next axis."""
        if frames <= 0:
            self.pause()
            self._clock = None
            self._set("frames", 0)
            return
        if self._clock is None:
            self._clock = PlaybackClock(frames, frame_time, speed=self.speed, loop=self.loop)
        else:
            self._clock.reset(frames, frame_time)
        self._clock.set_frame(self.frame)
        self._set("frame_time", float(frame_time))
        self._set("frames", int(frames))
        self._sync()

    def set_frame(self, frame: int) -> int:
        if self._clock is None:
            frame = max(int(frame), 0)
            self._set("position", float(frame))
            self._set("frame", frame)
            return frame
        self._clock.set_frame(frame)
        self._sync()
        return self.frame

    def step(self, n: int = 1) -> int:
        """Move by whole frames and stop there (stepping is for looking closely)."""
        self.pause()
        if self._clock is not None:
            self._clock.step(n)
            self._sync()
        return self.frame

    def play(self) -> None:
        if self._clock is not None:
            self._clock.play()
            self._sync()

    def pause(self) -> None:
        if self._clock is not None:
            self._clock.pause()
        self._set("playing", False)

    def toggle(self) -> None:
        self.pause() if self.playing else self.play()

    def advance(self, dt_seconds: float) -> int:
        """Let ``dt_seconds`` of wall time pass (the view's timer calls this while playing)."""
        if self._clock is not None:
            self._clock.advance(dt_seconds)
            self._sync()
        return self.frame

    def set_speed(self, speed: float) -> None:
        speed = clamp_speed(speed)
        if self._clock is not None:
            self._clock.speed = speed
        self._set("speed", speed)

    def set_loop(self, loop: bool) -> None:
        if self._clock is not None:
            self._clock.loop = bool(loop)
        self._set("loop", bool(loop))

    def _sync(self) -> None:
        clock = self._clock
        self._set("position", clock.position)
        self._set("frame", clock.frame)
        self._set("playing", clock.playing)


def output_frame_count(frames: int, frame_time: float, fps: float, speed: float) -> int:
    """Frames of a video of the whole time axis: duration × fps / speed, at least one."""
    if fps <= 0:
        raise ValueError(f"fps must be positive, got {fps!r}")
    if speed <= 0:
        raise ValueError(f"speed must be positive, got {speed!r}")
    return max(1, int(round(frames * frame_time * fps / speed)))


def output_frame_schedule(frames: int, frame_time: float, fps: float, speed: float) -> np.ndarray:
    """Which recording frame each video frame shows: output frame i is at i/fps · speed seconds."""
    count = output_frame_count(frames, frame_time, fps, speed)
    seconds = np.arange(count) * (speed / fps)
    return np.minimum(np.floor(seconds / frame_time + 1e-9).astype(np.int64), frames - 1)

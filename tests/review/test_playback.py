"""The playback clock: speed, loop, step and the video frame schedule, on the model's own clock."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mocap_studio.review.playback import (
    DEFAULT_SPEED,
    MAX_SPEED,
    MIN_SPEED,
    PlaybackClock,
    output_frame_count,
    output_frame_schedule,
)


def frames_after(clock: PlaybackClock, seconds: float, ticks: int) -> int:
    clock.set_frame(0)
    clock.play()
    for _ in range(ticks):
        clock.advance(seconds / ticks)
    return clock.frame


def test_default_speed_is_a_quarter():
    assert PlaybackClock(100, 0.01).speed == DEFAULT_SPEED == 0.25


def test_real_time_at_one_x():
    clock = PlaybackClock(1000, 0.01, speed=1.0)
    assert frames_after(clock, 1.5, 90) == 150  # 1.5 s at 100 Hz


def test_quarter_speed_is_four_times_slower_than_real_time():
    slow = PlaybackClock(1000, 0.01, speed=0.25)
    fast = PlaybackClock(1000, 0.01, speed=1.0)
    for seconds in (0.4, 1.0, 2.0):
        assert frames_after(fast, seconds, 37) == 4 * frames_after(slow, seconds, 37)


def test_slow_speed_accumulates_small_ticks():
    # at 0.05× and 60 ticks per second each tick is 1/12 of a frame: rounding per tick would stall
    clock = PlaybackClock(1000, 0.01, speed=0.05)
    assert frames_after(clock, 2.0, 120) == 10


def test_speed_is_clamped():
    clock = PlaybackClock(10, 0.01)
    clock.speed = 100
    assert clock.speed == MAX_SPEED
    clock.speed = 0.0
    assert clock.speed == MIN_SPEED
    with pytest.raises(ValueError):
        clock.speed = float("nan")


def test_paused_clock_does_not_move():
    clock = PlaybackClock(100, 0.01, speed=1.0)
    clock.set_frame(7)
    assert clock.advance(0.5) == 7


def test_loop_wraps_and_no_loop_stops_at_the_end():
    looping = PlaybackClock(50, 0.01, speed=1.0, loop=True)
    looping.set_frame(45)
    looping.play()
    assert looping.advance(0.1) == 5  # 45 + 10 frames on a 50-frame axis
    assert looping.playing

    once = PlaybackClock(50, 0.01, speed=1.0, loop=False)
    once.set_frame(45)
    once.play()
    assert once.advance(0.1) == 49
    assert not once.playing
    once.play()  # play at the end starts over
    assert once.frame == 0 and once.playing


def test_step_wraps_only_when_looping():
    clock = PlaybackClock(10, 0.01, loop=True)
    assert clock.step(-1) == 9
    assert clock.step(3) == 2
    clock.loop = False
    assert clock.step(-5) == 0
    assert clock.step(50) == 9


def test_reset_keeps_speed_and_clamps_frame():
    clock = PlaybackClock(100, 0.01, speed=0.5)
    clock.set_frame(80)
    clock.reset(30, 1 / 120)
    assert clock.frame == 29 and clock.speed == 0.5 and clock.frame_time == 1 / 120
    with pytest.raises(ValueError):
        clock.reset(0, 0.01)


@settings(max_examples=60, deadline=None)
@given(
    frames=st.integers(1, 400),
    frame_time=st.sampled_from([0.01, 1 / 120, 1 / 30]),
    fps=st.sampled_from([10, 24, 30, 60]),
    speed=st.floats(0.05, 2.0),
)
def test_video_schedule_matches_the_clock(frames, frame_time, fps, speed):
    schedule = output_frame_schedule(frames, frame_time, fps, speed)
    assert len(schedule) == output_frame_count(frames, frame_time, fps, speed)
    assert len(schedule) == max(1, round(frames * frame_time * fps / speed))
    assert schedule[0] == 0 and np.all(np.diff(schedule) >= 0) and schedule[-1] <= frames - 1
    # the same frames the interactive clock shows when fed 1/fps per video frame
    clock = PlaybackClock(frames, frame_time, speed=speed, loop=False)
    clock.play()
    shown = [clock.frame]
    for _ in range(len(schedule) - 1):
        clock.advance(1 / fps)
        shown.append(clock.frame)
    assert np.array_equal(np.asarray(shown), schedule)

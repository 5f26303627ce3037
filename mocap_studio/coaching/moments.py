"""The moments where a repetition departs most from its template, and how they are said.

Along the §13 alignment every template frame i has its repetition frame m(i) (the mean of the
frames the path pairs with it), so "the same moment" of the two is the moment of the
technique, not the same clock time. ``departures.departures_within`` gives every joint's
departure at each template frame — the smallest within a tolerance of m(i), so that a fast
joint is not blamed for the alignment's jitter — and a moment is then picked greedily:

1. the largest departure left that the joint *holds* over the template frames either side of
   it (``held``: a one-frame glitch of the template or of a sensor is no moment), joint j at
   template frame i; below ``floor`` degrees, none;
2. its *stretch*: the frames around i where joint j stays above half that size;
3. that stretch of joint j, and every joint within ``separation`` seconds of i, is not picked
   again — so the moments are apart in time and one long fault is one moment.

**Timing.** A joint that moves late departs most where it moves fastest, in the direction it
is going. Whether that is what happened is asked directly (``best_lag``): the stretch is
compared again with the repetition shifted by s frames; the moment is said as timing ("0.10 s
later") when the best shift at least halves the mean departure over the stretch, is longer
than the tolerance and shorter than the search's reach, and the template itself moves over
that shift at least half as much as the departure. A joint held in a wrong posture, or one
wrong where the template hardly moves, is not explained by a shift, so it stays a posture.
Its size is the departure on time. Timing is relative: it is the joint's against the rest of
the body as the whole-body alignment follows it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import minimum_filter1d

from .anatomy import Body
from .departures import Departures, Posture, departures

__all__ = ["MIN_LAG", "Moment", "best_lag", "describe", "direction_words", "held", "matched_frames", "pick_moments"]

MIN_LAG = 0.03  # seconds: a shift of a frame or two is the alignment's own jitter
LAG_EXPLAINS = 0.5  # the shifted departure must be at most this fraction of the one on time
AXIS_WORDS = (("more to the right", "more to the left"), ("more forward", "further back"), ("higher", "lower"))
SECOND_DIRECTION = 0.5  # a second direction is said when it is at least half the first


@dataclass(frozen=True)
class Moment:
    """One departure of one repetition, in numbers (for a view to focus on) and in words."""

    recording: int  # index into the group's recordings (X = index + 1)
    joint: str  # the file's joint name
    part: str  # words for what departs: "left knee", "left thigh", "hips"
    kind: str  # "bend" | "direction" | "turn" | "tilt": what departs
    degrees: float  # its size where largest (held over the template frames either side), on time
    direction: str  # "more bent", "higher and more forward", "more to the left"; "later" or "earlier" for timing
    template_frame: int
    frame: int  # the repetition's frame aligned with template_frame
    time: float  # seconds on the repetition's own time axis
    template_time: float
    span: tuple[float, float]  # the stretch, seconds on the repetition's axis
    template_span: tuple[float, float]
    lag: float | None = None  # seconds, a timing finding: positive when the repetition is later

    @property
    def timing(self) -> bool:
        return self.lag is not None

    @property
    def label(self) -> str:
        return f"X{self.recording + 1}"

    @property
    def sentence(self) -> str:
        when = f"at {self.time:.2f} s (template {self.template_time:.2f} s)"
        size = f"{self.degrees:.0f}°"
        if self.timing:
            verb = {"turn": "turn", "tilt": "tilt"}.get(self.kind, "moves")
            return (
                f"{self.label}: {self.part} {verb} {abs(self.lag):.2f} s {self.direction} than the template {when}, "
                f"{size} off there"
            )
        if self.direction == "off":
            return f"{self.label}: {self.part} {size} off the template's direction {when}"
        verb = {"turn": "turned ", "tilt": "tilted "}.get(self.kind, "")
        return f"{self.label}: {self.part} {verb}{size} {self.direction} than the template {when}"

    def to_json(self) -> dict:
        return {
            "recording": self.recording,
            "label": self.label,
            "joint": self.joint,
            "part": self.part,
            "kind": self.kind,
            "degrees": round(self.degrees, 3),
            "direction": self.direction,
            "template_frame": self.template_frame,
            "frame": self.frame,
            "time": round(self.time, 4),
            "template_time": round(self.template_time, 4),
            "span": [round(t, 4) for t in self.span],
            "template_span": [round(t, 4) for t in self.template_span],
            "timing": self.timing,
            "lag": None if self.lag is None else round(self.lag, 4),
            "sentence": self.sentence,
        }


def matched_frames(path: np.ndarray, frames: int) -> np.ndarray:
    """(L,) the repetition frame of each template frame: the rounded mean of those the path pairs it with."""
    path = np.asarray(path)
    counts = np.bincount(path[:, 0], minlength=frames)
    sums = np.bincount(path[:, 0], weights=path[:, 1], minlength=frames)
    return np.rint(sums / counts).astype(np.intp)


def direction_words(towards: np.ndarray) -> str:
    """Where a segment went, from its (right, forward, up) displacement: the largest component,
    and the second when it is at least half the first ("higher and more forward")."""
    order = np.argsort(-np.abs(towards), kind="stable")
    words = [AXIS_WORDS[order[0]][0 if towards[order[0]] >= 0 else 1]]
    if abs(towards[order[1]]) >= SECOND_DIRECTION * abs(towards[order[0]]) > 0:
        words.append(AXIS_WORDS[order[1]][0 if towards[order[1]] >= 0 else 1])
    return " and ".join(words)


def held(size: np.ndarray, frames: int) -> np.ndarray:
    """(L, J) the departure each joint keeps for ±``frames`` template frames around each frame (a
    running minimum): a departure of a frame or two — a glitch of the template or of a sensor —
    is no moment."""
    if frames < 1:
        return size
    return minimum_filter1d(np.where(np.isnan(size), np.inf, size), 2 * frames + 1, axis=0, mode="nearest")


def pick_moments(size: np.ndarray, *, frame_time: float, limit: int, floor: float, separation: float):
    """[(template frame, joint, stretch start, stretch stop), …] of the largest departures, worst
    first (module docstring); size (L, J) degrees, NaN for joints not reported."""
    free = np.where(np.isnan(size) | np.isinf(size), -np.inf, size)
    gap = max(1, round(separation / frame_time))
    picks = []
    while len(picks) < limit:
        i, j = np.unravel_index(int(np.argmax(free)), free.shape)
        peak = free[i, j]
        if not peak >= floor:
            break
        below = np.flatnonzero(~(np.where(np.isfinite(size[:, j]), size[:, j], -np.inf) >= 0.5 * peak))
        start = int(below[below < i].max(initial=-1)) + 1
        stop = int(below[below > i].min(initial=len(size)))
        picks.append((int(i), int(j), start, stop))
        free[max(0, i - gap) : i + gap + 1] = -np.inf
        free[start:stop, j] = -np.inf
    return picks


def best_lag(
    template: Posture,
    repetition: Posture,
    matched: np.ndarray,
    joint: int,
    start: int,
    stop: int,
    body: Body,
    max_lag: int,
    min_lag: int,
) -> int:
    """The shift s (repetition frames, |s| ≥ min_lag) that explains the stretch's departure of
    ``joint`` as timing, or 0: the shifted departure at most half the one on time, and the
    template itself moving over s at least half as much as the departure (a joint held wrong
    where the template hardly moves is not late, whatever a shift does to the numbers)."""
    shifts = np.arange(-max_lag, max_lag + 1)
    ti = np.arange(start, stop)
    rj = np.clip(matched[None, start:stop] + shifts[:, None], 0, repetition.frames - 1)
    mean = departures(template, repetition, ti, rj, body).degrees[..., joint].mean(axis=1)
    best = int(np.argmin(mean))
    on_time = mean[max_lag]
    if abs(shifts[best]) < min_lag or abs(shifts[best]) == max_lag or not mean[best] <= LAG_EXPLAINS * on_time:
        return 0  # too small to tell from the alignment, or at the search's edge: no lag found
    earlier = np.clip(ti - shifts[best], 0, template.frames - 1)
    moving = departures(template, template, ti, earlier, body).degrees[..., joint].mean()
    return int(shifts[best]) if moving >= LAG_EXPLAINS * on_time else 0


def describe(found: Departures, p: int, joint: int, body: Body) -> tuple[str, str]:
    """(kind, direction words) of joint's departure at pair p."""
    words = body.joints[joint]
    if words.kind == "bend":
        return "bend", "more bent" if found.flexion[p, joint] > 0 else "straighter"
    if words.kind == "pelvis" and found.turn is not None and abs(found.turn[p]) >= found.tilt[p]:
        return "turn", "more to the left" if found.turn[p] > 0 else "more to the right"
    kind = "tilt" if words.kind == "pelvis" else "direction"
    if found.towards is None:
        return kind, "off"
    return kind, direction_words(found.towards[p, joint])

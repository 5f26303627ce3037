"""Feedback per repetition against a group's template: its score and rank, the moments it departs
most, and the group's consistency.

- **Score**: the repetition's aligned MPJPE to the template (docs/method.md §13), as the result
  holds it (``GroupResult.pose_errors[template].aligned``); rank 1 is the closest.
- **Moments** (``moments``): up to three, apart in time, where one joint departs most from the
  template at the same moment of the technique — found along the same §13 alignment, said in a
  coach's words (``anatomy``, ``departures``): "X4: left knee 24° more bent than the template at
  0.62 s (template 0.58 s)". Joints with nothing to point (the suit's hands and feet) count in
  the score, not in the moments.
- **Consistency**: per joint, the mean over repetitions of its aligned position error to the
  template and the SD over repetitions; and the same of the whole-body score. The smaller, the
  more alike the repetitions are.

The template is any the result measured in 3D: NA-rot by default (one time warp for the body,
the best pose figure), LA, NA or LA-rot on request. What the result holds is reused (the scores,
the §13 alignments); what is computed is the departures, vectorised over frames and joints.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import MocapInputError
from ..core.methods import short_label
from ..core.results import GroupResult
from ..core.rotations import joint_quaternions
from ..kernels.pose import pose_dtw
from .anatomy import Body, body_of
from .departures import departures_within, facing_as_the_template, posture
from .moments import MIN_LAG, Moment, best_lag, describe, held, matched_frames, pick_moments

__all__ = [
    "DEFAULT_TEMPLATE",
    "Consistency",
    "GroupFeedback",
    "JointConsistency",
    "RepetitionFeedback",
    "consistency_of",
    "feedback_report",
    "feedback_template",
    "group_feedback",
]

DEFAULT_TEMPLATE = "na-rot"
PREFERENCE = ("na-rot", "la-rot", "na", "la")  # when the default was not computed
MOMENTS = 3
FLOOR_DEGREES = 10.0  # a departure smaller than this is not worth a coach's sentence
SEPARATION_SECONDS = 0.25  # two moments closer than this are one event
MAX_LAG_SECONDS = 0.3  # the largest lateness looked for
OPENING_SECONDS = 0.2  # how a repetition faces is read over the template's first this many seconds
GLITCH_FRAMES = 1  # a departure must last longer than this many template frames either side of its moment
TOLERANCE_SECONDS = 0.05  # "the same moment", give or take this (the alignment's jitter at a fast joint)


@dataclass(frozen=True)
class RepetitionFeedback:
    recording: int  # index into the group's recordings
    name: str  # its file
    score: float  # aligned MPJPE to the template, the files' units
    rank: int  # 1 = the closest to the template
    moments: tuple[Moment, ...]
    floor: float

    @property
    def label(self) -> str:
        return f"X{self.recording + 1}"

    @property
    def sentences(self) -> list[str]:
        return [m.sentence for m in self.moments] or [
            f"{self.label}: within {self.floor:g}° of the template throughout"
        ]

    def to_json(self) -> dict:
        return {
            "recording": self.name,
            "label": self.label,
            "score": round(self.score, 5),
            "rank": self.rank,
            "moments": [m.to_json() for m in self.moments],
            "sentences": self.sentences,
        }


@dataclass(frozen=True)
class JointConsistency:
    joint: str
    words: str
    mean: float  # mean over repetitions of its aligned position error to the template
    sd: float  # SD over repetitions of the same
    geodesic: float  # mean aligned geodesic error, degrees

    def to_json(self) -> dict:
        return {
            "joint": self.joint,
            "words": self.words,
            "mean": round(self.mean, 5),
            "sd": round(self.sd, 5),
            "geodesic": round(self.geodesic, 4),
        }


@dataclass(frozen=True)
class Consistency:
    """The repetitions' spread around the template: the whole body and per joint."""

    mean: float  # mean over repetitions of the score
    sd: float  # SD over repetitions of the score (0 for one repetition)
    joints: tuple[JointConsistency, ...]

    def to_json(self) -> dict:
        return {"mean": round(self.mean, 5), "sd": round(self.sd, 5), "joints": [j.to_json() for j in self.joints]}


@dataclass(frozen=True)
class GroupFeedback:
    group: str
    template: str  # the method whose template the repetitions are measured against
    repetitions: tuple[RepetitionFeedback, ...]  # in recording order
    consistency: Consistency
    frame_time: float
    naming: str  # how the joints were read (the roles' naming)
    floor: float  # degrees: smaller departures are not said

    @property
    def ranking(self) -> list[RepetitionFeedback]:
        return sorted(self.repetitions, key=lambda r: r.rank)

    @property
    def template_label(self) -> str:
        return short_label(self.template)

    def to_json(self) -> dict:
        return {
            "template": self.template,
            "measure": "aligned MPJPE (docs/method.md §13)",
            "naming": self.naming,
            "floor_degrees": self.floor,
            "ranking": [
                {"rank": r.rank, "label": r.label, "recording": r.name, "score": round(r.score, 5)}
                for r in self.ranking
            ],
            "repetitions": [r.to_json() for r in self.repetitions],
            "consistency": self.consistency.to_json(),
        }


def feedback_report(result: GroupResult, template: str | None = None) -> dict:
    """The group's feedback as the reports hold it (``GroupFeedback.to_json``), or why there is
    none: ``{"template", "error"}``."""
    try:
        return group_feedback(result, template).to_json()
    except MocapInputError as exc:
        return {"template": template, "error": exc.message}


def feedback_template(result: GroupResult, requested: str | None = None) -> str:
    """The template to give feedback against: ``requested`` (an error naming what was computed when
    it was not), or NA-rot, else the first of LA-rot, NA, LA the result measured."""
    measured = list(result.pose_errors)
    if requested is not None:
        if requested not in measured:
            labels = ", ".join(short_label(m) for m in measured) or "none"
            raise MocapInputError(
                f"no {short_label(requested)} template to give feedback against in this group "
                f"(measured in 3D: {labels}); average with --methods {requested}",
                result.group_path,
            )
        return requested
    for method in PREFERENCE:
        if method in measured:
            return method
    raise MocapInputError("no template measured in 3D: feedback needs the 3D measures", result.group_path)


def _ranks(scores: np.ndarray) -> np.ndarray:
    ranks = np.empty(len(scores), dtype=int)
    ranks[np.argsort(scores, kind="stable")] = np.arange(1, len(scores) + 1)
    return ranks


def _moment(k: int, pick, size, found, matched, frame_time: float, body: Body, lag_frames: int) -> Moment:
    i, j, start, stop = pick
    kind, direction = describe(found, i, j, body)
    lag = lag_frames * frame_time if lag_frames else None
    if lag is not None:
        direction = "later" if lag > 0 else "earlier"
    frame = int(found.frames[i, j])
    return Moment(
        recording=k,
        joint=body.joints[j].name,
        part=body.joints[j].part,
        kind=kind,
        degrees=float(size[i, j]),
        direction=direction,
        template_frame=i,
        frame=frame,
        time=frame * frame_time,
        template_time=i * frame_time,
        span=(float(matched[start] * frame_time), float(matched[stop - 1] * frame_time)),
        template_span=(start * frame_time, (stop - 1) * frame_time),
        lag=lag,
    )


def consistency_of(result: GroupResult, template: str, body: Body) -> Consistency:
    errors = result.pose_errors[template].aligned
    ddof = 1 if len(errors.mpjpe_per_joint) > 1 else 0
    per_joint = errors.mpjpe_per_joint
    means, sds, geodesics = (
        per_joint.mean(axis=0),
        per_joint.std(axis=0, ddof=ddof),
        errors.geodesic_per_joint.mean(axis=0),
    )
    joints = tuple(
        JointConsistency(j.name, j.words, float(means[j.index]), float(sds[j.index]), float(geodesics[j.index]))
        for j in body.joints
    )
    scores = errors.mpjpe_per_recording
    return Consistency(float(scores.mean()), float(scores.std(ddof=ddof)), joints)


def group_feedback(
    result: GroupResult,
    template: str | None = None,
    *,
    moments: int = MOMENTS,
    floor: float = FLOOR_DEGREES,
    separation: float = SEPARATION_SECONDS,
    max_lag: float = MAX_LAG_SECONDS,
    body: Body | None = None,
) -> GroupFeedback:
    """Feedback on every repetition of an averaged group against one of its templates (module
    docstring); ``template`` None: NA-rot, or the best the result measured."""
    template = feedback_template(result, template)
    if result.poses is None:
        raise MocapInputError("the result holds no poses: average with the 3D measures", result.group_path)
    skeleton = result.skeleton_template.skeleton
    body = body_of(skeleton) if body is None else body
    frame_time = result.frame_time
    q_template = joint_quaternions(skeleton, result.template(template).motion)
    p_template = result.poses.positions(q_template)
    shape = posture(q_template, p_template, body)
    up = None if shape.heading is None else shape.heading[0, 2]
    aligned = result.pose_errors[template].aligned
    scores = aligned.mpjpe_per_recording
    ranks = _ranks(scores)
    lag_frames = max(1, round(max_lag / frame_time))
    tolerance = round(TOLERANCE_SECONDS / frame_time)
    min_lag = max(tolerance + 1, int(np.ceil(MIN_LAG / frame_time - 1e-9)))
    repetitions = []
    for k, q in enumerate(result.poses.own_quaternions):
        p = result.poses.positions(q)
        path = aligned.paths[k] if aligned.paths is not None else pose_dtw(p_template, p)[1]
        matched = matched_frames(path, len(p_template))
        own = facing_as_the_template(posture(q, p, body, up), shape, matched, round(OPENING_SECONDS / frame_time))
        found = departures_within(shape, own, matched, body, tolerance)
        size = held(found.degrees, GLITCH_FRAMES)
        said = []
        for pick in pick_moments(size, frame_time=frame_time, limit=moments, floor=floor, separation=separation):
            lag = best_lag(shape, own, matched, pick[1], pick[2], pick[3], body, lag_frames, min_lag)
            said.append(_moment(k, pick, size, found, matched, frame_time, body, lag))
        repetitions.append(
            RepetitionFeedback(k, result.recording_names[k], float(scores[k]), int(ranks[k]), tuple(said), floor)
        )
    consistency = consistency_of(result, template, body)
    return GroupFeedback(result.group_path, template, tuple(repetitions), consistency, frame_time, body.naming, floor)

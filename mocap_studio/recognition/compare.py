"""Compare a recording (a student's) with a template (a master's), joint by joint, after DTW.

Alignment: DTW with Euclidean local cost over the posture of every frame, written as the local
rotation matrices of the non-root joints (9 numbers each). The step pattern is the asymmetric
one that gives every recording frame exactly one template frame (the template may hold still or
advance by up to two frames per recording frame, more only when it is over twice as long), and
the cost is the sum over recording frames. With symmetric2, a stretch where the student holds a
wrong posture costs less when the path runs through it vertically (weight 1 instead of 2), so
the template would freeze exactly where the student errs; here every recording frame weighs
the same whatever the path, and the deviation read off the alignment is the student's own.

Rotation matrices rather than Euler angles because two Euler triples can describe one rotation
and a wrap-around would look like a huge error; the Frobenius distance of two rotations grows monotonically with the angle between
them. The root's rotation is the whole body's orientation in the room; it is left out of the
alignment and, for its deviation, the student is first turned about the vertical (BVH's Y axis)
so as to face where the master faces over the opening frames (a student facing another wall
does nothing wrong, a student turning differently during the technique does).

Deviation of a joint at a frame: the angle of the rotation that takes the template's local
rotation of that joint to the recording's, at the template frame aligned with that recording
frame (the geodesic distance on SO(3), degrees, in [0, 180]).

Joints reported: by default the sixteen of the paper's channel set (``paper16``), which leaves
out the hand and foot sensors as the paper did (§2.1): their orientation is the least reliable
and, for a fist or a foot, the least telling; ``joints="all"`` reports every rotating joint.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.channels import PAPER16_JOINTS
from ..core.errors import MocapInputError
from ..core.kinematics import joint_rotations
from ..core.recording import Recording
from ..core.skeleton import ROTATION_SUFFIXES

DEFAULT_MOMENTS = 5
JOINT_SETS = ("paper16", "all")
MOMENT_SEPARATION_SECONDS = 0.25  # two moments closer than this are one event
HEADING_SECONDS = 0.2  # the opening stretch that fixes the direction the student faces


@dataclass(frozen=True)
class Moment:
    frame: int  # recording frame
    template_frame: int
    time: float  # seconds into the recording
    deviation: float  # mean over the joint angles (root left out) at this frame, degrees
    joint: str  # the joint angle that deviates most at this frame
    joint_deviation: float

    def to_json(self) -> dict:
        return {
            "frame": self.frame,
            "template_frame": self.template_frame,
            "time": round(self.time, 6),
            "deviation": round(self.deviation, 4),
            "joint": self.joint,
            "joint_deviation": round(self.joint_deviation, 4),
        }


@dataclass
class Comparison:
    joints: list[str]  # reported joints with rotation channels, skeleton order (the root first)
    frame_time: float  # the recording's
    warp: np.ndarray  # (N,) template frame aligned with each recording frame
    alignment_cost: np.ndarray  # (N,) posture distance at each recording frame after alignment
    deviation: np.ndarray  # (N, J) degrees
    alignment_distance: float  # mean posture distance per recording frame after alignment
    moments: list[Moment] = field(default_factory=list)
    joint_set: str = "paper16"
    root: str | None = None  # the root joint when reported: the body's orientation, not a joint angle
    template_name: str = "template"
    recording_name: str = "recording"

    @property
    def frames(self) -> int:
        return self.deviation.shape[0]

    @property
    def joint_mean(self) -> np.ndarray:
        return self.deviation.mean(axis=0)

    @property
    def joint_max(self) -> np.ndarray:
        return self.deviation.max(axis=0)

    @property
    def articulations(self) -> list[int]:
        """Columns of the joint angles proper: every reported joint but the root."""
        return [i for i, name in enumerate(self.joints) if name != self.root] or list(range(len(self.joints)))

    @property
    def over_time(self) -> np.ndarray:
        """(N,) mean deviation of the joint angles (root left out) at each recording frame."""
        return self.deviation[:, self.articulations].mean(axis=1)

    def ranking(self) -> list[tuple[str, float]]:
        """Joint angles from the largest mean deviation to the smallest; the root's orientation
        is not a joint angle and is reported on its own (``root_deviation``)."""
        columns = self.articulations
        means = self.joint_mean[columns]
        order = np.argsort(-means, kind="stable")
        return [(self.joints[columns[i]], float(means[i])) for i in order]

    @property
    def root_deviation(self) -> np.ndarray | None:
        """(N,) deviation of the body's orientation (root), heading fixed on the opening frames."""
        if self.root is None:
            return None
        return self.deviation[:, self.joints.index(self.root)]

    def to_json(self) -> dict:
        return {
            "template": self.template_name,
            "recording": self.recording_name,
            "frame_time": self.frame_time,
            "frames": self.frames,
            "alignment_distance": self.alignment_distance,
            "joint_set": self.joint_set,
            "joints": [
                {"joint": name, "mean": round(mean, 4), "max": round(float(self.joint_max[self.joints.index(name)]), 4)}
                for name, mean in self.ranking()
            ],
            "root": None
            if self.root is None
            else {
                "joint": self.root,
                "mean": round(float(self.root_deviation.mean()), 4),
                "max": round(float(self.root_deviation.max()), 4),
            },
            "moments": [m.to_json() for m in self.moments],
            "over_time": [round(float(v), 4) for v in self.over_time],
            "warp": [int(v) for v in self.warp],
        }


def rotation_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle in degrees of the rotation between rotation matrices a and b (…, 3, 3)."""
    trace = np.einsum("...ji,...ji->...", a, b)  # trace(aᵀ b)
    return np.degrees(np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0)))


def best_heading(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The turn about the vertical (BVH's Y axis) that best takes the rotations ``source`` onto
    ``target`` (…, 3, 3): the Ry(θ) minimising Σ‖Ry(θ)·source_t − target_t‖².

    With A = Σ source_t·target_tᵀ, tr(Ry(θ)·A) = cos θ (A₀₀ + A₂₂) + sin θ (A₂₀ − A₀₂) + A₁₁,
    which is largest at θ = atan2(A₂₀ − A₀₂, A₀₀ + A₂₂).
    """
    a = np.einsum("tij,tkj->ik", source, target)
    theta = np.arctan2(a[2, 0] - a[0, 2], a[0, 0] + a[2, 2])
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def align_to_template(recording: np.ndarray, template: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Asymmetric DTW: the warp w (N,) from recording frames to template frames with w(0) = 0,
    w(N−1) = M−1, steps w(i) − w(i−1) in 0..max_step, minimising Σ_i ‖recording_i − template_w(i)‖.

    Returns (warp, cost per recording frame). Among equal costs the diagonal step wins.
    """
    from scipy.spatial.distance import cdist  # here, not at import: scipy.spatial costs ~1 s to load

    cost = cdist(recording, template)  # (N, M) Euclidean
    n, m = cost.shape
    if n == 1:
        return np.zeros(1, dtype=np.int64), cost[:, 0].copy()
    max_step = max(2, -(-(m - 1) // (n - 1)))
    total = np.full((n, m), np.inf)
    step = np.zeros((n, m), dtype=np.int8)
    total[0, 0] = cost[0, 0]
    for i in range(1, n):
        previous = total[i - 1]
        best = np.full(m, np.inf)
        best[1:] = previous[:-1]
        choice = np.ones(m, dtype=np.int8)
        for s in [0] + list(range(2, max_step + 1)):
            shifted = previous if s == 0 else np.concatenate([np.full(s, np.inf), previous[:-s]])
            better = shifted < best
            best = np.where(better, shifted, best)
            choice[better] = s
        total[i] = cost[i] + best
        step[i] = choice
    warp = np.empty(n, dtype=np.int64)
    j = m - 1
    for i in range(n - 1, -1, -1):
        warp[i] = j
        j -= int(step[i, j]) if i > 0 else 0
    return warp, cost[np.arange(n), warp]


def reported_joints(recording: Recording, joint_set: str = "paper16") -> list[int]:
    """Indices of the rotating joints of the set; ``paper16`` falls back to all when the
    skeleton lacks one of its joints (another suit)."""
    if joint_set not in JOINT_SETS:
        raise MocapInputError(f"unknown joint set {joint_set!r}; choose from {', '.join(JOINT_SETS)}")
    skeleton = recording.skeleton
    rotating = [i for i, joint in enumerate(skeleton.joints) if any(c in ROTATION_SUFFIXES for c in joint.channels)]
    if joint_set == "paper16" and all(name in skeleton.joint_names for name in PAPER16_JOINTS):
        wanted = set(PAPER16_JOINTS)
        return [i for i in rotating if skeleton.joints[i].name in wanted]
    return rotating


def _check_same_skeleton(template: Recording, recording: Recording) -> None:
    difference = template.skeleton.first_difference(recording.skeleton)
    if difference is not None:
        where = recording.source if recording.source is not None else None
        raise MocapInputError(f"cannot compare with the template: {difference}", where)
    for what, rec in (("template", template), ("recording", recording)):
        if rec.frames < 2:
            raise MocapInputError(f"the {what} has {rec.frames} frame(s); comparing needs at least 2", rec.source)


def compare_recordings(
    template: Recording,
    recording: Recording,
    *,
    moments: int = DEFAULT_MOMENTS,
    joints: str = "paper16",
) -> Comparison:
    """Align ``recording`` to ``template`` by DTW and measure every joint's deviation."""
    _check_same_skeleton(template, recording)
    joint_set = joints
    joints = reported_joints(recording, joint_set)
    root = 0
    rot_t = joint_rotations(template.skeleton, template.motion)
    rot_r = joint_rotations(recording.skeleton, recording.motion)
    posture_joints = [j for j in reported_joints(recording, "all") if j != root] or [root]
    posture_t = np.concatenate([rot_t[j].reshape(template.frames, 9) for j in posture_joints], axis=1)
    posture_r = np.concatenate([rot_r[j].reshape(recording.frames, 9) for j in posture_joints], axis=1)
    warp, frame_cost = align_to_template(posture_r, posture_t)
    deviation = np.empty((recording.frames, len(joints)))
    for column, j in enumerate(joints):
        aligned_template = rot_t[j][warp]
        student = rot_r[j]
        if j == root:
            # heading from the opening frames, where both stand ready: a turn during the
            # technique is part of it and must show, the direction the room faces must not
            opening = slice(0, max(2, int(round(HEADING_SECONDS / recording.frame_time))))
            student = best_heading(student[opening], aligned_template[opening]) @ student
        deviation[:, column] = rotation_angle(aligned_template, student)
    names = [recording.skeleton.joints[j].name for j in joints]
    result = Comparison(
        joints=names,
        frame_time=recording.frame_time,
        warp=warp,
        alignment_cost=frame_cost,
        deviation=deviation,
        alignment_distance=float(frame_cost.mean()),
        joint_set=joint_set if len(joints) < len(reported_joints(recording, "all")) else "all",
        root=recording.skeleton.joints[root].name if root in joints else None,
        template_name=template.name,
        recording_name=recording.name,
    )
    result.moments = largest_moments(result, moments)
    return result


def largest_moments(comparison: Comparison, count: int = DEFAULT_MOMENTS) -> list[Moment]:
    """The frames of largest mean deviation, each the peak of its own event.

    Peaks closer than MOMENT_SEPARATION_SECONDS to a larger one are the same event seen twice.
    """
    over_time = comparison.over_time
    separation = max(1, int(round(MOMENT_SEPARATION_SECONDS / comparison.frame_time)))
    chosen: list[int] = []
    for frame in np.argsort(-over_time, kind="stable"):
        if len(chosen) >= count:
            break
        if all(abs(int(frame) - c) >= separation for c in chosen):
            chosen.append(int(frame))
    out = []
    columns = comparison.articulations
    for frame in chosen:
        worst = columns[int(np.argmax(comparison.deviation[frame, columns]))]
        out.append(
            Moment(
                frame=frame,
                template_frame=int(comparison.warp[frame]),
                time=frame * comparison.frame_time,
                deviation=float(over_time[frame]),
                joint=comparison.joints[worst],
                joint_deviation=float(comparison.deviation[frame, worst]),
            )
        )
    return out

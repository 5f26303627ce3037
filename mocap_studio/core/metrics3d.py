"""3D error measures of a template against the recordings of its group (docs/method.md §13).

Inputs are pose positions (``pose_positions.root_relative_positions``: the reference recording's
offsets for the template and every recording, root at the origin) and the local joint
quaternions they came from. The joints are the skeleton's joints; the root's position error is
0 by construction and it counts in the mean over joints as every joint does.

- Aligned: symmetric1 DTW between the template's and the recording's pose sequences, local cost
  the sum over joints of squared distances (``kernels.pose``). For each template frame i,
  the mean over the path pairs (i, j) of ‖p_i − p_j‖ per joint; then the mean over template
  frames. The geodesic error of a joint, 2·acos|⟨q_i, q_j⟩| in degrees, is averaged the same way.
- Plain (linear time): the same with the identity path, between sequences already time-normalised
  to the template's length (slerp): LA's natural measure, the aligned one NA's.
- MPJPE of a recording = the mean over joints of the per-joint figure (the means commute);
  group figures are means over recordings.

The fourth flag rule (§7, §13): a joint whose paper template (LA or NA) lies more than 15°
(parameter) geodesic further from the recordings than the same method's rotation-space template
is flagged, naming its Euler channels. ``geodesic_flags`` returns what a ``results.Flag``
needs, one per channel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mocap_studio.kernels.blas_threads import single_threaded_blas
from mocap_studio.kernels.parallel import parallel_map
from mocap_studio.kernels.pose import dtw_path_kernel, frame_errors_kernel, row_norms, window_code

from .methods import get_method
from .pose_positions import check_quaternions

__all__ = [
    "GEODESIC_FLAG_DEGREES",
    "GeodesicFlag",
    "PoseErrors",
    "aligned_errors",
    "geodesic_flags",
    "plain_errors",
    "rotation_channels_by_joint",
]

GEODESIC_FLAG_DEGREES = 15.0


@dataclass(frozen=True)
class PoseErrors:
    """One template against the K recordings of its group; lengths in the file's units."""

    mpjpe_per_joint: np.ndarray  # (K, J) position error per recording and joint
    geodesic_per_joint: np.ndarray  # (K, J) degrees
    mpjpe_per_frame: np.ndarray  # (L, J) per template frame, mean over recordings (deviation colouring)
    geodesic_per_frame: np.ndarray  # (L, J) degrees, the same
    distances: np.ndarray | None = None  # (K,) symmetric1 DTW distances (aligned measures only)
    paths: tuple[np.ndarray, ...] | None = None  # K × (P, 2) the alignments (aligned measures only)

    @property
    def mpjpe_per_recording(self) -> np.ndarray:
        return self.mpjpe_per_joint.mean(axis=1)

    @property
    def mpjpe(self) -> float:
        """The group figure: mean over recordings (and joints)."""
        return float(self.mpjpe_per_joint.mean())

    @property
    def mpjpe_joint(self) -> np.ndarray:
        return self.mpjpe_per_joint.mean(axis=0)

    @property
    def geodesic_joint(self) -> np.ndarray:
        return self.geodesic_per_joint.mean(axis=0)


def _check_template(positions, quaternions):
    pos = np.asarray(positions, dtype=np.float64)
    if pos.ndim != 3 or pos.shape[2] != 3 or pos.shape[0] == 0:
        raise ValueError(f"template positions must be (L, J, 3); got {pos.shape}")
    q = check_quaternions(quaternions, "template quaternions", joints=pos.shape[1])
    if q.shape[:2] != pos.shape[:2]:
        raise ValueError(f"template quaternions {q.shape} do not match its positions {pos.shape}")
    return pos, q


def _check_recordings(positions, quaternions, joints: int, length: int | None = None):
    """[(positions (N, J, 3), quaternions (N, J, 4)), …] checked; length: the N all must have."""
    if len(positions) != len(quaternions) or not len(positions):
        raise ValueError("need positions and quaternions of the same K ≥ 1 recordings")
    out = []
    for r, (pos, q) in enumerate(zip(positions, quaternions)):
        pos = np.ascontiguousarray(pos, dtype=np.float64)
        q = check_quaternions(q, f"recording {r} quaternions", joints=joints)
        if pos.shape != q.shape[:-1] + (3,) or q.ndim != 3 or not len(q):
            raise ValueError(f"recording {r}: positions {pos.shape} do not match quaternions {q.shape}")
        if length is not None and len(q) != length:
            raise ValueError(
                f"recording {r} has {len(q)} frames: the plain measure needs recordings "
                f"time-normalised to the template's {length}"
            )
        if not np.isfinite(pos).all():
            raise ValueError(f"recording {r}: positions contain NaN or infinite values")
        out.append((pos, q))
    return out


def _frame_errors(tpos, tq, rpos, rq, path):
    err, geo = np.empty(tpos.shape[:2]), np.empty(tpos.shape[:2])
    frame_errors_kernel(tpos, tq, rpos, rq, path, err, geo)
    return err, geo


def _collect(per_recording, distances=None, paths=None) -> PoseErrors:
    """PoseErrors from [(frame errors (L, J), frame geodesics (L, J)), …] in recording order."""
    err = np.stack([e for e, _ in per_recording])  # (K, L, J): K·L·J numbers, as small as the inputs' positions
    geo = np.stack([g for _, g in per_recording])
    return PoseErrors(err.mean(axis=1), geo.mean(axis=1), err.mean(axis=0), geo.mean(axis=0), distances, paths)


def aligned_errors(
    template_positions, template_quaternions, recording_positions, recording_quaternions, *, window=None, n_jobs=None
) -> PoseErrors:
    """Aligned MPJPE and geodesic error of a template to each recording (docs/method.md §13).

    template_positions (L, J, 3), template_quaternions (L, J, 4); recording_positions and
    recording_quaternions: sequences of K arrays (N_k, J, 3) and (N_k, J, 4), any lengths.
    window: Sakoe–Chiba half-width of the alignment, or None. Recordings run on the pool.
    """
    tpos, tq = _check_template(template_positions, template_quaternions)
    recordings = _check_recordings(recording_positions, recording_quaternions, tpos.shape[1])
    flat = tpos.reshape(len(tpos), -1)
    flat_sq = row_norms(flat)
    windows = [window_code(window, len(tpos), len(q)) for _, q in recordings]

    def one(r):
        rpos, rq = recordings[r]
        rflat = rpos.reshape(len(rpos), -1)
        distance, path = dtw_path_kernel(flat, flat_sq, np.ascontiguousarray(rflat.T), row_norms(rflat), windows[r])
        return distance, _frame_errors(tpos, tq, rpos, rq, path), path

    with single_threaded_blas():
        results = parallel_map(one, range(len(recordings)), n_jobs)
    return _collect([e for _, e, _ in results], np.array([d for d, _, _ in results]), tuple(p for _, _, p in results))


def plain_errors(template_positions, template_quaternions, recording_positions, recording_quaternions) -> PoseErrors:
    """Plain (linear-time) MPJPE and geodesic error: frame t against frame t.

    recording_positions (K, L, J, 3) and recording_quaternions (K, L, J, 4) (or sequences of
    (L, J, ·)): the recordings already time-normalised to the template's L frames (slerp)."""
    tpos, tq = _check_template(template_positions, template_quaternions)
    recordings = _check_recordings(recording_positions, recording_quaternions, tpos.shape[1], len(tpos))
    identity = np.repeat(np.arange(len(tpos), dtype=np.int64)[:, None], 2, axis=1)
    return _collect([_frame_errors(tpos, tq, rpos, rq, identity) for rpos, rq in recordings])


@dataclass(frozen=True)
class GeodesicFlag:
    """A joint the fourth flag rule found: the paper template's rotation lies ``excess`` degrees
    further from the recordings than the rotation-space template's."""

    joint: str
    channels: tuple[str, ...]  # the joint's Euler channels, e.g. ("LeftArm.Rz", "LeftArm.Ry", "LeftArm.Rx")
    method: str  # "la" or "na"
    paper_degrees: float  # mean geodesic error of the paper template's joint
    rotation_degrees: float  # the same for the rotation-space template
    recordings: tuple[int, ...]  # where the gap exceeds the threshold recording by recording
    threshold: float

    kind = "geodesic_3d"

    @property
    def excess(self) -> float:
        return self.paper_degrees - self.rotation_degrees

    @property
    def reason(self) -> str:
        method = get_method(self.method)
        paper, rot = method.short_label, get_method(method.twin).short_label
        return (
            f"in 3D the {paper} template's {self.joint} lies {self.paper_degrees:.1f}° (geodesic, mean over "
            f"recordings) from the recordings, {self.excess:.1f}° further than the {rot} template's "
            f"{self.rotation_degrees:.1f}° (limit {self.threshold:g}°): its channels "
            f"{', '.join(self.channels)} are probably on the wrong branch or period"
        )

    def flag_fields(self) -> list[dict]:
        """One ``results.Flag(**fields)`` per Euler channel of the joint."""
        return [
            {
                "channel": c,
                "kind": self.kind,
                "reason": self.reason,
                "recordings": self.recordings,
                "method": self.method,
            }
            for c in self.channels
        ]


def geodesic_flags(
    method: str, paper_geodesic, rotation_geodesic, joint_channels, *, threshold: float = GEODESIC_FLAG_DEGREES
) -> list[GeodesicFlag]:
    """The fourth flag rule of docs/method.md §13 for one paper method ("la" or "na").

    paper_geodesic, rotation_geodesic (K, J): per recording and joint geodesic errors (degrees)
    of the paper template and of the same method's rotation-space template, both by the same
    measure (the method's natural one: plain for LA, aligned for NA); joint_channels: per joint its
    name and rotation channel names, [(name, (channel, …)), …]. Joints without rotation
    channels are never flagged (nothing to name)."""
    if not get_method(method).paper:
        raise ValueError(f"the 3D flag rule compares a paper method with its twin; {method!r} is none")
    paper = np.asarray(paper_geodesic, dtype=np.float64)
    rotation = np.asarray(rotation_geodesic, dtype=np.float64)
    if paper.ndim != 2 or paper.shape != rotation.shape or paper.shape[1] != len(joint_channels):
        raise ValueError(
            f"need (K, J) geodesic errors for both templates and J = {len(joint_channels)} joints; "
            f"got {paper.shape} and {rotation.shape}"
        )
    gap = paper - rotation
    flags = []
    for j in np.flatnonzero(gap.mean(axis=0) > threshold):
        name, channels = joint_channels[j]
        if channels:
            flags.append(
                GeodesicFlag(
                    name,
                    tuple(channels),
                    method,
                    float(paper[:, j].mean()),
                    float(rotation[:, j].mean()),
                    tuple(int(k) for k in np.flatnonzero(gap[:, j] > threshold)),
                    float(threshold),
                )
            )
    return flags


def rotation_channels_by_joint(skeleton) -> list[tuple[str, tuple[str, ...]]]:
    """[(joint name, its rotation channel names in file order), …]: geodesic_flags' joint_channels."""
    return [(j.name, tuple(f"{j.name}.{c}" for c in j.channels if c[0] == "R")) for j in skeleton.joints]

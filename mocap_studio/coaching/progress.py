"""Progress across sessions: one athlete's techniques recorded in two or more sessions.

A session is a folder whose technique folders carry the same names in every session
(``shorin_ryu/session1/mae_geri_left`` and ``shorin_ryu/session2/mae_geri_left``). Per technique,
every session's group is averaged into its template (NA-rot by default), and between each
session and the one before it that holds the technique:

- **how far the template moved**, per joint: the geodesic angle between the two templates' joint
  rotations along the §13 alignment of the two (docs/method.md §13: symmetric1 pose DTW, the
  earlier template as the reference, both posed with the earlier session's offsets), the mean
  over the earlier template's frames and where it is largest;
- **whether the repetitions got more consistent**: the consistency of each session (the mean
  over repetitions of their aligned MPJPE to their own template, ``feedback.consistency_of``),
  later against earlier: more consistent below 95 %, less above 105 %, about as consistent
  between.

A technique missing from some sessions is said, not an error; so is a group that cannot be
averaged, or two sessions whose skeletons differ. Everything here is Qt-free data; the stills
and the HTML are ``render/progress_report.py``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.dataset import TechniqueGroup, scan_dataset
from ..core.engine import average_group
from ..core.errors import MocapInputError
from ..core.metrics3d import aligned_errors
from ..core.parameters import AveragingParameters
from ..core.pose_positions import root_relative_positions, skeleton_arrays
from ..core.recording import Recording
from ..core.rotations import joint_quaternions
from .anatomy import body_of
from .feedback import DEFAULT_TEMPLATE, Consistency, consistency_of
from .moments import matched_frames

__all__ = [
    "JointChange",
    "Progress",
    "SessionTechnique",
    "TechniqueProgress",
    "TemplateChange",
    "aligned_templates",
    "session_progress",
]

SAME = 0.05  # consistency within ±5 % of the earlier session's is "about as consistent"
ProgressCallback = Callable[[int, int, str], None]  # (done, total, what)


@dataclass(frozen=True)
class SessionTechnique:
    """One technique in one session: its averaged template and consistency, or why there is none."""

    session: str
    technique: str
    recordings: int = 0
    template: Recording | None = None  # the template as a recording (the group's skeleton)
    quaternions: np.ndarray | None = None  # (L, J, 4) its joint rotations
    consistency: Consistency | None = None
    error: str | None = None

    @property
    def averaged(self) -> bool:
        return self.error is None

    def to_json(self) -> dict:
        if self.error is not None:
            return {"session": self.session, "error": self.error}
        return {
            "session": self.session,
            "recordings": self.recordings,
            "frames": self.template.frames,
            "seconds": round(self.template.frames * self.template.frame_time, 4),
            "consistency": self.consistency.to_json(),
        }


@dataclass(frozen=True)
class JointChange:
    joint: str
    words: str
    degrees: float  # mean over the earlier template's frames of the geodesic angle, along the alignment
    largest: float  # its largest over those frames
    at: float  # seconds into the earlier template where it is largest

    def to_json(self) -> dict:
        return {
            "joint": self.joint,
            "words": self.words,
            "degrees": round(self.degrees, 3),
            "largest": round(self.largest, 3),
            "at": round(self.at, 4),
        }


@dataclass(frozen=True)
class TemplateChange:
    """How a technique's template moved from one session to a later one."""

    earlier: str
    later: str
    joints: tuple[JointChange, ...] = ()  # in skeleton order
    degrees: float = 0.0  # mean over joints
    mpjpe: float = 0.0  # aligned MPJPE between the two templates, the files' units
    matched: np.ndarray | None = None  # (L_earlier,) the later template's frame at each earlier frame
    consistency: tuple[float, float] = (0.0, 0.0)  # earlier, later
    error: str | None = None  # why the two cannot be compared (different skeletons)

    @property
    def verdict(self) -> str:
        before, after = self.consistency
        if after < (1 - SAME) * before:
            return "more consistent"
        if after > (1 + SAME) * before:
            return "less consistent"
        return "about as consistent"

    def to_json(self) -> dict:
        if self.error is not None:
            return {"earlier": self.earlier, "later": self.later, "error": self.error}
        return {
            "earlier": self.earlier,
            "later": self.later,
            "degrees": round(self.degrees, 3),
            "mpjpe": round(self.mpjpe, 5),
            "consistency": [round(c, 5) for c in self.consistency],
            "verdict": self.verdict,
            "joints": [j.to_json() for j in self.joints],
        }


@dataclass(frozen=True)
class TechniqueProgress:
    technique: str
    entries: tuple[SessionTechnique | None, ...]  # per session, None where the session lacks it
    changes: tuple[TemplateChange, ...]

    @property
    def missing(self) -> list[int]:
        return [i for i, entry in enumerate(self.entries) if entry is None]

    def to_json(self, sessions: Sequence[str]) -> dict:
        return {
            "technique": self.technique,
            "sessions": [None if e is None else e.to_json() for e in self.entries],
            "missing": [sessions[i] for i in self.missing],
            "changes": [c.to_json() for c in self.changes],
        }


@dataclass(frozen=True)
class Progress:
    sessions: tuple[str, ...]
    folders: tuple[str, ...]
    template: str
    techniques: tuple[TechniqueProgress, ...]

    def to_json(self) -> dict:
        return {
            "sessions": list(self.sessions),
            "folders": list(self.folders),
            "template": self.template,
            "techniques": [t.to_json(self.sessions) for t in self.techniques],
        }


def session_names(folders: Sequence[Path]) -> tuple[str, ...]:
    """Each session by its folder's name; by the path given where two names are the same."""
    names = [folder.resolve().name or str(folder) for folder in folders]
    return tuple(name if names.count(name) == 1 else str(folder) for name, folder in zip(names, folders))


def averaged_technique(
    session: str, group: TechniqueGroup, template: str, parameters: AveragingParameters
) -> SessionTechnique:
    technique = group.path
    try:
        result = average_group(group, parameters)
    except MocapInputError as exc:
        return SessionTechnique(session, technique, len(group.files), error=exc.message)
    if template not in result.pose_errors:
        return SessionTechnique(session, technique, len(group.files), error=f"no {template} template was computed")
    recording = result.template(template)
    body = body_of(result.skeleton_template.skeleton)
    return SessionTechnique(
        session,
        technique,
        len(result.recording_names),
        recording,
        joint_quaternions(recording.skeleton, recording.motion),
        consistency_of(result, template, body),
    )


def template_change(earlier: SessionTechnique, later: SessionTechnique) -> TemplateChange:
    consistency = (earlier.consistency.mean, later.consistency.mean)
    skeleton = earlier.template.skeleton
    difference = skeleton.first_difference(later.template.skeleton)  # offsets may differ: posed with the earlier's
    if difference is not None:
        return TemplateChange(
            earlier.session, later.session, consistency=consistency, error=f"the skeletons differ ({difference})"
        )
    parents, offsets = skeleton_arrays(skeleton)  # both posed with the earlier session's offsets
    pose_a = root_relative_positions(earlier.quaternions, parents, offsets)
    pose_b = root_relative_positions(later.quaternions, parents, offsets)
    errors = aligned_errors(pose_a, earlier.quaternions, [pose_b], [later.quaternions])
    per_frame = errors.geodesic_per_frame  # (L_earlier, J): one recording, so its own curves
    body = body_of(skeleton)
    frame_time = earlier.template.frame_time
    joints = tuple(
        JointChange(
            j.name,
            j.words,
            float(errors.geodesic_per_joint[0, j.index]),
            float(per_frame[:, j.index].max()),
            float(np.argmax(per_frame[:, j.index]) * frame_time),
        )
        for j in body.joints
    )
    matched = matched_frames(errors.paths[0], len(pose_a))
    return TemplateChange(
        earlier.session,
        later.session,
        joints,
        float(errors.geodesic_per_joint.mean()),
        float(errors.mpjpe_per_recording[0]),
        matched,
        consistency,
    )


def aligned_templates(technique: TechniqueProgress) -> list[tuple[str, Recording]]:
    """(session, template) of every session whose template can be shown beside the first one's,
    each on the first template's time axis: frame i is the frame the §13 alignment pairs with the
    first template's frame i, so one frame shows the same moment of the technique in all."""
    present = [e for e in technique.entries if e is not None and e.averaged]
    if not present:
        return []
    first = present[0]
    parents, offsets = skeleton_arrays(first.template.skeleton)
    reference = root_relative_positions(first.quaternions, parents, offsets)
    out = [(first.session, first.template)]
    for entry in present[1:]:
        if first.template.skeleton.first_difference(entry.template.skeleton) is not None:
            continue  # another skeleton: no common pose to align (the change says why)
        positions = root_relative_positions(entry.quaternions, parents, offsets)
        path = aligned_errors(reference, first.quaternions, [positions], [entry.quaternions]).paths[0]
        matched = matched_frames(path, len(reference))
        motion = entry.template.motion[matched]
        out.append((entry.session, Recording(entry.template.skeleton, first.template.frame_time, motion)))
    return out


def technique_progress(technique: str, entries: list[SessionTechnique | None]) -> TechniqueProgress:
    changes, previous = [], None
    for entry in entries:
        if entry is None or not entry.averaged:
            continue
        if previous is not None:
            changes.append(template_change(previous, entry))
        previous = entry
    return TechniqueProgress(technique, tuple(entries), tuple(changes))


def session_progress(
    folders: Sequence[str | Path],
    *,
    template: str = DEFAULT_TEMPLATE,
    parameters: AveragingParameters | None = None,
    progress: ProgressCallback | None = None,
) -> Progress:
    """The progress of every technique across the sessions, in the order given (module docstring).
    ``parameters``: the averaging's (by default: the template's method alone, no 3D flag)."""
    folders = [Path(f) for f in folders]
    if len(folders) < 2:
        raise MocapInputError("progress compares two sessions or more; give at least two session folders")
    for folder in folders:
        if not folder.is_dir():
            raise MocapInputError("not a folder" if folder.exists() else "no such folder", folder)
    parameters = parameters or AveragingParameters(methods=(template,), geodesic_threshold=None)
    names = session_names(folders)
    groups = [{g.path: g for g in scan_dataset(folder).groups} for folder in folders]
    techniques = sorted({path for found in groups for path in found})
    if not techniques:
        raise MocapInputError("no technique folder (a folder holding .bvh files) in any session", folders[0])
    total, done, out = sum(len(g) for g in groups), 0, []
    for technique in techniques:
        entries = []
        for name, found in zip(names, groups):
            if technique not in found:
                entries.append(None)
                continue
            if progress is not None:
                progress(done, total, f"{name}/{technique}")
            entries.append(averaged_technique(name, found[technique], template, parameters))
            done += 1
        out.append(technique_progress(technique, entries))
    if progress is not None:
        progress(total, total, "")
    return Progress(names, tuple(str(f) for f in folders), template, tuple(out))

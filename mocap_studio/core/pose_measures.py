"""The 3D measures of a group's templates (docs/method.md §13), as the engine, the edits and the report use them.

``metrics3d`` measures arrays; this module measures templates: a template's motion matrix
becomes joint rotations (every rotation channel composed in file order, ``rotations``) and pose
positions with the reference recording's offsets (``pose_inputs``), and is measured against
every recording of its group both ways: **aligned** (symmetric1 pose DTW against each recording
as recorded) and **plain** (frame against frame, against the recordings time-normalised to the
template's L frames by slerp). What is measured is the template as written (its file's Euler
angles), so the four methods, an LCAC edit and the medoid recording are measured alike.

A joint's 3D error, as an edit shows it before → after (:class:`Joint3D`), is its geodesic
error — the only per-joint figure its own rotation changes (its position hangs on its parents)
— by the method's natural measure (plain for LA and LA-rot, aligned for NA and NA-rot), and
beside it the mean position error of the joints it moves (the limb below it).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..kernels.blas_threads import single_threaded_blas
from .methods import get_method, is_method
from .metrics3d import PoseErrors, aligned_errors, plain_errors
from .pose_inputs import PoseInputs
from .rotations import joint_quaternions
from .skeleton import Skeleton

__all__ = ["MEASURES", "Joint3D", "TemplateErrors", "descendants", "joint_error", "measure_templates"]

MEASURES = ("aligned", "plain")


@dataclass(frozen=True)
class TemplateErrors:
    """One template against the K recordings of its group, both ways (``metrics3d.PoseErrors``:
    per recording and joint, per template frame and joint; lengths in the file's units)."""

    aligned: PoseErrors
    plain: PoseErrors

    def by(self, measure: str) -> PoseErrors:
        if measure not in MEASURES:
            raise ValueError(f"measure must be one of {', '.join(MEASURES)}, got {measure!r}")
        return getattr(self, measure)

    def natural(self, method: str) -> PoseErrors:
        """LA's and LA-rot's plain figure, NA's and NA-rot's aligned one (the medoid: aligned)."""
        return self.by(natural_measure(method))

    def group_json(self) -> dict:
        """The group figures: MPJPE and geodesic error (mean over joints), both ways."""
        return {f"{figure}_{m}": _mean(self.by(m), figure) for m in MEASURES for figure in ("mpjpe", "geodesic")}

    def joint_json(self, j: int) -> dict:
        return {
            f"{figure}_{m}": float(getattr(self.by(m), f"{figure}_joint")[j])
            for m in MEASURES
            for figure in ("mpjpe", "geodesic")
        }


def natural_measure(template: str) -> str:
    """The measure a template is judged by: its method's (the medoid recording: aligned)."""
    return get_method(template).natural_measure if is_method(template) else "aligned"


def _mean(errors: PoseErrors, figure: str) -> float:
    return float((errors.mpjpe_per_joint if figure == "mpjpe" else errors.geodesic_per_joint).mean())


@dataclass(frozen=True)
class Joint3D:
    """A joint's 3D error in one template (see the module's docstring)."""

    joint: str
    measure: str  # "plain" | "aligned"
    geodesic: float  # degrees, mean over recordings and template frames
    limb: float | None  # mean position error of the joints below it (file units); None for a leaf

    def describe(self, before: Joint3D | None = None) -> str:
        if before is None:
            return f"{self.joint} {self.geodesic:.1f}°" + ("" if self.limb is None else f", limb {self.limb:.1f}")
        text = f"{self.joint} {before.geodesic:.1f}° → {self.geodesic:.1f}°"
        if self.limb is not None and before.limb is not None:
            text += f" (limb {before.limb:.1f} → {self.limb:.1f})"
        return text

    def to_json(self) -> dict:
        return {"joint": self.joint, "measure": self.measure, "geodesic": self.geodesic, "limb": self.limb}


def descendants(parents: np.ndarray, joint: int) -> list[int]:
    """The joints below ``joint`` (parents listed before children, as skeletons keep them)."""
    below = {joint}
    for j in range(joint + 1, len(parents)):
        if parents[j] in below:
            below.add(j)
    below.discard(joint)
    return sorted(below)


def joint_error(errors: TemplateErrors, method: str, joint: int, names: list[str], parents: np.ndarray) -> Joint3D:
    measure = natural_measure(method)
    figures = errors.by(measure)
    below = descendants(parents, joint)
    limb = float(figures.mpjpe_per_joint[:, below].mean()) if below else None
    return Joint3D(names[joint], measure, float(figures.geodesic_per_joint[:, joint].mean()), limb)


def measure_templates(
    poses: PoseInputs,
    skeleton: Skeleton,
    motions: Mapping[str, np.ndarray],
    quaternions: Mapping[str, np.ndarray] | None = None,
) -> dict[str, TemplateErrors]:
    """Both measures of every template: ``motions`` name -> motion matrix (L, channels) in the
    group's skeleton, ``quaternions`` name -> joint rotations (L, J, 4) (the medoid recording)."""
    rotations = {name: joint_quaternions(skeleton, motion) for name, motion in motions.items()}
    rotations.update(quaternions or {})
    with single_threaded_blas():  # the pose DTW's products run on the pool's threads
        own_positions = poses.own_positions()
        resampled = poses.resampled_positions()
        out = {}
        for name, q in rotations.items():
            positions = poses.positions(q)
            out[name] = TemplateErrors(
                aligned=aligned_errors(positions, q, own_positions, poses.own_quaternions),
                plain=plain_errors(positions, q, resampled, poses.quaternions),
            )
    return out

"""What the 3D review shows, without drawing it: skeletons, their places and deviations.

The K source recordings stand behind (``scene_layout``: a row, an arc or a grid), the shown
templates in front, every skeleton moved by a constant offset so that no two footprints overlap
over the whole time axis. Per-joint deviation of a template from the sources (docs/method.md §8 circular
difference, mean over the joint's rotation channels and the K recordings) tells the expert where
to look. Between frames the poses are slerped per joint (``pose_interpolation``), so slow motion
moves at every picture.

What is drawn of a skeleton is its body: a "bone" to a joint whose translation channels move it
away from its OFFSET is no bone (Bandai Namco's files hang the walking body on a reference root
that stays on the floor at the origin), and a point no drawn bone reaches is not drawn. Takes that
travel further than the performer is tall are shown in place (each skeleton's body keeps its
first horizontal position), or every skeleton would be a speck on a long floor.

Qt- and VTK-free: the renderer (``mocap_studio.render``, which also picks the colours from its
palette) and the widget read this model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from ..core.angles import angular_difference
from ..core.flagging import recording_label
from ..core.kinematics import Pose, forward_kinematics
from ..core.methods import label as method_label
from ..core.methods import method_keys, short_label
from ..core.recording import Recording
from ..core.results import GroupResult
from ..core.skeleton import ROTATION_SUFFIXES
from . import scene_layout as layout
from .pose_interpolation import PoseTracks, split_position
from .scene_layout import UP, Arrangement, Footprint, estimate_facing  # noqa: F401 - the scene's vocabulary


class ColourMode(StrEnum):
    """The skeletons' colours, or their joints' deviation at the shown frame, or over all frames."""

    OFF = "off"
    FRAME = "frame"
    OVERALL = "overall"


FRAME_SCALE_PERCENTILE = 99.0
TRAVEL_IN_PLACE = 1.0  # a take whose body travels further than the performer is tall is shown in place
ATTACHED_TOLERANCE = 0.01  # of the performer's height: translation channels this close to OFFSET hold a bone


@dataclass
class SceneSkeleton:
    """One drawn skeleton: a recording's forward kinematics plus a constant placement offset."""

    key: str  # "X1".."XK" for sources, the method ("la", "na", ...) for templates
    label: str
    role: str  # "source" | "template"
    recording: Recording
    pose: Pose  # unplaced FK over the shared time axis
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    visible: bool = True
    label_align: str = (
        "center"  # "left" | "center" | "right" of the label point: overlaid templates' labels sit side by side
    )
    legend_label: str = ""  # longer name for the legend ("LA (Kalman)"); the label stays short above the head
    index: int | None = None  # a source's recording index (X1 = 0), the view model's focus
    bones: np.ndarray = field(default=None)  # (B, 2) the drawn bones (``body_bones``)
    shift: np.ndarray | None = None  # (L, 3) taken off every point per frame when the take is shown in place
    _unplaced: dict = field(default_factory=dict, repr=False, compare=False)  # step -> (pose, shift, its track)

    def __post_init__(self):
        if self.bones is None:
            self.bones = body_bones(self.recording, self.pose)

    @property
    def is_template(self) -> bool:
        return self.role == "template"

    @property
    def body(self) -> np.ndarray:
        """Indices of the drawn points: those a drawn bone reaches (every point without bones)."""
        if not len(self.bones):
            return np.arange(self.pose.positions.shape[1])
        return np.unique(self.bones)

    def shift_at(self, position: float) -> np.ndarray:
        if self.shift is None:
            return np.zeros(3)
        before, after, fraction = split_position(position, self.shift.shape[0])
        return (1.0 - fraction) * self.shift[before] + fraction * self.shift[after]

    def positions(self, frame: int) -> np.ndarray:
        """(P, 3) placed world positions of every joint and End Site at ``frame``."""
        frame = min(max(int(frame), 0), self.pose.positions.shape[0] - 1)
        return self.pose.positions[frame] + self.offset - self.shift_at(frame)

    def track(self, placed: bool = True, step: int = 1) -> np.ndarray:
        """(frames, drawn points, 3) the body over the take, every ``step`` frames."""
        cached = self._unplaced.get(step)
        if cached is None or cached[0] is not self.pose or cached[1] is not self.shift:  # asked for again and again
            points = self.pose.positions[::step][:, self.body]
            if self.shift is not None:
                points = points - self.shift[::step, None, :]
            cached = self._unplaced[step] = (self.pose, self.shift, points)
        return cached[2] + self.offset if placed else cached[2]

    def label_position(self) -> np.ndarray:
        """Above the head at its highest over the whole take, so the label never moves."""
        unplaced = self.track(placed=False)
        low, high = unplaced.min(axis=(0, 1)), unplaced.max(axis=(0, 1))  # a constant offset moves them alike
        centre = 0.5 * (low + high) + self.offset
        top = high[1] + self.offset[1]
        return np.array([centre[0], top + 0.08 * max(high[1] - low[1], 1e-6), centre[2]])


def body_bones(recording: Recording, pose: Pose) -> np.ndarray:
    """(B, 2) the bones of ``pose`` that are bones: not those to a joint whose translation
    channels take it away from its OFFSET (by more than ATTACHED_TOLERANCE of the body's size)."""
    bones = pose.bones
    skeleton = recording.skeleton
    size = max(float(np.ptp(pose.positions[..., 1])), 1e-6)
    loose = set()
    for j, (joint, columns) in enumerate(zip(skeleton.joints, skeleton.joint_channel_slices())):
        moves = [k for k, c in enumerate(joint.channels) if c[0] == "D"]
        if joint.parent >= 0 and moves:
            values = recording.motion[:, [columns.start + k for k in moves]]
            offset = np.asarray(joint.offset)[["xyz".index(joint.channels[k][1]) for k in moves]]
            if np.abs(values - offset).max() > ATTACHED_TOLERANCE * size:
                loose.add(j)
    return np.array([b for b in bones if b[1] not in loose], dtype=np.int64).reshape(-1, 2)


def in_place_shift(skeleton: SceneSkeleton) -> np.ndarray:
    """(L, 3) the horizontal way the body's first point (the hips) travels from where it starts."""
    hips = skeleton.pose.positions[:, skeleton.body[0]]
    shift = hips - hips[0]
    shift[:, 1] = 0.0
    return shift


class ReviewScene:
    """Sources X1..XK behind, templates in front; placement, visibility and deviation colouring."""

    def __init__(
        self,
        sources: list[Recording],
        templates: dict[str, Recording],
        *,
        arrangement: Arrangement = Arrangement.AUTO,
        gap_ratio: float = 0.15,
        row_gap_ratio: float = 0.6,
        overlay_templates: bool = False,
        profile: bool = False,
        errors: dict[str, np.ndarray] | None = None,
    ):
        layout.resolve_arrangement(arrangement, len(sources))
        if not sources and not templates:
            raise ValueError("a scene needs at least one skeleton")
        lengths = {r.frames for r in sources} | {r.frames for r in templates.values()}
        if len(lengths) != 1:
            raise ValueError(f"all skeletons must share one time axis, got lengths {sorted(lengths)}")
        self.frames = lengths.pop()
        first = sources[0] if sources else next(iter(templates.values()))
        self.frame_time = first.frame_time
        self.arrangement = Arrangement(arrangement)
        self.overlay_templates = overlay_templates  # LA and NA on one spot, to see where they part
        self.profile = profile  # rows along the performers' facing, for a camera at their side
        self.gap_ratio = gap_ratio
        self.row_gap_ratio = row_gap_ratio  # templates stand well in front so they do not hide sources
        recordings = list(sources) + list(templates.values())
        batches = _batched_tracks(recordings)  # the local rotations, for the poses and for slow motion
        poses = {i: pose for members, tracks in batches for i, pose in zip(members, tracks.poses())}
        self.skeletons: list[SceneSkeleton] = [
            SceneSkeleton(
                key=recording_label(i), label=recording_label(i), role="source", recording=r, pose=poses[i], index=i
            )
            for i, r in enumerate(sources)
        ]
        for k, (method, recording) in enumerate(templates.items(), start=len(self.skeletons)):
            self.skeletons.append(
                SceneSkeleton(
                    key=method,
                    label=short_label(method),
                    legend_label=method_label(method),
                    role="template",
                    recording=recording,
                    pose=poses[k],
                )
            )
        self.facing = estimate_facing([s.pose for s in self.skeletons])
        self.across = np.cross(UP, self.facing)  # performer's left = the front camera's right
        self.travel = max(float(np.linalg.norm(in_place_shift(s), axis=1).max()) for s in self.skeletons)
        self.in_place = self.travel > TRAVEL_IN_PLACE * self._height()
        if self.in_place:
            for skeleton in self.skeletons:
                skeleton.shift = in_place_shift(skeleton)
        self.errors = {
            m: np.asarray(e, dtype=np.float64) for m, e in (errors or {}).items()
        }  # method -> (L, J) geodesic °
        for method, values in self.errors.items():
            if values.shape != (self.frames, self.skeleton(method).pose.joint_count):
                raise ValueError(f"the 3D errors of {method} are {values.shape}, the scene has {self.frames} frames")
        self._deviation_cache: dict[str, np.ndarray] = {}
        self._tracks = [([self.skeletons[i] for i in members], tracks) for members, tracks in batches]
        self.place()

    @classmethod
    def from_result(cls, result: GroupResult, methods=None, **options) -> ReviewScene:
        """The result's sources and templates (``methods``: which of ``available_templates``
        stand in the scene; by default the methods it was averaged with), with their 3D errors."""
        wanted = result.methods if methods is None else methods
        methods = [m for m in available_templates(result) if m in wanted]
        return cls(
            list(result.sources),
            {m: result.template(m) for m in methods},
            errors=template_errors(result, methods),
            **options,
        )

    def _height(self) -> float:
        return max(float(np.ptp(s.track(placed=False)[..., 1])) for s in self.skeletons)

    # ----- contents -------------------------------------------------------------------------
    @property
    def sources(self) -> list[SceneSkeleton]:
        return [s for s in self.skeletons if s.role == "source"]

    @property
    def templates(self) -> list[SceneSkeleton]:
        return [s for s in self.skeletons if s.role == "template"]

    def skeleton(self, key: str) -> SceneSkeleton:
        for s in self.skeletons:
            if s.key == key:
                return s
        raise KeyError(f"no skeleton {key!r} in the scene")

    def set_visible(self, key: str, visible: bool) -> None:
        """Show or hide one skeleton (call ``place`` after a template's: hidden ones take no room)."""
        self.skeleton(key).visible = bool(visible)

    def replace_template(self, method: str, recording: Recording, errors: np.ndarray | None = None) -> None:
        """New template motion (LCAC edit or undo) and its 3D errors; the skeleton keeps its
        place so nothing jumps."""
        skeleton = self.skeleton(method)
        if recording.frames != self.frames:
            raise ValueError(f"template has {recording.frames} frames, the scene {self.frames}")
        if errors is not None:
            self.errors[method] = np.asarray(errors, dtype=np.float64)
        else:
            self.errors.pop(method, None)  # not measured again: the colours go back to angles, not stale ones
        self._deviation_cache.clear()
        skeleton.recording = recording
        skeleton.pose = _pose(recording)
        if skeleton.shift is not None:
            skeleton.shift = in_place_shift(skeleton)
        self._deviation_cache.pop(method, None)
        self._tracks = None

    # ----- between frames -----------------------------------------------------------------------
    def prepare_interpolation(self) -> None:
        """The local rotations of every skeleton, one batch per skeleton layout, again after a
        template changed (a worker may pay this)."""
        if self._tracks is None:
            batches = _batched_tracks([s.recording for s in self.skeletons])
            self._tracks = [([self.skeletons[i] for i in members], tracks) for members, tracks in batches]

    def positions_at(self, position: float, keys=None) -> dict[str, np.ndarray]:
        """Placed (P, 3) points of the skeletons ``keys`` (all: None) at a fractional frame
        ``position``, each joint slerped between the two frames around it."""
        if self._tracks is None:
            self.prepare_interpolation()
        wanted = None if keys is None else set(keys)
        out = {}
        for members, tracks in self._tracks:
            if wanted is not None and not any(m.key in wanted for m in members):
                continue
            points = tracks.positions(position)
            for m, p in zip(members, points):
                if wanted is None or m.key in wanted:
                    out[m.key] = p + m.offset - m.shift_at(position)
        return out

    # ----- placement ------------------------------------------------------------------------
    @property
    def placement_axes(self) -> tuple[np.ndarray, np.ndarray]:
        """(row, toward) of the floor: across the picture and toward the camera (``scene_layout``)."""
        return layout.placement_axes(self.facing, self.profile)

    @property
    def placed_arrangement(self) -> Arrangement:
        """The arrangement in use (AUTO resolved for the number of sources)."""
        return layout.resolve_arrangement(self.arrangement, len(self.sources))

    def footprint(self, skeleton: SceneSkeleton, placed: bool = True) -> Footprint:
        return layout.footprint(skeleton.track(placed), *self.placement_axes)

    def _typical_size(self) -> float:
        sizes = [max(self.footprint(s, False).width, self.footprint(s, False).depth) for s in self.skeletons]
        return max(max(sizes), 1e-6)

    def set_layout(
        self,
        *,
        arrangement: Arrangement | None = None,
        overlay_templates: bool | None = None,
        shown=None,
        profile: bool | None = None,
    ) -> None:
        """Change the arrangement, the overlay of the templates, which templates are ``shown``
        (hidden ones take no room) or the profile placement, and re-place everything."""
        if arrangement is not None:
            layout.resolve_arrangement(arrangement, len(self.sources))
            self.arrangement = Arrangement(arrangement)
        if overlay_templates is not None:
            self.overlay_templates = bool(overlay_templates)
        if profile is not None:
            self.profile = bool(profile)
        if shown is not None:
            for template in self.templates:
                template.visible = template.key in shown
        self.place()

    def place(self) -> None:
        """Offsets for every skeleton: the shown templates centred in front, every source behind.

        Hidden templates take no room (one template alone stands in the middle); hidden sources
        keep theirs, so hiding one never moves the others.
        """
        gap = self.gap_ratio * self._typical_size()
        row_gap = max(gap, self.row_gap_ratio * self._typical_size())
        raw = {s.key: self.footprint(s, placed=False) for s in self.skeletons}
        front = [t for t in self.templates if t.visible] or self.templates
        for s in self.templates:
            s.label_align = "center"
        overlaid = self.overlay_templates and len(front) > 1
        targets, front_width, front_depth = layout.place_front(front, raw, gap, overlaid) if front else ({}, 0.0, 0.0)
        if overlaid and len(front) == 2:
            front[0].label_align, front[1].label_align = "right", "left"
        for s in self.templates:
            targets.setdefault(s.key, (0.0, -front_depth / 2))  # hidden: parked in the middle
        back, arrangement = self.sources, self.placed_arrangement
        if back and (arrangement is Arrangement.ARC and front):
            targets.update(layout.place_arc(back, raw, gap, row_gap, front_width, front_depth))
        elif back:
            place = layout.place_grid if arrangement is Arrangement.GRID else layout.place_row
            targets.update(place(back, raw, gap, -front_depth - row_gap))
        lowest = min(float(s.track(placed=False)[..., 1].min()) for s in self.skeletons)
        row, toward = self.placement_axes
        for s in self.skeletons:
            centre = raw[s.key].centre
            da, df = targets[s.key][0] - centre[0], targets[s.key][1] - centre[1]
            s.offset = da * row + df * toward - lowest * UP  # feet on the floor at y = 0

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World (min, max) corners of every skeleton's body over all frames, hidden ones included."""
        points = np.concatenate([s.track().reshape(-1, 3) for s in self.skeletons])
        return points.min(axis=0), points.max(axis=0)

    # ----- deviation ------------------------------------------------------------------------
    @property
    def deviation_in_3d(self) -> bool:
        """The deviation colours are the 3D measures (every template has them), not angles."""
        return bool(self.templates) and all(t.key in self.errors for t in self.templates)

    def joint_deviation_curves(self, method: str) -> np.ndarray:
        """(L, P) deviation of the template's joints from the K recordings per frame, degrees: the
        geodesic error of docs/method.md §13 by the method's natural measure where the result measured it
        (``errors``), else the mean over its rotation channels and the sources of the docs/method.md §8
        circular difference; NaN for End Sites, which are no joints.
        """
        if method in self._deviation_cache:
            return self._deviation_cache[method]
        template = self.skeleton(method)
        if self.deviation_in_3d:
            out = np.full((self.frames, template.pose.positions.shape[1]), np.nan)
            out[:, : template.pose.joint_count] = self.errors[method]
            self._deviation_cache[method] = out
            return out
        skeleton = template.recording.skeleton
        sources = np.stack([s.recording.motion for s in self.sources]) if self.sources else None
        out = np.full((self.frames, template.pose.positions.shape[1]), np.nan)
        if sources is not None:
            for j, (joint, cols) in enumerate(zip(skeleton.joints, skeleton.joint_channel_slices())):
                rotation = [cols.start + k for k, c in enumerate(joint.channels) if c in ROTATION_SUFFIXES]
                if rotation:
                    diff = angular_difference(template.recording.motion[None, :, rotation], sources[:, :, rotation])
                    out[:, j] = diff.mean(axis=(0, 2))
        self._deviation_cache[method] = out
        return out

    def joint_deviation(self, method: str, frame: int | None = None) -> np.ndarray:
        """(P,) deviation at ``frame``, or over all frames when ``frame`` is None."""
        curves = self.joint_deviation_curves(method)
        if frame is None:
            return curves.mean(axis=0)
        return curves[min(max(int(frame), 0), self.frames - 1)]

    def deviation_range(self, mode: ColourMode) -> tuple[float, float]:
        """One colour scale for the templates shown and every frame, so colours compare across them.

        Per frame the top is the 99th percentile of all joints × frames: one glitching frame
        saturates (still the brightest) instead of turning every other frame dark.
        """
        if mode not in (ColourMode.FRAME, ColourMode.OVERALL):
            raise ValueError(f"deviation mode must be 'frame' or 'overall', got {mode!r}")
        per_frame = mode == ColourMode.FRAME
        shown = [t for t in self.templates if t.visible] or self.templates
        values = [self.joint_deviation_curves(t.key) if per_frame else self.joint_deviation(t.key) for t in shown]
        finite = np.concatenate([v.ravel() for v in values]) if values else np.array([])
        finite = finite[np.isfinite(finite)]
        if not finite.size:
            return 0.0, 1e-6
        top = float(np.percentile(finite, FRAME_SCALE_PERCENTILE)) if per_frame else float(finite.max())
        return 0.0, max(top, 1e-6)


def compose_scene(
    sources, templates, *, arrangement: Arrangement, overlay_templates: bool, shown, profile: bool = False, errors=None
) -> ReviewScene:
    """A group's scene placed for the templates ``shown``, ready to play between frames (safe on a
    worker thread: it reads only the recordings and arrays it is given)."""
    scene = ReviewScene(
        list(sources),
        dict(templates),
        arrangement=arrangement,
        overlay_templates=overlay_templates,
        profile=profile,
        errors=errors,
    )
    scene.set_layout(shown=shown)
    scene.prepare_interpolation()
    return scene


def available_templates(result: GroupResult) -> tuple[str, ...]:
    """The templates a result can show: its methods, and the rotation-space templates it computed
    beside LA and NA for the 3D flag rule (docs/method.md §13) though they were not asked for."""
    have = set(result.methods) | set(getattr(result, "rotation_motion", None) or {})
    return tuple(m for m in method_keys() if m in have)


def template_errors(result: GroupResult, methods) -> dict[str, np.ndarray]:
    """Method -> (L, J) per-frame geodesic error of its template's joints (degrees, docs/method.md §13), by
    the method's natural measure (plain for LA and LA-rot, aligned for NA and NA-rot), where the
    result measured it. A joint's own rotation error lights that joint, where its position error
    would light the joints below it."""
    measured = getattr(result, "pose_errors", None) or {}
    return {m: measured[m].natural(m).geodesic_per_frame for m in methods if m in measured}


def _batched_tracks(recordings: list[Recording]) -> list[tuple[list[int], PoseTracks]]:
    """The recordings' joint rotations, one ``PoseTracks`` per skeleton layout: (indices, tracks)."""
    batches: dict[tuple, list[int]] = {}
    for i, recording in enumerate(recordings):
        layout_key = tuple((j.name, j.parent, j.channels, len(j.end_sites)) for j in recording.skeleton.joints)
        batches.setdefault(layout_key, []).append(i)
    return [(members, PoseTracks([recordings[i] for i in members])) for members in batches.values()]


def _pose(recording: Recording) -> Pose:
    return forward_kinematics(recording.skeleton, recording.motion)

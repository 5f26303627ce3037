"""What the 3D review shows, without drawing it: skeletons, their places and deviations.

The K source recordings stand in a row (or an arc) behind, the LA and NA templates in front,
every skeleton moved by a constant offset so that no two footprints overlap over the whole
time axis. Per-joint deviation of a template from the sources (SPEC §8 circular difference,
mean over the joint's rotation channels and the K recordings) tells the expert where to look.

Qt- and VTK-free: the renderer (``mocap_studio.render``, which also picks the colours from its
palette) and the widget read this model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.angles import angular_difference
from ..core.flagging import recording_label
from ..core.kinematics import Pose, forward_kinematics
from ..core.recording import Recording
from ..core.results import METHOD_LABELS, METHODS, GroupResult
from ..core.skeleton import ROTATION_SUFFIXES

UP = np.array([0.0, 1.0, 0.0])  # BVH convention: Y up
ARRANGEMENTS = ("row", "arc")
DEVIATION_MODES = ("off", "frame", "overall")
FRAME_SCALE_PERCENTILE = 99.0


@dataclass
class SceneSkeleton:
    """One drawn skeleton: a recording's forward kinematics plus a constant placement offset."""

    key: str  # "X1".."XK" for sources, the method ("la", "na") for templates
    label: str
    role: str  # "source" | "template"
    recording: Recording
    pose: Pose  # unplaced FK over the shared time axis
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    visible: bool = True
    label_align: str = "center"  # "left" | "center" | "right" of the label point: overlaid templates' labels sit side by side
    legend_label: str = ""  # longer name for the legend ("LA (Kalman)"); the label stays short above the head

    @property
    def is_template(self) -> bool:
        return self.role == "template"

    def positions(self, frame: int) -> np.ndarray:
        """(P, 3) placed world positions of every joint and End Site at ``frame``."""
        frame = min(max(int(frame), 0), self.pose.positions.shape[0] - 1)
        return self.pose.positions[frame] + self.offset

    def label_position(self) -> np.ndarray:
        """Above the head at its highest over the whole take, so the label never moves."""
        placed = self.pose.positions + self.offset
        centre = 0.5 * (placed.min(axis=(0, 1)) + placed.max(axis=(0, 1)))
        top = placed[..., 1].max()
        height = top - placed[..., 1].min()
        return np.array([centre[0], top + 0.08 * max(height, 1e-6), centre[2]])


@dataclass(frozen=True)
class Footprint:
    """Floor rectangle a skeleton sweeps over all frames, in the scene's (across, forward) axes."""

    across: tuple[float, float]
    forward: tuple[float, float]

    @property
    def width(self) -> float:
        return self.across[1] - self.across[0]

    @property
    def depth(self) -> float:
        return self.forward[1] - self.forward[0]

    @property
    def centre(self) -> np.ndarray:
        return np.array([sum(self.across) / 2, sum(self.forward) / 2])

    @property
    def radius(self) -> float:
        return 0.5 * math.hypot(self.width, self.depth)


def estimate_facing(poses: list[Pose]) -> np.ndarray:
    """Horizontal unit vector the performers face, from the left-minus-right hip vector.

    Uses the root's children named left/right (the suit's LeftThigh/RightThigh, or LeftUpLeg…);
    falls back to +Z when the skeleton has no such pair.
    """
    lateral = np.zeros(3)
    for pose in poses:
        roots = [i for i in range(pose.joint_count) if pose.parents[i] == 0]
        left = [i for i in roots if "left" in pose.names[i].lower()]
        right = [i for i in roots if "right" in pose.names[i].lower()]
        if left and right:
            lateral += (pose.positions[:, left[0]] - pose.positions[:, right[0]]).mean(axis=0)
    lateral[1] = 0.0
    if np.linalg.norm(lateral) < 1e-9:
        return np.array([0.0, 0.0, 1.0])
    lateral /= np.linalg.norm(lateral)
    return np.cross(lateral, UP)  # right-handed, Y up: left × up = forward


class ReviewScene:
    """Sources X1..XK behind, templates in front; placement, visibility and deviation colouring."""

    def __init__(
        self,
        sources: list[Recording],
        templates: dict[str, Recording],
        *,
        arrangement: str = "row",
        gap_ratio: float = 0.15,
        row_gap_ratio: float = 0.6,
        overlay_templates: bool = False,
    ):
        if arrangement not in ARRANGEMENTS:
            raise ValueError(f"arrangement must be one of {ARRANGEMENTS}, got {arrangement!r}")
        if not sources and not templates:
            raise ValueError("a scene needs at least one skeleton")
        lengths = {r.frames for r in sources} | {r.frames for r in templates.values()}
        if len(lengths) != 1:
            raise ValueError(f"all skeletons must share one time axis, got lengths {sorted(lengths)}")
        self.frames = lengths.pop()
        first = sources[0] if sources else next(iter(templates.values()))
        self.frame_time = first.frame_time
        self.arrangement = arrangement
        self.overlay_templates = overlay_templates  # LA and NA on one spot, to see where they part
        self.gap_ratio = gap_ratio
        self.row_gap_ratio = row_gap_ratio  # templates stand well in front so they do not hide sources
        self.skeletons: list[SceneSkeleton] = [
            SceneSkeleton(key=recording_label(i), label=recording_label(i), role="source", recording=r, pose=_pose(r))
            for i, r in enumerate(sources)
        ]
        for method, recording in templates.items():
            self.skeletons.append(
                SceneSkeleton(
                    key=method,
                    label=method.upper(),
                    legend_label=METHOD_LABELS.get(method, method.upper()),
                    role="template",
                    recording=recording,
                    pose=_pose(recording),
                )
            )
        self.facing = estimate_facing([s.pose for s in self.skeletons])
        self.across = np.cross(UP, self.facing)  # performer's left = the front camera's right
        self._deviation_cache: dict[str, np.ndarray] = {}
        self.place()

    @classmethod
    def from_result(cls, result: GroupResult, methods=METHODS, **options) -> "ReviewScene":
        templates = {m: result.template(m) for m in methods if m in result.methods}
        return cls(list(result.sources), templates, **options)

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

    def replace_template(self, method: str, recording: Recording) -> None:
        """New template motion (LCAC edit or undo); the skeleton keeps its place so nothing jumps."""
        skeleton = self.skeleton(method)
        if recording.frames != self.frames:
            raise ValueError(f"template has {recording.frames} frames, the scene {self.frames}")
        skeleton.recording = recording
        skeleton.pose = _pose(recording)
        self._deviation_cache.pop(method, None)

    # ----- placement ------------------------------------------------------------------------
    def footprint(self, skeleton: SceneSkeleton, placed: bool = True) -> Footprint:
        points = skeleton.pose.positions.reshape(-1, 3)
        if placed:
            points = points + skeleton.offset
        a, f = points @ self.across, points @ self.facing
        return Footprint((float(a.min()), float(a.max())), (float(f.min()), float(f.max())))

    def _typical_size(self) -> float:
        sizes = [max(self.footprint(s, False).width, self.footprint(s, False).depth) for s in self.skeletons]
        return max(max(sizes), 1e-6)

    def set_layout(self, *, arrangement: str | None = None, overlay_templates: bool | None = None, shown=None) -> None:
        """Change the arrangement, the overlay of the templates or which templates are ``shown``
        (hidden ones take no room), and re-place everything."""
        if arrangement is not None:
            if arrangement not in ARRANGEMENTS:
                raise ValueError(f"arrangement must be one of {ARRANGEMENTS}, got {arrangement!r}")
            self.arrangement = arrangement
        if overlay_templates is not None:
            self.overlay_templates = bool(overlay_templates)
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
        targets: dict[str, tuple[float, float]] = {}  # key -> (across centre, forward centre)
        front = [t for t in self.templates if t.visible] or self.templates
        for s in self.templates:
            s.label_align = "center"
        overlaid = self.overlay_templates and len(front) > 1
        if overlaid:
            # one offset for all: the templates share the recordings' frame, so where they part is real
            union = [min(raw[s.key].across[0] for s in front), max(raw[s.key].across[1] for s in front)]
            depth = [min(raw[s.key].forward[0] for s in front), max(raw[s.key].forward[1] for s in front)]
            front_width, front_depth = union[1] - union[0], depth[1] - depth[0]
            shift = (-(union[0] + union[1]) / 2, -front_depth / 2 - (depth[0] + depth[1]) / 2)
            for i, s in enumerate(front):
                centre = raw[s.key].centre
                targets[s.key] = (centre[0] + shift[0], centre[1] + shift[1])
            if len(front) == 2:
                front[0].label_align, front[1].label_align = "right", "left"
        else:
            # side by side, centred on the origin, their front edge at forward 0
            front_width = sum(raw[s.key].width for s in front) + gap * max(len(front) - 1, 0)
            front_depth = max((raw[s.key].depth for s in front), default=0.0)
            cursor = -front_width / 2
            for s in front:
                fp = raw[s.key]
                targets[s.key] = (cursor + fp.width / 2, -fp.depth / 2)
                cursor += fp.width + gap
        for s in self.templates:
            targets.setdefault(s.key, (0.0, -front_depth / 2))  # hidden: parked in the middle
        back = self.sources
        if back:
            if self.arrangement == "row" or not front:
                self._place_row(back, raw, gap, -front_depth - row_gap, targets)
            else:
                self._place_arc(back, raw, gap, row_gap, front_width, front_depth, targets)
        lowest = min(s.pose.positions[..., 1].min() for s in self.skeletons)
        for s in self.skeletons:
            centre = raw[s.key].centre
            da = targets[s.key][0] - centre[0]
            df = targets[s.key][1] - centre[1]
            s.offset = da * self.across + df * self.facing - lowest * UP  # feet on the floor at y = 0

    def _place_row(self, back, raw, gap, front_edge, targets) -> None:
        width = sum(raw[s.key].width for s in back) + gap * (len(back) - 1)
        depth = max(raw[s.key].depth for s in back)
        cursor = -width / 2
        for s in back:
            fp = raw[s.key]
            targets[s.key] = (cursor + fp.width / 2, front_edge - depth / 2)
            cursor += fp.width + gap

    def _place_arc(self, back, raw, gap, row_gap, front_width, front_depth, targets) -> None:
        """An audience around the templates: centres on a circle about the front row's centre."""
        radii = [raw[s.key].radius for s in back]
        centre_forward = -front_depth / 2
        clearance = math.hypot(front_width / 2, front_depth / 2) + max(radii) + row_gap
        max_span = math.radians(150.0)

        def span(radius: float) -> list[float]:
            steps = []
            for a, b in zip(radii, radii[1:]):
                chord = min((a + b + gap) / (2 * radius), 1.0)
                steps.append(2 * math.asin(chord))
            return steps

        radius = clearance
        while sum(span(radius)) > max_span or any(x >= math.pi * 0.999 for x in span(radius)):
            radius *= 1.08
        steps = span(radius)
        angles = np.concatenate([[0.0], np.cumsum(steps)]) - sum(steps) / 2
        for s, angle in zip(back, angles):
            targets[s.key] = (radius * math.sin(angle), centre_forward - radius * math.cos(angle))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World (min, max) corners over all skeletons and frames, hidden ones included."""
        points = np.concatenate([(s.pose.positions + s.offset).reshape(-1, 3) for s in self.skeletons])
        return points.min(axis=0), points.max(axis=0)

    # ----- deviation ------------------------------------------------------------------------
    def joint_deviation_curves(self, method: str) -> np.ndarray:
        """(L, P) mean angular deviation of the template's joints from the K sources per frame.

        For a joint: mean over its rotation channels and the sources of the SPEC §8 circular
        difference; NaN for End Sites, which have no channels.
        """
        if method in self._deviation_cache:
            return self._deviation_cache[method]
        template = self.skeleton(method)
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

    def deviation_range(self, mode: str) -> tuple[float, float]:
        """One colour scale for both templates and every frame, so colours compare across them.

        Per frame the top is the 99th percentile of all joints × frames: one glitching frame
        saturates (still the brightest) instead of turning every other frame dark.
        """
        if mode not in ("frame", "overall"):
            raise ValueError(f"deviation mode must be 'frame' or 'overall', got {mode!r}")
        values = [
            self.joint_deviation_curves(t.key) if mode == "frame" else self.joint_deviation(t.key)
            for t in self.templates
        ]
        finite = np.concatenate([v.ravel() for v in values]) if values else np.array([])
        finite = finite[np.isfinite(finite)]
        if not finite.size:
            return 0.0, 1e-6
        top = float(np.percentile(finite, FRAME_SCALE_PERCENTILE)) if mode == "frame" else float(finite.max())
        return 0.0, max(top, 1e-6)


def compose_scene(sources, templates, *, arrangement: str, overlay_templates: bool, shown) -> ReviewScene:
    """A group's scene placed for the templates ``shown`` (safe on a worker thread: it reads only
    the recordings it is given)."""
    scene = ReviewScene(list(sources), dict(templates), arrangement=arrangement, overlay_templates=overlay_templates)
    scene.set_layout(shown=shown)
    return scene

def _pose(recording: Recording) -> Pose:
    return forward_kinematics(recording.skeleton, recording.motion)

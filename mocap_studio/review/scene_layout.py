"""Where the skeletons of a review scene stand: the templates in front, the sources behind them.

Everything is placed on the floor in two axes: ``row`` (across the picture) and ``toward`` (to
the camera). Facing the performers, ``toward`` is the way they face and ``row`` their left; for
a side camera (``profile``) the axes turn a quarter so that the rows run along the way they face
and every skeleton is seen in profile, side by side, instead of one behind the other. Each
skeleton is moved by a constant offset so that no two footprints (the floor rectangle it sweeps
over the whole take) overlap. Sources stand in a row, an arc around the templates, or a grid of
rows (what ``auto`` picks from GRID_FROM sources on, where a row would make every skeleton tiny).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from .evented import choose

UP = np.array([0.0, 1.0, 0.0])  # BVH convention: Y up


class Arrangement(StrEnum):
    """How the sources stand behind the templates; AUTO is a grid from GRID_FROM sources on, else a row."""

    AUTO = "auto"
    ROW = "row"
    ARC = "arc"
    GRID = "grid"


GRID_FROM = 20  # sources from which "auto" stands them in a grid
GRID_ASPECT = 2.0  # columns / rows of a grid: wider than deep, as a front camera sees it from above


def resolve_arrangement(arrangement: Arrangement, sources: int) -> Arrangement:
    arrangement = choose(Arrangement, arrangement, "arrangement")
    if arrangement is Arrangement.AUTO:
        return Arrangement.GRID if sources >= GRID_FROM else Arrangement.ROW
    return arrangement


@dataclass(frozen=True)
class Footprint:
    """Floor rectangle a skeleton sweeps over all frames, in the placement's (row, toward) axes."""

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


def footprint(points: np.ndarray, row: np.ndarray, toward: np.ndarray) -> Footprint:
    points = points.reshape(-1, 3)
    a, f = points @ row, points @ toward
    return Footprint((float(a.min()), float(a.max())), (float(f.min()), float(f.max())))


def _side(name: str) -> str | None:
    name = name.lower()
    if "left" in name or name.endswith(("_l", ".l")) or name.startswith("l_"):
        return "left"
    if "right" in name or name.endswith(("_r", ".r")) or name.startswith("r_"):
        return "right"
    return None


def hip_pair(names, parents) -> tuple[int, int] | None:
    """(left, right) children of the joint nearest the root that has a left and a right child
    (the suit's LeftThigh/RightThigh under Hips, Bandai's UpperLeg_L/_R under Hips under a
    reference root), or None."""
    for joint in range(len(names)):
        children = [i for i in range(len(names)) if parents[i] == joint]
        left = [i for i in children if _side(names[i]) == "left"]
        right = [i for i in children if _side(names[i]) == "right"]
        if left and right:
            return left[0], right[0]
    return None


def estimate_facing(poses) -> np.ndarray:
    """Horizontal unit vector the performers face, from the left-minus-right hip vector; +Z when
    the skeleton has no such pair."""
    lateral = np.zeros(3)
    for pose in poses:
        pair = hip_pair(pose.names[: pose.joint_count], pose.parents)
        if pair is not None:
            lateral += (pose.positions[:, pair[0]] - pose.positions[:, pair[1]]).mean(axis=0)
    lateral[1] = 0.0
    if np.linalg.norm(lateral) < 1e-9:
        return np.array([0.0, 0.0, 1.0])
    lateral /= np.linalg.norm(lateral)
    return np.cross(lateral, UP)  # right-handed, Y up: left × up = forward


def placement_axes(facing: np.ndarray, profile: bool) -> tuple[np.ndarray, np.ndarray]:
    """(row, toward): facing the performers, or (``profile``) from their left."""
    toward = np.cross(UP, facing) if profile else facing
    return np.cross(UP, toward), toward


def place_front(front: list, raw: dict, gap: float, overlaid: bool) -> tuple[dict, float, float]:
    """Targets (row centre, toward centre) of the shown templates, and the front row's width and
    depth: side by side centred on the origin with their front edge at 0, or all on one spot (they
    share the recordings' frame, so where they part is real)."""
    targets = {}
    if overlaid:
        union = [min(raw[s.key].across[0] for s in front), max(raw[s.key].across[1] for s in front)]
        depth = [min(raw[s.key].forward[0] for s in front), max(raw[s.key].forward[1] for s in front)]
        width, front_depth = union[1] - union[0], depth[1] - depth[0]
        shift = (-(union[0] + union[1]) / 2, -front_depth / 2 - (depth[0] + depth[1]) / 2)
        for s in front:
            centre = raw[s.key].centre
            targets[s.key] = (centre[0] + shift[0], centre[1] + shift[1])
        return targets, width, front_depth
    width = sum(raw[s.key].width for s in front) + gap * max(len(front) - 1, 0)
    front_depth = max((raw[s.key].depth for s in front), default=0.0)
    cursor = -width / 2
    for s in front:
        fp = raw[s.key]
        targets[s.key] = (cursor + fp.width / 2, -fp.depth / 2)
        cursor += fp.width + gap
    return targets, width, front_depth


def place_row(back: list, raw: dict, gap: float, front_edge: float) -> dict:
    width = sum(raw[s.key].width for s in back) + gap * (len(back) - 1)
    depth = max(raw[s.key].depth for s in back)
    targets, cursor = {}, -width / 2
    for s in back:
        fp = raw[s.key]
        targets[s.key] = (cursor + fp.width / 2, front_edge - depth / 2)
        cursor += fp.width + gap
    return targets


def place_grid(back: list, raw: dict, gap: float, front_edge: float) -> dict:
    """Rows of equal cells behind the front edge, X1 at the front left, filled row by row; every
    other row shifted by half a cell, so that a camera from the front and above sees the
    skeletons of a row between those of the row before it."""
    columns = max(1, math.ceil(math.sqrt(len(back) * GRID_ASPECT)))
    cell_width = max(raw[s.key].width for s in back) + gap
    cell_depth = max(raw[s.key].depth for s in back) + gap
    targets = {}
    for i, s in enumerate(back):
        row, column = divmod(i, columns)
        in_row = min(columns, len(back) - row * columns)
        stagger = 0.25 * cell_width if row % 2 else -0.25 * cell_width
        targets[s.key] = (
            (column - (in_row - 1) / 2) * cell_width + stagger,
            front_edge - (row + 0.5) * cell_depth + gap / 2,
        )
    return targets


def place_arc(back: list, raw: dict, gap: float, row_gap: float, front_width: float, front_depth: float) -> dict:
    """An audience around the templates: centres on a circle about the front row's centre."""
    radii = [raw[s.key].radius for s in back]
    centre_forward = -front_depth / 2
    clearance = math.hypot(front_width / 2, front_depth / 2) + max(radii) + row_gap
    max_span = math.radians(150.0)

    def span(radius: float) -> list[float]:
        return [2 * math.asin(min((a + b + gap) / (2 * radius), 1.0)) for a, b in zip(radii, radii[1:])]

    radius = clearance
    while sum(span(radius)) > max_span or any(x >= math.pi * 0.999 for x in span(radius)):
        radius *= 1.08
    steps = span(radius)
    angles = np.concatenate([[0.0], np.cumsum(steps)]) - sum(steps) / 2
    return {
        s.key: (radius * math.sin(angle), centre_forward - radius * math.cos(angle)) for s, angle in zip(back, angles)
    }

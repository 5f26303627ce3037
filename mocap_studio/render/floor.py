"""The floor of the review scene: a plane with a grid on the scene's own placement axes (along the
rows and toward the camera), at a round spacing that gives about fourteen lines."""

from __future__ import annotations

import math

import numpy as np
import pyvista as pv

from ..review.scene import UP, ReviewScene
from .palette import FLOOR_COLOR, GRID_COLOR

GRID_LINES = 14


def nice_spacing(raw: float) -> float:
    """1, 2 or 5 times a power of ten, at least ``raw``."""
    raw = max(raw, 1e-9)
    power = 10 ** math.floor(math.log10(raw))
    for factor in (1, 2, 5, 10):
        if factor * power >= raw:
            return factor * power
    return 10 * power


def _floor_to(value: float, step: float) -> float:
    return math.floor(value / step) * step


def _ceil_to(value: float, step: float) -> float:
    return math.ceil(value / step) * step


def floor_meshes(scene: ReviewScene, size: float) -> tuple[pv.PolyData, pv.PolyData, float]:
    """(plane, grid lines, grid spacing) under every skeleton's footprint, with a margin."""
    prints = [scene.footprint(s) for s in scene.skeletons]
    a0, a1 = min(p.across[0] for p in prints), max(p.across[1] for p in prints)
    f0, f1 = min(p.forward[0] for p in prints), max(p.forward[1] for p in prints)
    spacing = nice_spacing(max(a1 - a0, f1 - f0) / GRID_LINES)
    margin = 1.5 * spacing
    a0, a1 = _floor_to(a0 - margin, spacing), _ceil_to(a1 + margin, spacing)
    f0, f1 = _floor_to(f0 - margin, spacing), _ceil_to(f1 + margin, spacing)

    row, toward = scene.placement_axes

    def world(a, f, lift=0.0):
        return a * row + f * toward + lift * UP

    below = -0.003 * size  # the plane sits a hair under the grid lines so they never flicker
    corners = np.array([world(a0, f0, below), world(a1, f0, below), world(a1, f1, below), world(a0, f1, below)])
    plane = pv.PolyData(corners, np.array([4, 0, 1, 2, 3]))
    segments = [(world(a, f0), world(a, f1)) for a in np.arange(a0, a1 + spacing / 2, spacing)]
    segments += [(world(a0, f), world(a1, f)) for f in np.arange(f0, f1 + spacing / 2, spacing)]
    points = np.asarray(segments, dtype=np.float64).reshape(-1, 3)
    n = len(segments)
    lines = np.column_stack([np.full(n, 2), np.arange(0, 2 * n, 2), np.arange(1, 2 * n, 2)])
    return plane, pv.PolyData(points, lines=lines.ravel()), spacing


def add_floor(plotter, scene: ReviewScene, size: float) -> tuple[list, float]:
    """The floor's actors on ``plotter`` (nothing renders) and the grid spacing."""
    plane, grid, spacing = floor_meshes(scene, size)
    style = dict(lighting=False, reset_camera=False, pickable=False, render=False)
    actors = [
        plotter.add_mesh(plane, color=FLOOR_COLOR, **style),
        plotter.add_mesh(grid, color=GRID_COLOR, line_width=1, **style),
    ]
    return actors, spacing


def move_floor(actors: list, scene: ReviewScene, size: float) -> float:
    """The floor of ``add_floor`` under the scene's new places, in the same actors (a new group,
    another arrangement: nothing is added to the renderers)."""
    plane, grid, spacing = floor_meshes(scene, size)
    for actor, mesh in zip(actors, (plane, grid)):
        actor.mapper.dataset.copy_from(mesh)
    return spacing

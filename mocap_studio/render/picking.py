"""Which source skeleton is under the mouse: its points projected to the window, the nearest taken.

Projection is one matrix product per viewport (the camera's composite projection), so hovering
over thirty skeletons costs nothing a frame would notice; picking through VTK would render the
scene again for every mouse move.
"""

from __future__ import annotations

import numpy as np

PICK_RADIUS_PIXELS = 14.0  # how close to a joint, a bone's middle or the label the pointer must be


def _matrix(vtk_matrix) -> np.ndarray:
    return np.array([[vtk_matrix.GetElement(i, j) for j in range(4)] for i in range(4)])


def to_display(vtk_renderer, window_size: tuple[int, int], points: np.ndarray) -> np.ndarray:
    """(N, 2) display pixels (origin bottom left) where ``vtk_renderer``'s camera shows ``points``
    (N, 3); points behind the camera get NaN."""
    width, height = window_size
    x0, y0, x1, y1 = vtk_renderer.GetViewport()
    view_width, view_height = max((x1 - x0) * width, 1.0), max((y1 - y0) * height, 1.0)
    camera = vtk_renderer.GetActiveCamera()
    matrix = _matrix(camera.GetCompositeProjectionTransformMatrix(view_width / view_height, -1.0, 1.0))
    homogeneous = np.c_[np.asarray(points, dtype=np.float64).reshape(-1, 3), np.ones(len(points))] @ matrix.T
    w = homogeneous[:, 3:4]
    ndc = np.where(w > 1e-12, homogeneous[:, :2] / np.where(w > 1e-12, w, 1.0), np.nan)
    return np.c_[x0 * width + (ndc[:, 0] + 1.0) / 2.0 * view_width, y0 * height + (ndc[:, 1] + 1.0) / 2.0 * view_height]


def nearest_skeleton(vtk_renderers, window_size, candidates, x: float, y: float, radius: float = PICK_RADIUS_PIXELS):
    """The key of the candidate nearest display point (x, y) within ``radius`` pixels, or None.

    ``candidates``: (key, points (N, 3)) pairs: the joints, the bones' middles and the label
    point of each skeleton drawn.
    """
    best, best_distance = None, radius
    for vtk_renderer in vtk_renderers:
        for key, points in candidates:
            xy = to_display(vtk_renderer, window_size, points)
            distance = np.hypot(xy[:, 0] - x, xy[:, 1] - y)
            distance = distance[np.isfinite(distance)]
            if distance.size and distance.min() < best_distance:
                best, best_distance = key, float(distance.min())
    return best

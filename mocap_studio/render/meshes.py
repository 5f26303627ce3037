"""Skeleton meshes built once and rewritten in place: a new pose moves their points, nothing else.

``SkeletonMesh`` is real geometry (a tube per bone, a sphere per joint, with exact normals) for
the bold figures: templates, the compare view's two bodies. ``LineSkeletonMesh`` is one polydata
of points and lines that the GPU draws as tubes and spheres (impostors): 21 points per frame
instead of ~1,400 vertices keeps a dozen thin source skeletons cheap to rewrite and upload, which
is what a software renderer pays most for.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from ..review.scene import UP

END_SITE_SCALE = 0.7  # End Sites are tips, not joints


def _unit_ring(sides: int) -> np.ndarray:
    theta = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    return np.stack([np.cos(theta), np.sin(theta)], axis=1)


def _unit_sphere(resolution: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (centred exactly on the origin) and VTK face array of a UV sphere."""
    sphere = pv.Sphere(radius=1.0, theta_resolution=resolution, phi_resolution=resolution)
    points = np.asarray(sphere.points, dtype=np.float64)
    points -= points.mean(axis=0)
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    return points, np.asarray(sphere.faces)


def _tube_quads(bones: int, sides: int) -> np.ndarray | None:
    """Faces of the tubes: bone i has its parent ring at rows i·2s … i·2s+s−1, the child ring after it."""
    quads = []
    for i in range(bones):
        base = i * 2 * sides
        for k in range(sides):
            k2 = (k + 1) % sides
            quads.append([4, base + k, base + k2, base + sides + k2, base + sides + k])
    return np.asarray(quads, dtype=np.int64).ravel() if quads else None


class SkeletonMesh:
    """Tubes for the bones and spheres for the points of one skeleton, rewritten in place."""

    def __init__(
        self,
        bones: np.ndarray,
        point_count: int,
        *,
        bone_radius: float,
        joint_radius: float,
        end_site_from: int,
        sides: int = 10,
        sphere_resolution: int = 10,
    ):
        self.bones = np.asarray(bones, dtype=np.int64).reshape(-1, 2)
        self.point_count = int(point_count)
        self.bone_radius = float(bone_radius)
        self.joint_radius = float(joint_radius)
        self.ring = _unit_ring(sides)
        rows = max(len(self.bones), 1) * 2 * sides
        self.bones_mesh = pv.PolyData(np.zeros((rows, 3)), _tube_quads(len(self.bones), sides))
        self.bones_mesh.point_data["Normals"] = np.zeros((rows, 3))
        self.bones_mesh.point_data.active_normals_name = "Normals"

        unit, faces = _unit_sphere(sphere_resolution)
        n = len(unit)
        self._unit_sphere = unit
        self._sphere_vertices = n
        self._radius_factors = np.ones(self.point_count)
        self._radius_factors[end_site_from:] = END_SITE_SCALE
        self._joint_scale = 1.0
        self._point_scales = np.ones(self.point_count)
        self._update_sphere_offsets()
        face_blocks = faces.reshape(-1, 4)  # pv.Sphere is all triangles: [3, a, b, c]
        all_faces = np.concatenate(
            [np.column_stack([face_blocks[:, 0], face_blocks[:, 1:] + j * n]) for j in range(self.point_count)]
        )
        self.joints_mesh = pv.PolyData(np.zeros((self.point_count * n, 3)), all_faces.ravel())
        self.joints_mesh.point_data["Normals"] = np.tile(unit, (self.point_count, 1))
        self.joints_mesh.point_data.active_normals_name = "Normals"
        self.joints_mesh.point_data["deviation"] = np.zeros(self.point_count * n)
        self.joints_mesh.point_data.active_scalars_name = "deviation"

    def update(self, positions: np.ndarray) -> None:
        """Move every vertex to the pose ``positions`` (P, 3); no new arrays reach VTK."""
        positions = np.asarray(positions, dtype=np.float64)
        centres = np.repeat(positions, self._sphere_vertices, axis=0)
        self.joints_mesh.points[:] = centres + self._sphere_offsets
        self.joints_mesh.GetPoints().Modified()
        if not len(self.bones):
            return
        start, end = positions[self.bones[:, 0]], positions[self.bones[:, 1]]
        axis = end - start
        length = np.linalg.norm(axis, axis=1, keepdims=True)
        direction = np.where(length > 1e-9, axis / np.maximum(length, 1e-12), UP)
        helper = np.where(np.abs(direction[:, 1:2]) < 0.9, UP, np.array([1.0, 0.0, 0.0]))
        u = np.cross(helper, direction)
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        v = np.cross(direction, u)
        radial = self.ring[None, :, 0:1] * u[:, None, :] + self.ring[None, :, 1:2] * v[:, None, :]  # (B, s, 3)
        ring_start = start[:, None, :] + self.bone_radius * radial
        ring_end = end[:, None, :] + self.bone_radius * radial
        self.bones_mesh.points[:] = np.concatenate([ring_start, ring_end], axis=1).reshape(-1, 3)
        self.bones_mesh.point_data["Normals"][:] = np.concatenate([radial, radial], axis=1).reshape(-1, 3)
        self.bones_mesh.GetPoints().Modified()
        self.bones_mesh.GetPointData().GetNormals().Modified()

    def _update_sphere_offsets(self) -> None:
        radii = self.joint_radius * self._radius_factors * self._joint_scale * self._point_scales
        self._sphere_offsets = (self._unit_sphere[None, :, :] * radii[:, None, None]).reshape(-1, 3)

    def set_joint_scale(self, factor: float) -> None:
        """Grow every sphere (deviation colouring needs bigger dots to be read); applied on the next update."""
        self._joint_scale = float(factor)
        self._update_sphere_offsets()

    def set_point_scales(self, factors: np.ndarray | None) -> None:
        """Grow single spheres (a highlighted joint) by per-point ``factors``; None: all 1."""
        self._point_scales = np.ones(self.point_count) if factors is None else np.asarray(factors, dtype=np.float64)
        self._update_sphere_offsets()

    def set_radii(self, bone_radius: float, joint_radius: float) -> None:
        """New tube and sphere radii (another group's performer size); applied on the next update."""
        self.bone_radius = float(bone_radius)
        self.joint_radius = float(joint_radius)
        self._update_sphere_offsets()

    def set_point_values(self, values: np.ndarray) -> None:
        """Per skeleton point scalars (deviation) spread over that point's sphere."""
        self.joints_mesh.point_data["deviation"][:] = np.repeat(
            np.asarray(values, dtype=np.float64), self._sphere_vertices
        )
        self.joints_mesh.GetPointData().GetArray("deviation").Modified()


class LineSkeletonMesh:
    """A skeleton as one polydata of points and bone lines, drawn by the GPU as tubes and spheres
    (``points``: the ones drawn as dots, every point by default)."""

    def __init__(self, bones: np.ndarray, point_count: int, points=None):
        bones = np.asarray(bones, dtype=np.int64).reshape(-1, 2)
        self.point_count = int(point_count)
        self.mesh = pv.PolyData(np.zeros((self.point_count, 3)))
        self.set_points(points)
        if len(bones):
            self.mesh.lines = np.column_stack([np.full(len(bones), 2), bones]).ravel()

    def set_points(self, points=None) -> None:
        points = np.arange(self.point_count) if points is None else np.asarray(points, dtype=np.int64)
        self.mesh.verts = np.column_stack([np.ones(len(points), dtype=np.int64), points]).ravel()

    def update(self, positions: np.ndarray) -> None:
        self.mesh.points[:] = np.asarray(positions, dtype=np.float64)
        self.mesh.GetPoints().Modified()

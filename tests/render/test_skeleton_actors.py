"""Skeleton meshes rewritten in place: the geometry is where the pose says, and no actor per frame."""

from __future__ import annotations

import numpy as np
import pytest

pv = pytest.importorskip("pyvista")

from mocap_studio.render.meshes import LineSkeletonMesh, SkeletonMesh  # noqa: E402
from mocap_studio.render.scene_renderer import SceneRenderer  # noqa: E402
from mocap_studio.render.stage import RendererStage  # noqa: E402
from mocap_studio.review.scene import ReviewScene  # noqa: E402
from support.review_synthetic import drawn_centres, synthetic_result  # noqa: E402


def random_pose(rng, points=6):
    return rng.normal(0.0, 30.0, (points, 3))


@pytest.fixture
def chain():
    bones = np.array([[0, 1], [1, 2], [1, 3], [3, 4], [0, 5]])
    return bones, SkeletonMesh(
        bones, 6, bone_radius=1.5, joint_radius=2.5, end_site_from=5, sides=9, sphere_resolution=8
    )


def distance_to_segment(points, a, b):
    ab = b - a
    t = np.clip(((points - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1), t


def test_tubes_wrap_each_bone_at_the_bone_radius(chain):
    bones, mesh = chain
    rng = np.random.default_rng(1)
    for _ in range(5):
        pose = random_pose(rng)
        mesh.update(pose)
        points = np.asarray(mesh.bones_mesh.points).reshape(len(bones), -1, 3)
        normals = np.asarray(mesh.bones_mesh.point_data["Normals"]).reshape(len(bones), -1, 3)
        for i, (a, b) in enumerate(bones):
            distance, t = distance_to_segment(points[i], pose[a], pose[b])
            np.testing.assert_allclose(distance, 1.5, rtol=1e-9)
            assert t.min() == pytest.approx(0.0) and t.max() == pytest.approx(1.0)  # from joint to joint
            axis = (pose[b] - pose[a]) / np.linalg.norm(pose[b] - pose[a])
            np.testing.assert_allclose(np.linalg.norm(normals[i], axis=1), 1.0)
            np.testing.assert_allclose(normals[i] @ axis, 0.0, atol=1e-9)


def test_spheres_sit_on_the_joints_and_end_sites_are_smaller(chain):
    _, mesh = chain
    pose = random_pose(np.random.default_rng(2))
    mesh.update(pose)
    np.testing.assert_allclose(drawn_centres(mesh), pose, atol=1e-9)
    vertices = np.asarray(mesh.joints_mesh.points).reshape(6, -1, 3)
    radii = np.linalg.norm(vertices - pose[:, None, :], axis=2)
    np.testing.assert_allclose(radii[:5], 2.5)
    np.testing.assert_allclose(radii[5], 2.5 * 0.7)
    mesh.set_joint_scale(2.0)
    mesh.update(pose)
    vertices = np.asarray(mesh.joints_mesh.points).reshape(6, -1, 3)
    np.testing.assert_allclose(np.linalg.norm(vertices[0] - pose[0], axis=1), 5.0)
    mesh.set_point_scales(np.array([1.0, 3.0, 1.0, 1.0, 1.0, 2.0]))  # one joint highlighted, an End Site too
    mesh.update(pose)
    radii = np.linalg.norm(np.asarray(mesh.joints_mesh.points).reshape(6, -1, 3) - pose[:, None, :], axis=2)
    np.testing.assert_allclose(radii[[0, 2, 3, 4]], 5.0)
    np.testing.assert_allclose(radii[1], 15.0)
    np.testing.assert_allclose(radii[5], 2.5 * 0.7 * 2.0 * 2.0)
    mesh.set_point_scales(None)
    mesh.update(pose)
    np.testing.assert_allclose(
        np.linalg.norm(np.asarray(mesh.joints_mesh.points).reshape(6, -1, 3)[1] - pose[1], axis=1), 5.0
    )


def test_a_zero_length_bone_stays_finite(chain):
    _, mesh = chain
    pose = random_pose(np.random.default_rng(3))
    pose[2] = pose[1]
    mesh.update(pose)
    assert np.isfinite(np.asarray(mesh.bones_mesh.points)).all()
    assert np.isfinite(np.asarray(mesh.bones_mesh.point_data["Normals"])).all()


def test_update_rewrites_the_same_arrays():
    bones = np.array([[0, 1], [1, 2]])
    mesh = SkeletonMesh(bones, 3, bone_radius=1, joint_radius=2, end_site_from=3)
    line = LineSkeletonMesh(bones, 3)
    vtk_points = (mesh.bones_mesh.GetPoints(), mesh.joints_mesh.GetPoints(), line.mesh.GetPoints())
    for pose in np.random.default_rng(4).normal(size=(4, 3, 3)):
        mesh.update(pose)
        line.update(pose)
        np.testing.assert_allclose(drawn_centres(line), pose)
    assert (mesh.bones_mesh.GetPoints(), mesh.joints_mesh.GetPoints(), line.mesh.GetPoints()) == vtk_points


def test_playing_creates_no_actor_and_follows_the_scene():
    scene = ReviewScene.from_result(synthetic_result(count=3, frames=20))
    plotter = pv.Plotter(off_screen=True, window_size=[200, 150])
    try:
        renderer = SceneRenderer(plotter, scene)
        before = plotter.renderer.GetActors().GetNumberOfItems(), plotter.renderer.GetViewProps().GetNumberOfItems()
        for frame in (3, 19, 0, 11):
            renderer.set_frame(frame)
            for key, actors in renderer.skeletons.items():
                np.testing.assert_allclose(drawn_centres(actors.mesh), scene.skeleton(key).positions(frame), atol=1e-9)
        renderer.set_deviation_mode("frame")
        renderer.set_frame(5)
        renderer.set_deviation_mode("off")
        after = plotter.renderer.GetActors().GetNumberOfItems(), plotter.renderer.GetViewProps().GetNumberOfItems()
        assert after[0] == before[0]
        assert after[1] == before[1] + 1  # every prop is the same but the colour bar, made once on first use
        renderer.remove()
        assert plotter.renderer.GetActors().GetNumberOfItems() == 0
    finally:
        plotter.close()


def test_the_stage_hands_the_actors_to_the_next_group_that_fits():
    scene = ReviewScene.from_result(synthetic_result(count=3, frames=20, seed=1))
    same_skeletons = ReviewScene.from_result(synthetic_result(count=3, frames=25, seed=2))
    more_sources = ReviewScene.from_result(synthetic_result(count=4, frames=20, seed=3))
    plotter = pv.Plotter(off_screen=True, window_size=[200, 150])
    try:
        stage = RendererStage(plotter)
        first = stage.renderer_for(scene)
        stage.show(first)
        actors = plotter.renderer.GetActors().GetNumberOfItems()
        stage.clear()  # an empty pane: hidden, kept
        assert stage.current is None and stage.kept() is first
        assert not any(a.GetVisibility() for s in first.skeletons.values() for a in s.actors)
        taken = stage.renderer_for(same_skeletons)
        assert taken is first and taken.scene is same_skeletons
        stage.show(taken)
        assert plotter.renderer.GetActors().GetNumberOfItems() == actors  # nothing was made
        for key, skeleton_actors in taken.skeletons.items():
            np.testing.assert_allclose(
                drawn_centres(skeleton_actors.mesh), same_skeletons.skeleton(key).positions(0), atol=1e-9
            )
        assert not stage.can_take_over(more_sources)
        new = stage.renderer_for(more_sources)
        stage.show(new)
        assert stage.kept() is new and first.skeletons == {}  # the old actors went
        # a polyline per source, tubes and spheres per template, the floor and its grid
        assert (
            plotter.renderer.GetActors().GetNumberOfItems()
            == len(more_sources.sources) + 2 * len(more_sources.templates) + 2
        )
    finally:
        plotter.close()

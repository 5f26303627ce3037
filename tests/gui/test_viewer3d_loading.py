"""The 3D viewer brings a new group to the screen without holding the GUI thread: the scene is
composed as a worker job, actors are added a skeleton per event-loop turn or taken over."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.kinematics import forward_kinematics
from mocap_studio.review.scene import available_templates
from support.paths import has_display
from support.review_synthetic import drawn_centres
from support.viewer_support import needs_gl

pytestmark = pytest.mark.gui
if not has_display():
    pytest.skip("no display: run under xvfb-run or QT_QPA_PLATFORM=offscreen", allow_module_level=True)


def _renders_during(viewer, action):
    """How many times the render window draws while ``action()`` runs."""
    window = viewer._plotter.ren_win
    count = []
    tag = window.AddObserver("StartEvent", lambda *_: count.append(1))
    try:
        action()
    finally:
        window.RemoveObserver(tag)
    return len(count)


@needs_gl
def test_a_new_group_is_drawn_with_one_render(viewer, other_result):
    # pyvista renders the whole scene after every add_mesh unless told not to: 30 renders a group
    assert _renders_during(viewer, lambda: viewer.set_result(other_result)) <= 2
    assert len(viewer.renderer.skeletons) == len(other_result.sources) + len(available_templates(other_result))
    assert [t.key for t in viewer.scene.templates if t.visible] == ["la", "na"]


@needs_gl
def test_show_result_loads_in_steps_and_keeps_the_old_scene_until_done(viewer, qtbot, other_result):
    old_scene = viewer.scene
    ready = []
    viewer.sceneReady.connect(lambda: ready.append(viewer.result))
    viewer.show_result(other_result)
    assert viewer.loading and viewer.scene is old_scene  # nothing switched yet
    qtbot.waitUntil(lambda: bool(ready), timeout=10000)
    assert ready == [other_result] and not viewer.loading
    assert viewer.scene is not old_scene and viewer.renderer.scene is viewer.scene
    assert set(viewer.renderer.skeletons) == {"X1", "X2", "X3"} | set(available_templates(other_result))
    viewer.playback.set_frame(9)
    template = other_result.template("na")
    fk = forward_kinematics(template.skeleton, template.motion)
    np.testing.assert_allclose(
        drawn_centres(viewer.renderer.skeletons["na"].mesh),
        fk.positions[9] + viewer.scene.skeleton("na").offset,
        atol=1e-6,
    )
    # one VTK renderer holds this scene's actors only: the old group's are gone
    shown = viewer.renderer.plotter.renderer.GetActors().GetNumberOfItems()
    templates = len(available_templates(other_result))  # LA, NA and the rotation-space ones computed for the 3D flag
    assert shown == 3 + 2 * templates + 2  # three source polylines, tubes and spheres of each template, floor and grid


@needs_gl
def test_a_group_with_the_same_skeletons_takes_the_actors_over(viewer, qtbot):
    from support.review_synthetic import synthetic_result

    meshes = {k: a.mesh for k, a in viewer.renderer.skeletons.items()}
    actors = viewer.renderer.plotter.renderer.GetActors().GetNumberOfItems()
    viewer.set_result(None)  # the pane is empty while the next group averages
    assert not any(a.GetVisibility() for s in viewer.renderer_kept().skeletons.values() for a in s.actors)
    following = synthetic_result(count=4, frames=30, noisy_joint=None, seed=11)
    viewer.show_result(following)
    qtbot.waitUntil(lambda: viewer.result is following, timeout=10000)
    assert {k: a.mesh for k, a in viewer.renderer.skeletons.items()} == meshes  # the same objects
    assert viewer.renderer.plotter.renderer.GetActors().GetNumberOfItems() == actors
    assert viewer.playback.frames == 30
    viewer.playback.set_frame(17)
    for key, recording in (("la", following.template("la")), ("X4", following.sources[3])):
        fk = forward_kinematics(recording.skeleton, recording.motion)
        np.testing.assert_allclose(
            drawn_centres(viewer.renderer.skeletons[key].mesh),
            fk.positions[17] + viewer.scene.skeleton(key).offset,
            atol=1e-6,
        )
        assert all(a.GetVisibility() for a in viewer.renderer.skeletons[key].actors)


@needs_gl
def test_the_latest_group_asked_for_is_the_one_shown(viewer, qtbot, other_result, result):
    viewer.show_result(other_result)
    viewer.show_result(result)  # the user clicked on: the first one never lands
    seen = []
    viewer.sceneReady.connect(lambda: seen.append(viewer.result))
    qtbot.waitUntil(lambda: bool(seen), timeout=10000)
    qtbot.wait(50)
    assert seen == [result] and len(viewer.scene.sources) == 4


@needs_gl
def test_an_edit_during_loading_reaches_the_loaded_scene(viewer, qtbot, other_result):
    channel = "RightArm.Rz"
    saved = other_result.curves["la"][channel].copy()
    try:
        viewer.show_result(other_result)
        other_result.curves["la"][channel] = saved + 70.0  # an LCAC edit lands before the scene does
        viewer.refresh_templates()
        qtbot.waitUntil(lambda: viewer.result is other_result, timeout=10000)
        viewer.playback.set_frame(6)
        template = other_result.template("la")
        fk = forward_kinematics(template.skeleton, template.motion)
        np.testing.assert_allclose(
            drawn_centres(viewer.renderer.skeletons["la"].mesh),
            fk.positions[6] + viewer.scene.skeleton("la").offset,
            atol=1e-6,
        )
    finally:
        other_result.curves["la"][channel] = saved


@needs_gl
def test_a_scene_that_cannot_be_made_is_dropped_once(viewer, qtbot, other_result, monkeypatch):
    import mocap_studio.review.scene as scene_model

    def broken(*args, **kwargs):
        raise ValueError("no scene for this group")

    monkeypatch.setattr(scene_model, "compose_scene", broken)
    shown = viewer.result
    with qtbot.waitSignal(viewer.sceneFailed, timeout=10000) as failed:
        viewer.show_result(other_result)
    assert "no scene" in failed.args[0]
    assert not viewer.loading and not viewer.loader.timer.isActive() and viewer.result is shown

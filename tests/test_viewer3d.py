"""The 3D review widget under Xvfb: what is drawn, where, and that it follows FK and the clock.

Run with ``xvfb-run -a python -m pytest tests/test_viewer3d.py``. VTK needs a real OpenGL
context, so these tests skip under ``QT_QPA_PLATFORM=offscreen``; the no-OpenGL message is
tested there instead, in a subprocess.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from conftest import has_display
from mocap_studio.core.kinematics import forward_kinematics
from review_synthetic import synthetic_result

pytestmark = pytest.mark.gui

needs_gl = pytest.mark.skipif(
    not os.environ.get("DISPLAY") or os.environ.get("QT_QPA_PLATFORM") == "offscreen",
    reason="3D needs an X display with OpenGL (run under xvfb-run)",
)
if not has_display():
    pytest.skip("no display: run under xvfb-run or QT_QPA_PLATFORM=offscreen", allow_module_level=True)

NOISY = "LeftForearm"


@pytest.fixture(scope="module")
def result():
    return synthetic_result(count=4, frames=40, noisy_joint=NOISY, seed=5)


@pytest.fixture(scope="module")
def other_result():
    return synthetic_result(count=3, frames=25, noisy_joint=None, seed=9)


@pytest.fixture
def viewer(qtbot, result):
    from mocap_studio.gui.viewer3d import SkeletonViewer

    widget = SkeletonViewer()
    qtbot.addWidget(widget)
    widget.resize(800, 600)
    widget.show()
    qtbot.waitExposed(widget)
    if not widget.available():
        pytest.skip(f"3D unavailable here: {widget.unavailable_reason()}")
    widget.set_result(result)
    return widget


def image(viewer) -> np.ndarray:
    viewer.renderer.plotter.render()
    return np.asarray(viewer.renderer.plotter.screenshot(return_img=True), dtype=np.float64)[:, :, :3]


def screen_box(viewer, points, margin=3):
    """Pixel rows and columns (top-left origin) covering ``points`` as the camera sees them."""
    from mocap_studio.render.skeleton_actors import project_to_display

    xy = project_to_display(viewer.renderer.plotter, points)
    height = viewer.renderer.plotter.window_size[1]
    rows = height - 1 - xy[:, 1]
    r0, r1 = int(max(rows.min() - margin, 0)), int(min(rows.max() + margin, height - 1))
    c0, c1 = int(max(xy[:, 0].min() - margin, 0)), int(xy[:, 0].max() + margin)
    return slice(r0, r1 + 1), slice(c0, c1 + 1)


def camera_vector(viewer) -> np.ndarray:
    state = viewer.renderer.camera_state()
    return np.concatenate([state.position, state.focal_point, state.viewup])


def hide_everything(viewer):
    for key in viewer.renderer.skeletons:
        viewer.renderer.set_visible(key, False)


@needs_gl
def test_template_is_drawn_where_it_stands(viewer):
    la = viewer.scene.skeleton("la")
    rows, cols = screen_box(viewer, la.positions(viewer.frame()))
    with_template = image(viewer)
    hide_everything(viewer)
    empty = image(viewer)
    diff = np.abs(with_template - empty).sum(axis=2)
    inside = diff[rows, cols]
    assert (inside > 30).mean() > 0.05  # the bones and joints cover a good part of their box
    assert inside.mean() > 2.0
    # the LA colour is there: orange pixels inside the box, none in the empty scene
    r, g, b = (with_template[rows, cols, k] for k in range(3))
    assert ((r > 150) & (r > b + 60)).sum() > 20
    r0, g0, b0 = (empty[rows, cols, k] for k in range(3))
    assert ((r0 > 150) & (r0 > b0 + 60)).sum() == 0


@needs_gl
def test_stepping_moves_the_joints_as_forward_kinematics_says(viewer, result):
    frames = []
    viewer.frameChanged.connect(frames.append)
    viewer.set_frame(0)
    viewer.step(7)
    viewer.step(-2)
    assert viewer.frame() == 5 and frames[-2:] == [7, 5]
    for method in ("la", "na"):
        template = result.template(method)
        fk = forward_kinematics(template.skeleton, template.motion)
        offset = viewer.scene.skeleton(method).offset
        drawn = viewer.renderer.skeletons[method].mesh.joint_centres()
        np.testing.assert_allclose(drawn, fk.positions[5] + offset, atol=1e-6)
    source = viewer.renderer.skeletons["X2"].mesh.joint_centres()
    fk = forward_kinematics(result.sources[1].skeleton, result.sources[1].motion)
    np.testing.assert_allclose(source, fk.positions[5] + viewer.scene.skeleton("X2").offset, atol=1e-6)
    # the meshes were rewritten, not replaced: the same VTK objects before and after a step
    mesh = viewer.renderer.skeletons["la"].mesh.bones_mesh
    actors = viewer.renderer.plotter.renderer.GetActors().GetNumberOfItems()
    viewer.step(1)
    assert viewer.renderer.skeletons["la"].mesh.bones_mesh is mesh
    assert viewer.renderer.plotter.renderer.GetActors().GetNumberOfItems() == actors


@needs_gl
def test_quarter_speed_advances_four_times_slower_on_the_model_clock(viewer):
    def frames_in(seconds, speed):
        viewer.speed_box.setValue(speed)  # through the control, as the user does
        viewer.set_frame(0)
        viewer.play()
        viewer._timer.stop()  # the test drives the clock; wall time plays no part
        for _ in range(20):
            viewer.advance(seconds / 20)
        viewer.pause()
        return viewer.frame()

    assert viewer.playback.speed == pytest.approx(0.25)
    quarter = frames_in(0.36, 0.25)
    real_time = frames_in(0.36, 1.0)
    assert real_time == 36 and quarter == 9


@needs_gl
def test_play_runs_on_the_timer_and_stops_at_the_end_without_loop(viewer, qtbot):
    seen = []
    viewer.frameChanged.connect(seen.append)
    viewer.set_speed(1.0)
    viewer.set_frame(0)
    viewer.toggle_play()
    assert viewer.play_button.text() == "❚❚"
    qtbot.waitUntil(lambda: viewer.frame() >= 3, timeout=5000)
    viewer.toggle_play()
    stopped = viewer.frame()
    qtbot.wait(100)
    assert viewer.frame() == stopped and seen and seen == sorted(seen)
    viewer.loop_box.setChecked(False)
    viewer.set_frame(viewer.playback.last_frame - 2)
    viewer.play()
    viewer._timer.stop()
    viewer.advance(1.0)  # far past the end
    assert viewer.frame() == viewer.playback.last_frame and not viewer.playback.playing
    assert viewer.play_button.text() == "▶" and not viewer._timer.isActive()


@needs_gl
def test_hiding_a_source_removes_it(viewer):
    x1 = viewer.scene.skeleton("X1")
    actions = [a for a in viewer.sources_menu.actions() if a.data() == 0]
    actions[0].setChecked(False)  # the source menu's checkbox
    assert not x1.visible
    assert all(not a.GetVisibility() for a in viewer.renderer.skeletons["X1"].actors)
    hidden = image(viewer)
    hide_everything(viewer)
    empty = image(viewer)
    viewer.renderer.set_visible("X1", True)
    alone = image(viewer)
    x1_pixels = np.abs(alone - empty).max(axis=2) > 40  # where X1 is drawn when it is shown alone
    assert x1_pixels.sum() > 100
    gone = np.abs(hidden - empty).max(axis=2)[x1_pixels] < 25
    assert gone.mean() > 0.9  # what is left there is other skeletons passing in front
    viewer.set_source_visible(0, True)
    assert actions[0].isChecked() and x1.visible


@needs_gl
def test_deviation_colouring_puts_the_highest_colour_on_the_worst_joint(viewer):
    from matplotlib import colormaps

    viewer.set_colour_mode("overall")
    image(viewer)  # a render hands the mapper's range to its lookup table
    maxima = []
    for method in ("la", "na"):
        actors = viewer.renderer.skeletons[method]
        names = viewer.scene.skeleton(method).pose.names
        per_point = np.asarray(actors.mesh.joints_mesh.point_data["deviation"]).reshape(len(names), -1)[:, 0]
        assert names[int(np.nanargmax(per_point))] == NOISY
        mapper = actors.joints_actor.mapper
        assert mapper.scalar_visibility
        top = np.array(mapper.lookup_table.map_value(float(np.nanmax(per_point)))[:3])
        assert float(np.nanmax(per_point)) <= mapper.scalar_range[1] + 1e-9
        # the table's last entry (256 steps of plasma), i.e. the top of the colour bar
        np.testing.assert_allclose(top, colormaps["plasma"](1.0)[:3], atol=0.04)
        maxima.append(float(np.nanmax(per_point)))
    assert max(maxima) == pytest.approx(mapper.scalar_range[1])  # one scale for both templates
    assert viewer.renderer.scalar_bar is not None and viewer.renderer.scalar_bar.GetVisibility()
    # on screen: the worst joint of LA is drawn in the warm end of the scale
    la = viewer.scene.skeleton("la")
    worst = la.positions(viewer.frame())[la.pose.names.index(NOISY)]
    rows, cols = screen_box(viewer, worst[None, :], margin=4)
    pixels = image(viewer)[rows, cols]
    yellow = (pixels[..., 0] > 170) & (pixels[..., 1] > 150) & (pixels[..., 2] < 110)
    assert yellow.any()
    viewer.set_colour_mode("off")
    assert not viewer.renderer.skeletons["la"].joints_actor.mapper.scalar_visibility
    assert not viewer.renderer.scalar_bar.GetVisibility()


@needs_gl
def test_frame_links_settle_when_connected_both_ways(viewer, qtbot):
    from PySide6.QtCore import QObject, Signal

    class FakeCursor(QObject):
        moved = Signal(int)

        def __init__(self):
            super().__init__()
            self.frame = 0
            self.calls = 0

        def set_frame(self, frame):  # like the channel plots: echo only real changes
            self.calls += 1
            if frame != self.frame:
                self.frame = frame
                self.moved.emit(frame)

    cursor = FakeCursor()
    viewer.frameChanged.connect(cursor.set_frame)
    cursor.moved.connect(viewer.set_frame)
    emitted = []
    viewer.frameChanged.connect(emitted.append)
    cursor.set_frame(12)
    assert viewer.frame() == 12 and cursor.frame == 12
    viewer.step(3)
    assert cursor.frame == 15 and emitted == [12, 15] and cursor.calls < 6


@needs_gl
def test_camera_keeps_its_place_across_groups_and_frames(viewer, other_result, result):
    viewer.set_camera("side")
    viewer.renderer.plotter.camera.Azimuth(17.0)  # the user orbits a little
    before = camera_vector(viewer)
    viewer.step(4)
    viewer.set_result(other_result)
    assert len(viewer.scene.sources) == 3
    np.testing.assert_allclose(camera_vector(viewer), before)
    viewer.set_result(None)  # no group for a moment (another one is being averaged)
    viewer.set_result(result)
    np.testing.assert_allclose(camera_vector(viewer), before)
    viewer.set_camera("top")
    assert not np.allclose(camera_vector(viewer), before)


@needs_gl
def test_refresh_templates_follows_an_edit_in_place(viewer, result):
    viewer.set_frame(20)
    mesh = viewer.renderer.skeletons["na"].mesh.joints_mesh
    channel = "RightArm.Rz"
    saved = result.curves["na"][channel].copy()
    try:
        result.curves["na"][channel] = saved + 80.0
        viewer.refresh_templates()
        template = result.template("na")
        fk = forward_kinematics(template.skeleton, template.motion)
        drawn = viewer.renderer.skeletons["na"].mesh.joint_centres()
        np.testing.assert_allclose(drawn, fk.positions[20] + viewer.scene.skeleton("na").offset, atol=1e-6)
        assert viewer.renderer.skeletons["na"].mesh.joints_mesh is mesh
    finally:
        result.curves["na"][channel] = saved


@needs_gl
def test_vtk_one_letter_keys_do_not_reach_the_render_window(viewer, qtbot):
    from PySide6.QtCore import Qt

    viewer.renderer.plotter.setFocus()
    for key in (Qt.Key_W, Qt.Key_Q, Qt.Key_E, Qt.Key_Up):
        qtbot.keyClick(viewer.renderer.plotter, key)
    assert viewer.available() and not viewer.renderer.plotter._closed
    assert viewer.renderer.skeletons["la"].bones_actor.prop.style == "Surface"  # "w" would make it wireframe
    viewer.step(1)
    assert image(viewer).std() > 5


@needs_gl
def test_overlaid_templates_and_arc_move_the_meshes_in_place(viewer, result):
    viewer.set_frame(11)
    meshes = {k: a.mesh for k, a in viewer.renderer.skeletons.items()}
    viewer.set_templates(("la", "na"), overlaid=True)
    np.testing.assert_allclose(viewer.scene.skeleton("la").offset, viewer.scene.skeleton("na").offset)
    viewer.set_arrangement("arc")
    assert viewer.arrangement_box.currentData() == "arc"
    for key, source in [("la", result.template("la")), ("X3", result.sources[2])]:
        fk = forward_kinematics(source.skeleton, source.motion)
        np.testing.assert_allclose(
            viewer.renderer.skeletons[key].mesh.joint_centres(), fk.positions[11] + viewer.scene.skeleton(key).offset, atol=1e-6
        )
    assert all(viewer.renderer.skeletons[k].mesh is m for k, m in meshes.items())
    assert viewer.scene.overlapping_pairs() == []


def orange(pixels):
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return (r > 170) & (r > b + 80) & (g > 60)


def blue(pixels):
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return (b > 170) & (b > r + 80)


@needs_gl
def test_two_views_show_la_left_and_na_right_with_one_camera(viewer):
    viewer.set_templates(("la", "na"), split=True)
    assert viewer.template_box.currentText() == "LA | NA in two views"
    second = viewer.renderer.split_renderer
    assert second is not None and second.GetActiveCamera() is viewer.renderer.plotter.renderer.GetActiveCamera()
    shot = image(viewer)[100:]  # below the legend, which names both in their colours
    half = shot.shape[1] // 2
    assert orange(shot[:, :half]).sum() > 30 and orange(shot[:, half:]).sum() == 0
    assert blue(shot[:, half:]).sum() > 30 and blue(shot[:, :half]).sum() == 0
    viewer.step(6)  # the shared meshes follow the frame in both views
    np.testing.assert_allclose(
        viewer.renderer.skeletons["na"].mesh.joint_centres(), viewer.scene.skeleton("na").positions(viewer.frame()), atol=1e-9
    )
    viewer.set_templates(("la", "na"))
    assert viewer.renderer.split_renderer is None
    shot = image(viewer)
    assert orange(shot).sum() > 30 and blue(shot).sum() > 30


@needs_gl
def test_one_template_mode_and_screenshot(viewer, tmp_path):
    viewer.set_templates(("na",))
    assert not viewer.scene.skeleton("la").visible and viewer.scene.skeleton("na").visible
    path = tmp_path / "viewer.png"
    viewer.screenshot(path)
    import imageio.v2 as imageio

    assert imageio.imread(path).shape[:2] == tuple(reversed(viewer.renderer.plotter.window_size))


@needs_gl
def test_export_video_from_the_widget(viewer, tmp_path):
    import imageio.v2 as imageio

    viewer.set_speed(2.0)
    count = viewer.export_video(tmp_path / "clip.gif", fps=10, size=(160, 120))
    reader = imageio.get_reader(tmp_path / "clip.gif")
    assert count == len(list(reader)) == round(40 * 0.01 * 10 / 2.0)
    # an orbited (free) view is exported as it is; a preset view differs from it
    viewer.renderer.plotter.camera.Elevation(60.0)
    viewer._mark_free_camera()
    viewer.export_video(tmp_path / "free.gif", fps=10, size=(160, 120))
    viewer.set_camera("front")
    viewer.export_video(tmp_path / "front.gif", fps=10, size=(160, 120))
    free, front = (np.asarray(imageio.mimread(tmp_path / n)[0], dtype=float)[..., :3] for n in ("free.gif", "front.gif"))
    assert np.abs(free - front).mean() > 3


def test_no_opengl_says_so_and_keeps_working(tmp_path):
    code = textwrap.dedent(
        """
        import sys
        sys.path.insert(0, %r)
        from PySide6.QtWidgets import QApplication
        app = QApplication([])
        from mocap_studio.gui.viewer3d import SkeletonViewer
        from review_synthetic import synthetic_result
        viewer = SkeletonViewer()
        viewer.show()
        seen = []
        viewer.frameChanged.connect(seen.append)
        viewer.set_result(synthetic_result(count=3, frames=20))
        viewer.set_frame(7)
        viewer.step(2)
        viewer.refresh_templates()
        viewer.set_colour_mode("frame")
        viewer.screenshot(%r)
        label = viewer.findChild(type(viewer.frame_label), "viewer3dUnavailable")
        print(viewer.available(), viewer.frame(), seen, label.text().splitlines()[0])
        """
    ) % (os.path.dirname(__file__), str(tmp_path / "no_gl.png"))
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    out = done.stdout.strip().splitlines()[-1]
    assert out.startswith("False 9 [7, 9] 3D view unavailable: no OpenGL context")
    assert (tmp_path / "no_gl.png").stat().st_size > 0  # the message pane itself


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
    assert len(viewer.renderer.skeletons) == len(other_result.sources) + 2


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
    assert set(viewer.renderer.skeletons) == {"X1", "X2", "X3", "la", "na"}
    viewer.set_frame(9)
    template = other_result.template("na")
    fk = forward_kinematics(template.skeleton, template.motion)
    np.testing.assert_allclose(
        viewer.renderer.skeletons["na"].mesh.joint_centres(), fk.positions[9] + viewer.scene.skeleton("na").offset, atol=1e-6
    )
    # one VTK renderer holds this scene's actors only: the old group's are gone
    shown = viewer.renderer.plotter.renderer.GetActors().GetNumberOfItems()
    assert shown == 3 + 2 * 2 + 2  # three source polylines, tubes and spheres of two templates, floor and grid


@needs_gl
def test_a_group_with_the_same_skeletons_takes_the_actors_over(viewer, qtbot):
    from review_synthetic import synthetic_result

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
    viewer.set_frame(17)
    for key, recording in (("la", following.template("la")), ("X4", following.sources[3])):
        fk = forward_kinematics(recording.skeleton, recording.motion)
        np.testing.assert_allclose(
            viewer.renderer.skeletons[key].mesh.joint_centres(), fk.positions[17] + viewer.scene.skeleton(key).offset, atol=1e-6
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
        viewer.set_frame(6)
        template = other_result.template("la")
        fk = forward_kinematics(template.skeleton, template.motion)
        np.testing.assert_allclose(
            viewer.renderer.skeletons["la"].mesh.joint_centres(), fk.positions[6] + viewer.scene.skeleton("la").offset, atol=1e-6
        )
    finally:
        other_result.curves["la"][channel] = saved


@needs_gl
def test_a_scene_that_cannot_be_made_is_dropped_once(viewer, qtbot, other_result, monkeypatch):
    import time

    import mocap_studio.gui.viewer3d as viewer3d

    def broken(*args, **kwargs):
        raise ValueError("no scene for this group")

    monkeypatch.setattr(viewer3d, "compose_scene", broken)
    shown = viewer.result
    viewer.show_result(other_result)
    viewer._loading_timer.stop()  # the test turns the loading steps itself
    with pytest.raises(ValueError, match="no scene"):
        for _ in range(400):
            viewer._continue_loading()
            time.sleep(0.005)
    assert not viewer.loading and not viewer._loading_timer.isActive() and viewer.result is shown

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

from mocap_studio.core.kinematics import forward_kinematics
from support.paths import has_display
from support.review_synthetic import drawn_centres, overlapping_pairs
from support.viewer_support import NOISY, needs_gl

pytestmark = pytest.mark.gui

if not has_display():
    pytest.skip("no display: run under xvfb-run or QT_QPA_PLATFORM=offscreen", allow_module_level=True)


def image(viewer) -> np.ndarray:
    viewer.renderer.plotter.render()
    return np.asarray(viewer.renderer.plotter.screenshot(return_img=True), dtype=np.float64)[:, :, :3]


def project_to_display(plotter, points) -> np.ndarray:
    """(N, 2) display pixels (origin bottom left) where the active camera shows world ``points``."""
    renderer = plotter.renderer
    out = np.empty((len(points), 2))
    for i, point in enumerate(np.asarray(points, dtype=np.float64)):
        renderer.SetWorldPoint(*point, 1.0)
        renderer.WorldToDisplay()
        out[i] = renderer.GetDisplayPoint()[:2]
    return out


def screen_box(viewer, points, margin=3):
    """Pixel rows and columns (top-left origin) covering ``points`` as the camera sees them."""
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
    viewer.playback.events.frame.connect(frames.append)
    viewer.playback.set_frame(0)
    viewer.transport.step_button.click()
    viewer.playback.step(6)
    viewer.transport.step_back_button.click()
    viewer.transport.step_back_button.click()
    assert viewer.frame() == 5 and frames[-4:] == [1, 7, 6, 5]
    for method in ("la", "na"):
        template = result.template(method)
        fk = forward_kinematics(template.skeleton, template.motion)
        offset = viewer.scene.skeleton(method).offset
        drawn = drawn_centres(viewer.renderer.skeletons[method].mesh)
        np.testing.assert_allclose(drawn, fk.positions[5] + offset, atol=1e-6)
    source = drawn_centres(viewer.renderer.skeletons["X2"].mesh)
    fk = forward_kinematics(result.sources[1].skeleton, result.sources[1].motion)
    np.testing.assert_allclose(source, fk.positions[5] + viewer.scene.skeleton("X2").offset, atol=1e-6)
    # the meshes were rewritten, not replaced: the same VTK objects before and after a step
    mesh = viewer.renderer.skeletons["la"].mesh.bones_mesh
    actors = viewer.renderer.plotter.renderer.GetActors().GetNumberOfItems()
    viewer.playback.step(1)
    assert viewer.renderer.skeletons["la"].mesh.bones_mesh is mesh
    assert viewer.renderer.plotter.renderer.GetActors().GetNumberOfItems() == actors


@needs_gl
def test_quarter_speed_advances_four_times_slower_on_the_model_clock(viewer):
    def frames_in(seconds, speed):
        viewer.transport.speed_box.setValue(speed)  # through the control, as the user does
        viewer.playback.set_frame(0)
        viewer.playback.play()
        viewer.transport.ticker.timer.stop()  # the test drives the clock; wall time plays no part
        for _ in range(20):
            viewer.playback.advance(seconds / 20)
        viewer.playback.pause()
        return viewer.frame()

    assert viewer.playback.speed == pytest.approx(0.25)
    quarter = frames_in(0.36, 0.25)
    real_time = frames_in(0.36, 1.0)
    assert real_time == 36 and quarter == 9


@needs_gl
def test_play_runs_on_the_timer_and_stops_at_the_end_without_loop(viewer, qtbot):
    seen = []
    transport = viewer.transport
    viewer.playback.events.frame.connect(seen.append)
    viewer.playback.set_speed(1.0)
    viewer.playback.set_frame(0)
    transport.play_button.click()
    assert transport.play_button.text() == "❚❚" and transport.ticker.timer.isActive()
    qtbot.waitUntil(lambda: viewer.frame() >= 3, timeout=5000)
    transport.play_button.click()
    stopped = viewer.frame()
    qtbot.wait(100)
    assert viewer.frame() == stopped and seen and seen == sorted(seen)
    transport.loop_box.setChecked(False)
    last = viewer.playback.frames - 1
    viewer.playback.set_frame(last - 2)
    viewer.playback.play()
    transport.ticker.timer.stop()
    viewer.playback.advance(1.0)  # far past the end
    assert viewer.frame() == last and not viewer.playback.playing
    assert transport.play_button.text() == "▶" and not transport.ticker.timer.isActive()


@needs_gl
def test_hiding_a_source_removes_it(viewer):
    x1 = viewer.scene.skeleton("X1")
    actions = [a for a in viewer.options.sources_button.menu_.actions() if a.data() == 0]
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

    viewer.options.colour_box.setCurrentIndex(viewer.options.colour_box.findData("overall"))  # as the user does
    assert viewer.view.colour_mode == "overall"
    image(viewer)  # a render hands the mapper's range to its lookup table
    maxima = []
    for method in ("la", "na"):
        actors = viewer.renderer.skeletons[method]
        names = viewer.scene.skeleton(method).pose.names
        per_point = np.asarray(actors.mesh.joints_mesh.point_data["deviation"]).reshape(len(names), -1)[:, 0]
        assert names[int(np.nanargmax(per_point))] == NOISY
        mapper = actors.joints_actor.mapper
        assert mapper.scalar_visibility
        worst = float(np.nanmax(per_point))
        top = np.array(mapper.lookup_table.map_value(worst)[:3])
        assert worst <= mapper.scalar_range[1] + 1e-9
        # its place on the colour bar (256 steps of plasma over the shared scale)
        np.testing.assert_allclose(top, colormaps["plasma"](worst / mapper.scalar_range[1])[:3], atol=0.04)
        maxima.append(worst)
    assert max(maxima) == pytest.approx(mapper.scalar_range[1])  # one scale for both templates
    assert viewer.renderer.scalar_bar is not None and viewer.renderer.scalar_bar.GetVisibility()
    # on screen: the worst joint of LA is drawn in the warm end of the scale
    la = viewer.scene.skeleton("la")
    worst = la.positions(viewer.frame())[la.pose.names.index(NOISY)]
    rows, cols = screen_box(viewer, worst[None, :], margin=4)
    pixels = image(viewer)[rows, cols]
    yellow = (pixels[..., 0] > 170) & (pixels[..., 1] > 150) & (pixels[..., 2] < 110)
    assert yellow.any()
    viewer.view.set_colour_mode("off")
    assert not viewer.renderer.skeletons["la"].joints_actor.mapper.scalar_visibility
    assert not viewer.renderer.scalar_bar.GetVisibility()


@needs_gl
def test_views_that_observe_the_frame_and_write_it_back_settle(viewer):
    class FakeCursor:  # like the channel plots: draws the model's frame, a drag writes it back
        def __init__(self, playback):
            self.playback, self.frame, self.calls = playback, 0, 0
            playback.events.frame.connect(self.show)

        def show(self, frame):
            self.calls += 1
            self.frame = frame
            self.playback.set_frame(frame)  # an echo of the same value changes nothing

    cursor = FakeCursor(viewer.playback)
    emitted = []
    viewer.playback.events.frame.connect(emitted.append)
    viewer.playback.set_frame(12)  # a drag of the cursor
    assert viewer.frame() == 12 and cursor.frame == 12
    viewer.playback.step(3)
    assert cursor.frame == 15 and emitted == [12, 15] and cursor.calls == 2
    np.testing.assert_allclose(
        drawn_centres(viewer.renderer.skeletons["la"].mesh), viewer.scene.skeleton("la").positions(15), atol=1e-9
    )  # the 3D view drew the frame too


@needs_gl
def test_an_orbited_camera_keeps_its_place_across_groups_and_frames(viewer, other_result, result):
    viewer.options.camera_buttons.buttons()[1].click()  # Side
    assert viewer.view.camera == "side"
    viewer.renderer.plotter.camera.Azimuth(17.0)  # the user orbits a little ...
    viewer.view.set_camera("free")  # ... which lights Free (the interactor's start event does this)
    before = camera_vector(viewer)
    viewer.playback.step(4)
    viewer.set_result(other_result)
    assert len(viewer.scene.sources) == 3
    np.testing.assert_allclose(camera_vector(viewer), before)
    viewer.set_result(None)  # no group for a moment (another one is being averaged)
    viewer.set_result(result)
    np.testing.assert_allclose(camera_vector(viewer), before)
    viewer.view.set_camera("top")
    assert not np.allclose(camera_vector(viewer), before)


def in_view_fraction(viewer) -> float:
    """The share of the scene's points (every skeleton, every few frames) the camera shows."""
    from mocap_studio.review.camera import framing_points

    width, height = viewer.renderer.plotter.window_size
    xy = project_to_display(viewer.renderer.plotter, framing_points(viewer.scene))
    inside = (xy[:, 0] >= 0) & (xy[:, 0] < width) & (xy[:, 1] >= 0) & (xy[:, 1] < height)
    return float(inside.mean())


@needs_gl
@pytest.mark.parametrize("preset", ["Front", "Side", "Top"])
def test_a_pressed_preset_frames_every_new_group(viewer, preset):
    """ "Front" stayed pressed but kept the last group's framing; a wider group fell off."""
    from support.review_synthetic import synthetic_result

    button = next(b for b in viewer.options.camera_buttons.buttons() if b.text() == preset)
    button.click()
    assert in_view_fraction(viewer) == 1.0
    viewer.set_result(synthetic_result(count=14, frames=30, seed=3))  # a row three times as wide
    assert button.isChecked()
    assert in_view_fraction(viewer) == 1.0
    viewer.set_result(synthetic_result(count=2, frames=30, seed=4))  # and a narrow one is not lost in the distance
    from mocap_studio.review.camera import frame_scene

    pose = frame_scene(
        viewer.scene,
        preset.lower(),
        view_angle=viewer.renderer.plotter.renderer.camera.view_angle,
        aspect=viewer.renderer.plotter.window_size[0] / viewer.renderer.plotter.window_size[1],
    )
    np.testing.assert_allclose(viewer.renderer.camera_state().position, pose.position, atol=1e-6)


@needs_gl
def test_refresh_templates_follows_an_edit_in_place(viewer, result):
    viewer.playback.set_frame(20)
    mesh = viewer.renderer.skeletons["na"].mesh.joints_mesh
    channel = "RightArm.Rz"
    saved = result.curves["na"][channel].copy()
    try:
        result.curves["na"][channel] = saved + 80.0
        viewer.refresh_templates()
        template = result.template("na")
        fk = forward_kinematics(template.skeleton, template.motion)
        drawn = drawn_centres(viewer.renderer.skeletons["na"].mesh)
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
    viewer.playback.step(1)
    assert image(viewer).std() > 5


@needs_gl
def test_overlaid_templates_and_arc_move_the_meshes_in_place(viewer, result):
    viewer.playback.set_frame(11)
    meshes = {k: a.mesh for k, a in viewer.renderer.skeletons.items()}
    viewer.view.show_templates(("la", "na"), "overlaid")
    np.testing.assert_allclose(viewer.scene.skeleton("la").offset, viewer.scene.skeleton("na").offset)
    viewer.view.set_arrangement("arc")
    assert viewer.options.arrangement_box.currentData() == "arc"  # the control follows the model
    for key, source in [("la", result.template("la")), ("X3", result.sources[2])]:
        fk = forward_kinematics(source.skeleton, source.motion)
        np.testing.assert_allclose(
            drawn_centres(viewer.renderer.skeletons[key].mesh),
            fk.positions[11] + viewer.scene.skeleton(key).offset,
            atol=1e-6,
        )
    assert all(viewer.renderer.skeletons[k].mesh is m for k, m in meshes.items())
    assert overlapping_pairs(viewer.scene) == []


def orange(pixels):
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return (r > 170) & (r > b + 80) & (g > 60)


def blue(pixels):
    r, b = pixels[..., 0], pixels[..., 2]
    return (b > 170) & (b > r + 80)


@needs_gl
def test_two_views_show_la_left_and_na_right_with_one_camera(viewer):
    box = viewer.options.template_box
    box.setCurrentIndex(box.findText("LA | NA in two views"))
    assert viewer.view.template_layout == "split"
    second = viewer.renderer.split_renderer
    assert second is not None and second.GetActiveCamera() is viewer.renderer.plotter.renderer.GetActiveCamera()
    shot = image(viewer)[100:]  # below the legend, which names both in their colours
    half = shot.shape[1] // 2
    assert orange(shot[:, :half]).sum() > 30 and orange(shot[:, half:]).sum() == 0
    assert blue(shot[:, half:]).sum() > 30 and blue(shot[:, :half]).sum() == 0
    viewer.playback.step(6)  # the shared meshes follow the frame in both views
    np.testing.assert_allclose(
        drawn_centres(viewer.renderer.skeletons["na"].mesh),
        viewer.scene.skeleton("na").positions(viewer.frame()),
        atol=1e-9,
    )
    viewer.view.show_templates(("la", "na"))
    assert viewer.renderer.split_renderer is None
    shot = image(viewer)
    assert orange(shot).sum() > 30 and blue(shot).sum() > 30


@needs_gl
def test_one_template_mode_and_screenshot(viewer, tmp_path):
    viewer.view.show_templates(("na",))
    assert not viewer.scene.skeleton("la").visible and viewer.scene.skeleton("na").visible
    path = tmp_path / "viewer.png"
    viewer.screenshot(path)
    import imageio.v2 as imageio

    assert imageio.imread(path).shape[:2] == tuple(reversed(viewer.renderer.plotter.window_size))


def export(qtbot, viewer, path, **options) -> str:
    """Export on the worker as the button does, and wait for the message."""
    with qtbot.waitSignal(viewer.exporter.done, timeout=60000) as done:
        viewer.exporter.start(path, **options)
        assert viewer.exporter.busy  # the GUI thread is not held while it renders
    return done.args[0]


@needs_gl
def test_export_video_from_the_widget(viewer, tmp_path, qtbot):
    import imageio.v2 as imageio

    viewer.playback.set_speed(2.0)
    message = export(qtbot, viewer, tmp_path / "clip.gif", fps=10, size=(160, 120))
    expected = round(40 * 0.01 * 10 / 2.0)
    assert len(list(imageio.get_reader(tmp_path / "clip.gif"))) == expected and f"{expected} frames" in message
    # an orbited (free) view is exported as it is; a preset view differs from it
    viewer.renderer.plotter.camera.Elevation(60.0)
    viewer.view.set_camera("free")
    export(qtbot, viewer, tmp_path / "free.gif", fps=10, size=(160, 120))
    viewer.view.set_camera("front")
    export(qtbot, viewer, tmp_path / "front.gif", fps=10, size=(160, 120))
    free, front = (
        np.asarray(imageio.mimread(tmp_path / n)[0], dtype=float)[..., :3] for n in ("free.gif", "front.gif")
    )
    assert np.abs(free - front).mean() > 3


@needs_gl
def test_a_cancelled_export_leaves_no_file(viewer, tmp_path, qtbot):
    viewer.playback.set_speed(0.05)  # 240 frames to render: time to cancel
    with qtbot.waitSignal(viewer.exporter.failed, timeout=60000) as failed:
        job = viewer.exporter.start(tmp_path / "slow.gif", fps=30, size=(160, 120))
        viewer.exporter.jobs.cancel(job)
    assert "cancelled" in failed.args[0] and list(tmp_path.iterdir()) == []


def test_no_opengl_says_so_and_keeps_working(tmp_path):
    code = textwrap.dedent(
        """
        import sys
        sys.path.insert(0, %r)
        from PySide6.QtWidgets import QApplication
        app = QApplication([])
        from mocap_studio.gui.viewer3d import SkeletonViewer
        from support.review_synthetic import synthetic_result
        viewer = SkeletonViewer()
        viewer.show()
        seen = []
        viewer.playback.events.frame.connect(seen.append)
        viewer.set_result(synthetic_result(count=3, frames=20))
        viewer.playback.set_frame(7)
        viewer.playback.step(2)
        viewer.refresh_templates()
        viewer.view.set_colour_mode("frame")
        viewer.screenshot(%r)
        label = viewer.findChild(type(viewer.transport.frame_label), "viewer3dUnavailable")
        print(viewer.available(), viewer.frame(), seen, label.text().splitlines()[0])
        """
    ) % (os.path.dirname(os.path.dirname(os.path.abspath(__file__))), str(tmp_path / "no_gl.png"))
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    out = done.stdout.strip().splitlines()[-1]
    assert out.startswith("False 9 [7, 9] 3D view unavailable: no OpenGL context")
    assert (tmp_path / "no_gl.png").stat().st_size > 0  # the message pane itself

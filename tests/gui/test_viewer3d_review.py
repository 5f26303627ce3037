"""The 3D view driven as a user does: slow motion, a crowd of 30, another producer's
skeleton, the side camera and the recording in focus.

Each test fails on the pane as it was: at 0.25× it stepped frame by frame; thirty sources stood
in one row with their labels on top of each other; Bandai's walk was thirty specks hung on a
line from the floor's origin; the side camera stacked the row into one line; pointing at a
skeleton did nothing.
"""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPoint, Qt

from mocap_studio.render.labels import overlaps
from mocap_studio.render.palette import recording_color, rgb
from mocap_studio.render.picking import to_display
from support.paths import SHARED_DATA, has_display
from support.review_synthetic import drawn_centres, synthetic_result
from support.viewer_support import needs_gl

pytestmark = pytest.mark.gui

if not has_display():
    pytest.skip("no display: run under xvfb-run", allow_module_level=True)

BANDAI_WALK = SHARED_DATA / "bandai_namco_1" / "walk"


@pytest.fixture(scope="module")
def crowd():
    return synthetic_result(count=30, frames=30, seed=11)


@pytest.fixture(scope="module")
def walk():
    if not BANDAI_WALK.is_dir():
        pytest.skip(f"Bandai Namco's walk group not found at {BANDAI_WALK}")
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.parameters import AveragingParameters

    return average_group(load_group(BANDAI_WALK), AveragingParameters(methods=("la",)), group_path="walk")


def label_boxes(viewer) -> dict[str, tuple]:
    """Display boxes (x0, x1, y0, y1) of the labels drawn in the last picture."""
    renderer = viewer.renderer
    image_size = renderer.plotter.window_size
    out = {}
    for key, actors in renderer.skeletons.items():
        if actors.label_actor.GetVisibility():
            box = np.zeros(4)
            actors.label_actor.GetBoundingBox(renderer.label_viewport(actors), box)
            anchor = to_display(renderer.label_viewport(actors), image_size, actors.skeleton.label_position()[None])[0]
            offset = np.asarray(actors.label_actor.GetPositionCoordinate().GetValue()[:2])
            width, height = box[1] - box[0], box[3] - box[2]
            x = anchor[0] + offset[0]
            left = {"center": x - width / 2, "right": x - width}.get(actors.skeleton.label_align, x)
            out[key] = (left, left + width, anchor[1] + offset[1], anchor[1] + offset[1] + height)
    return out


def overlapping_labels(viewer) -> list[tuple[str, str]]:
    boxes = list(label_boxes(viewer).items())
    return [(a, b) for i, (a, ba) in enumerate(boxes) for b, bb in boxes[i + 1 :] if overlaps(ba, bb, margin=0.0)]


def screen_extent(viewer, key, frame=None) -> np.ndarray:
    """(x0, x1, y0, y1) display pixels of a skeleton's drawn body now."""
    renderer = viewer.renderer
    skeleton = viewer.scene.skeleton(key)
    points = drawn_centres(renderer.skeletons[key].mesh)[skeleton.body]
    xy = to_display(renderer.plotter.renderer, renderer.plotter.window_size, points)
    return np.array([xy[:, 0].min(), xy[:, 0].max(), xy[:, 1].min(), xy[:, 1].max()])


def show(viewer, result):
    viewer.set_result(result)
    viewer.renderer.plotter.render()


# ----- slow motion ------------------------------------------------------------------------------
@needs_gl
def test_quarter_speed_draws_poses_between_the_frames(viewer, result):
    """Ticks of 15 ms at 0.25× and 100 fps move a quarter of a frame or so: every tick a new pose."""
    viewer.playback.set_frame(10)
    viewer.playback.play()
    viewer.transport.ticker.timer.stop()  # the test is the clock
    drawn = []
    for _ in range(12):
        viewer.playback.advance(0.012)
        drawn.append(drawn_centres(viewer.renderer.skeletons["la"].mesh))
    viewer.playback.pause()
    assert viewer.frame() <= 14  # a few frames passed ...
    assert all(not np.allclose(a, b) for a, b in zip(drawn, drawn[1:]))  # ... and every tick drew a new pose
    position = viewer.renderer.position
    assert position != int(position)
    expected = viewer.scene.positions_at(position, ["la"])["la"]  # slerp per joint (test_pose_interpolation)
    np.testing.assert_allclose(drawn[-1], expected, atol=1e-9)
    viewer.transport.step_button.click()  # a step lands on a whole frame again, as recorded
    assert viewer.renderer.position == viewer.frame()


# ----- many sources -----------------------------------------------------------------------------
@needs_gl
def test_thirty_sources_stand_in_a_grid_and_no_labels_overlap(viewer, crowd):
    show(viewer, crowd)
    assert viewer.view.arrangement == "auto" and viewer.scene.placed_arrangement == "grid"
    assert viewer.options.arrangement_box.currentData() == "auto"
    assert overlapping_labels(viewer) == []
    shown = label_boxes(viewer)
    assert {"la", "na"} <= set(shown) and len(shown) >= 20  # most labels show; the rest wait for the pointer
    viewer.options.arrangement_box.setCurrentIndex(
        viewer.options.arrangement_box.findData("row")
    )  # the user wants a row
    viewer.renderer.plotter.render()
    assert viewer.scene.placed_arrangement == "row"
    assert overlapping_labels(viewer) == []  # thirty labels in a row: some wait, none overlap
    hidden = sorted(set(viewer.renderer.skeletons) - set(label_boxes(viewer)))
    assert hidden
    index = viewer.scene.skeleton(hidden[0]).index
    viewer.view.focus_recording(index)  # pointing at it (see the focus tests) shows its label first
    viewer.renderer.plotter.render()
    assert hidden[0] in label_boxes(viewer) and overlapping_labels(viewer) == []


@needs_gl
def test_bandai_walk_is_thirty_readable_bodies(viewer, walk):
    viewer.resize(1000, 450)
    show(viewer, walk)
    scene = viewer.scene
    assert scene.in_place and scene.placed_arrangement == "grid"
    source = scene.sources[0]
    assert 0 not in source.body  # the reference root on the floor is no joint of the body ...
    assert not any((b == [0, 1]).all() for b in source.bones)  # ... and its line to the hips no bone
    height = viewer.renderer.plotter.window_size[1]
    for skeleton in scene.sources:
        x0, x1, y0, y1 = screen_extent(viewer, skeleton.key)
        assert y1 - y0 > 0.07 * height, (skeleton.key, y1 - y0)  # a body a coach can read, not a speck
    assert overlapping_labels(viewer) == []
    # the performers face where they walk: the front camera sees them from the front
    hips = source.pose.positions[:, 1]
    walked = hips[-1] - hips[0]
    assert walked @ scene.facing > 0.9 * np.linalg.norm(walked[[0, 2]])


# ----- the side camera --------------------------------------------------------------------------
@needs_gl
def test_the_side_camera_shows_every_source_in_profile_side_by_side(viewer, result):
    next(b for b in viewer.options.camera_buttons.buttons() if b.text() == "Side").click()
    viewer.renderer.plotter.render()
    keys = [s.key for s in viewer.scene.sources] + [t.key for t in viewer.scene.templates if t.visible]
    extents = {k: screen_extent(viewer, k) for k in keys}
    for i, a in enumerate(keys):
        for b in keys[i + 1 :]:
            ea, eb = extents[a], extents[b]
            assert ea[1] < eb[0] or eb[1] < ea[0], (a, b, ea, eb)  # apart across the picture
    next(b for b in viewer.options.camera_buttons.buttons() if b.text() == "Front").click()
    assert not viewer.scene.profile


# ----- focus ------------------------------------------------------------------------------------
def widget_point(viewer, key) -> QPoint:
    """Where on the 3D widget a skeleton's body is drawn (its middle joint)."""
    renderer = viewer.renderer
    skeleton = viewer.scene.skeleton(key)
    points = drawn_centres(renderer.skeletons[key].mesh)[skeleton.body]
    x, y = to_display(
        renderer.plotter.renderer, renderer.plotter.window_size, points[len(points) // 2 : len(points) // 2 + 1]
    )[0]
    ratio = renderer.plotter.devicePixelRatioF()
    return QPoint(int(round(x / ratio)), int(round((renderer.plotter.window_size[1] - 1 - y) / ratio)))


def move(qtbot, plotter, point: QPoint) -> None:
    qtbot.mouseMove(plotter, point)
    qtbot.wait(20)  # the native window's events arrive through the event loop


def click(qtbot, plotter, point: QPoint) -> None:
    qtbot.mouseClick(plotter, Qt.LeftButton, pos=point)
    qtbot.wait(20)


def empty_floor_point(viewer) -> QPoint:
    return QPoint(5, viewer.renderer.plotter.height() - 5)


@needs_gl
def test_pointing_at_a_skeleton_focuses_its_recording_and_a_click_keeps_it(viewer, qtbot):
    plotter = viewer.renderer.plotter
    move(qtbot, plotter, empty_floor_point(viewer))
    move(qtbot, plotter, widget_point(viewer, "X3"))
    assert viewer.view.focus == 2  # X3 is recording index 2, as in the plots and the flags
    actors = viewer.renderer.skeletons
    assert actors["X3"].bones_actor.prop.color.float_rgb == pytest.approx(rgb(recording_color(2)))
    assert actors["X3"].bones_actor.prop.opacity == 1.0
    assert actors["X1"].bones_actor.prop.opacity < 0.3 and actors["X1"].emphasis == "dimmed"
    move(qtbot, plotter, empty_floor_point(viewer))
    assert viewer.view.focus is None and actors["X1"].emphasis == "normal"
    click(qtbot, plotter, widget_point(viewer, "X2"))
    move(qtbot, plotter, empty_floor_point(viewer))
    assert viewer.view.focus == 1  # the click keeps it when the pointer leaves
    viewer.view.set_solo(True)
    assert [k for k, a in actors.items() if a.bones_actor.GetVisibility()] == ["X2", "la", "na"]
    viewer.view.set_solo(False)
    click(qtbot, plotter, empty_floor_point(viewer))
    assert viewer.view.focus is None
    assert all(a.bones_actor.GetVisibility() for a in actors.values() if a.skeleton.visible)


@needs_gl
def test_a_focus_set_elsewhere_shows_in_3d_and_survives_a_hover(viewer, qtbot):
    viewer.view.focus_recording(3)  # e.g. a click on X4's curve in the plots
    assert viewer.renderer.skeletons["X4"].emphasis == "focused"
    plotter = viewer.renderer.plotter
    move(qtbot, plotter, empty_floor_point(viewer))
    assert viewer.view.focus == 3
    move(qtbot, plotter, widget_point(viewer, "X1"))
    assert viewer.view.focus == 0
    move(qtbot, plotter, empty_floor_point(viewer))
    assert viewer.view.focus == 3  # back to where it was


# ----- the four templates ----------------------------------------------------------------------
@needs_gl
def test_any_two_of_the_four_templates_one_click_away_with_3d_colours(viewer, result):
    if "la-rot" not in getattr(result, "rotation_motion", {}):
        pytest.skip("this result has no rotation-space templates")
    box = viewer.options.template_box
    model = box.model()
    assert all(model.item(i).isEnabled() for i in range(box.count()))  # LA-rot and NA-rot come with every result
    box.setCurrentIndex(box.findText("LA-rot and NA-rot side by side"))  # one click
    assert viewer.view.templates == ("la-rot", "na-rot")
    assert [t.key for t in viewer.scene.templates if t.visible] == ["la-rot", "na-rot"]
    legend = [a.GetInput() for a in viewer.renderer.legend_actors if a.GetVisibility()]
    assert legend[:2] == [viewer.scene.skeleton("la-rot").legend_label, viewer.scene.skeleton("na-rot").legend_label]
    la_rot = viewer.scene.skeleton("la-rot")
    np.testing.assert_allclose(
        drawn_centres(viewer.renderer.skeletons["la-rot"].mesh), la_rot.positions(viewer.frame()), atol=1e-9
    )
    for text, keys in (
        ("LA and NA-rot side by side", ["la", "na-rot"]),
        ("NA and LA-rot side by side", ["na", "la-rot"]),
        ("LA and LA-rot side by side", ["la", "la-rot"]),
        ("NA and NA-rot side by side", ["na", "na-rot"]),
    ):
        box.setCurrentIndex(box.findText(text))
        assert [t.key for t in viewer.scene.templates if t.visible] == keys
    box.setCurrentIndex(box.findText("LA-rot | NA-rot in two views"))
    assert viewer.renderer.left_template == "la-rot" and viewer.renderer.split_renderer is not None
    viewer.options.colour_box.setCurrentIndex(viewer.options.colour_box.findData("frame"))
    assert viewer.scene.deviation_in_3d and "3D" in viewer.renderer.scalar_bar.GetTitle()
    frame = viewer.frame()
    values = np.asarray(viewer.renderer.skeletons["na-rot"].mesh.joints_mesh.point_data["deviation"])
    per_point = values.reshape(viewer.scene.skeleton("na-rot").pose.positions.shape[1], -1)[:, 0]
    joints = viewer.scene.skeleton("na-rot").pose.joint_count
    np.testing.assert_allclose(per_point[:joints], result.pose_errors["na-rot"].aligned.geodesic_per_frame[frame])

"""The Qt-free scene model of the 3D review: arrangement, placement, visibility, deviation."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from mocap_studio.core.kinematics import forward_kinematics
from mocap_studio.render.palette import NO_VALUE_COLOR, deviation_colors, rgb
from mocap_studio.review.scene import ReviewScene, estimate_facing
from support.review_synthetic import footprints_overlap, overlapping_pairs, synthetic_recordings, synthetic_result


@pytest.fixture(scope="module")
def result():
    return synthetic_result(count=5, frames=30)


@pytest.mark.parametrize("arrangement", ["row", "arc"])
def test_no_two_skeletons_overlap_and_templates_stand_in_front(result, arrangement):
    scene = ReviewScene.from_result(result, arrangement=arrangement)
    assert [s.label for s in scene.sources] == ["X1", "X2", "X3", "X4", "X5"]
    assert [s.key for s in scene.templates] == ["la", "na"]
    assert overlapping_pairs(scene) == []
    behind = max(scene.footprint(s).forward[1] for s in scene.sources)
    front = min(scene.footprint(s).forward[0] for s in scene.templates)
    assert behind < front  # every source is farther from the front camera than every template
    low, _ = scene.bounds()
    assert low[1] == pytest.approx(0.0)  # the lowest point of the take touches the floor


def test_row_runs_left_to_right_on_the_front_camera(result):
    scene = ReviewScene.from_result(result)
    across = [scene.footprint(s).centre[0] for s in scene.sources]
    assert across == sorted(across)


def test_positions_are_forward_kinematics_plus_the_offset(result):
    scene = ReviewScene.from_result(result)
    for skeleton, recording in [(scene.sources[2], result.sources[2]), (scene.skeleton("na"), result.template("na"))]:
        fk = forward_kinematics(recording.skeleton, recording.motion)
        for frame in (0, 13, 29):
            np.testing.assert_allclose(skeleton.positions(frame), fk.positions[frame] + skeleton.offset)
    # an offset is a rigid translation: bone lengths are those of the skeleton
    placed = scene.sources[0].positions(7)
    bones = scene.sources[0].pose.bones
    unplaced = scene.sources[0].pose.positions[7]
    np.testing.assert_allclose(
        np.linalg.norm(placed[bones[:, 1]] - placed[bones[:, 0]], axis=1),
        np.linalg.norm(unplaced[bones[:, 1]] - unplaced[bones[:, 0]], axis=1),
    )


def test_facing_follows_the_hips():
    recordings = synthetic_recordings(2, 10, noisy_joint=None)
    assert np.allclose(estimate_facing([forward_kinematics(r.skeleton, r.motion) for r in recordings]), [0, 0, 1])
    # turn everyone by 90° about the vertical: the performers now face +X
    turned = [r.with_motion(r.motion.copy()) for r in recordings]
    for r in turned:
        r.motion[:, r.skeleton.channel_index("Hips.Ry")] = 90.0
    facing = estimate_facing([forward_kinematics(r.skeleton, r.motion) for r in turned])
    np.testing.assert_allclose(facing, [1, 0, 0], atol=1e-9)


def test_hiding_a_source_only_hides_that_one(result):
    scene = ReviewScene.from_result(result)
    scene.set_visible("X2", False)
    assert [s.visible for s in scene.sources] == [True, False, True, True, True]
    assert all(t.visible for t in scene.templates)


def brute_force_deviation(template, sources, joint_channels, frame):
    """Angle between unit vectors, mean over channels and recordings: an independent oracle."""
    total = []
    for source in sources:
        for column in joint_channels:
            a = np.radians(template.motion[frame, column])
            b = np.radians(source.motion[frame, column])
            total.append(np.degrees(np.abs(np.angle(np.exp(1j * a) / np.exp(1j * b)))))
    return float(np.mean(total))


def angles_scene(result) -> ReviewScene:
    """The scene of a result without 3D measures: its colours are docs/method.md §8 angles."""
    return ReviewScene(list(result.sources), {m: result.template(m) for m in result.methods})


def test_joint_deviation_matches_an_independent_computation(result):
    scene = angles_scene(result)
    assert not scene.deviation_in_3d
    template = result.template("la")
    skeleton = template.skeleton
    for joint_name in ("LeftForearm", "RightThigh", "Neck"):
        j = skeleton.joint_index(joint_name)
        columns = [skeleton.channel_index(f"{joint_name}.{c}") for c in ("Rx", "Ry", "Rz")]
        for frame in (0, 17):
            expected = brute_force_deviation(template, result.sources, columns, frame)
            assert scene.joint_deviation("la", frame)[j] == pytest.approx(expected, abs=1e-9)
    overall = scene.joint_deviation("la")
    assert overall[skeleton.joint_index("Neck")] == pytest.approx(
        np.mean([scene.joint_deviation("la", f)[skeleton.joint_index("Neck")] for f in range(scene.frames)])
    )
    assert np.isnan(overall[len(skeleton.joints) :]).all()  # End Sites have no channels


@pytest.mark.parametrize("noisy", ["LeftForearm", "RightThigh"])
@pytest.mark.parametrize("measures", ["3d", "angles"])
def test_worst_joint_is_the_one_the_data_makes_worst(noisy, measures):
    result = synthetic_result(count=5, frames=30, noisy_joint=noisy, seed=3)
    scene = ReviewScene.from_result(result) if measures == "3d" else angles_scene(result)
    assert scene.deviation_in_3d == (measures == "3d" and bool(getattr(result, "pose_errors", None)))
    for method in ("la", "na"):
        values = scene.joint_deviation(method)
        assert scene.skeleton(method).pose.names[int(np.nanargmax(values))] == noisy
        colours = deviation_colors(values, scene.deviation_range("overall"))
        brightest = np.argmax(colours.sum(axis=1) * np.isfinite(values))  # plasma: high = bright yellow
        assert scene.skeleton(method).pose.names[brightest] == noisy


def test_colour_scale_is_shared_by_both_templates_and_all_frames(result):
    scene = angles_scene(result)
    low, high = scene.deviation_range("frame")
    every = np.concatenate([scene.joint_deviation_curves(m).ravel() for m in ("la", "na")])
    every = every[np.isfinite(every)]
    assert low == 0.0 and high == pytest.approx(np.sort(every)[int(round(0.99 * (len(every) - 1)))], rel=0.05)
    assert (every > high).mean() <= 0.011  # only the top 1 % saturates
    overall = np.concatenate([scene.joint_deviation(m) for m in ("la", "na")])
    assert scene.deviation_range("overall")[1] == pytest.approx(np.nanmax(overall))
    colours = deviation_colors(np.array([0.0, high, np.nan]), (low, high))
    assert tuple(colours[2]) == rgb(NO_VALUE_COLOR)
    assert not np.allclose(colours[0], colours[1])


def test_replace_template_keeps_its_place_and_updates_deviation(result):
    scene = angles_scene(result)
    before = scene.skeleton("la").offset.copy()
    deviation_before = scene.joint_deviation("la").copy()
    edited = result.template("la")
    column = edited.skeleton.channel_index("Neck.Rx")
    edited = edited.with_motion(edited.motion.copy())
    edited.motion[:, column] += 90.0
    scene.replace_template("la", edited)
    np.testing.assert_array_equal(scene.skeleton("la").offset, before)
    neck = edited.skeleton.joint_index("Neck")
    assert scene.joint_deviation("la")[neck] > deviation_before[neck] + 20
    with pytest.raises(ValueError):
        scene.replace_template("la", edited.with_motion(edited.motion[:10]))


def test_3d_colours_are_each_templates_geodesic_error_by_its_natural_measure(result):
    """docs/method.md §13 drives the colours where the result measured its templates: per frame and joint,
    plain for LA, aligned for NA, End Sites without a value; the rotation-space templates too."""
    if not getattr(result, "pose_errors", None):
        pytest.skip("this result has no 3D measures")
    from mocap_studio.review.scene import available_templates

    scene = ReviewScene.from_result(result, methods=available_templates(result))
    assert [t.key for t in scene.templates] == ["la", "na", "la-rot", "na-rot"] and scene.deviation_in_3d
    for method, measure in (("la", "plain"), ("na", "aligned"), ("la-rot", "plain"), ("na-rot", "aligned")):
        expected = getattr(result.pose_errors[method], measure).geodesic_per_frame
        curves = scene.joint_deviation_curves(method)
        joints = scene.skeleton(method).pose.joint_count
        np.testing.assert_array_equal(curves[:, :joints], expected)
        assert np.isnan(curves[:, joints:]).all()
    scene.replace_template("la", result.template("la"))  # not measured again: no stale 3D colours
    assert not scene.deviation_in_3d


def test_scene_needs_one_time_axis():
    a, b = synthetic_recordings(2, 20)
    with pytest.raises(ValueError, match="time axis"):
        ReviewScene([a, b.with_motion(b.motion[:10])], {})


@pytest.mark.slow
def test_review_models_do_not_load_qt_or_vtk():
    code = (
        "import sys, mocap_studio.review.scene, mocap_studio.review.playback, mocap_studio.review.view_state,"
        " mocap_studio.review.camera, mocap_studio.render.palette;"
        "bad = [m for m in ('PySide6', 'pyqtgraph', 'pyvistaqt', 'vtk', 'pyvista') if m in sys.modules];"
        "print(bad); sys.exit(1 if bad else 0)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_overlaid_templates_share_one_spot_and_keep_their_labels_apart(result):
    scene = ReviewScene.from_result(result, overlay_templates=True)
    la, na = scene.skeleton("la"), scene.skeleton("na")
    np.testing.assert_allclose(la.offset, na.offset, atol=1e-9)  # the same frame: differences are real
    assert footprints_overlap(scene.footprint(la), scene.footprint(na))
    assert overlapping_pairs(scene) == []  # the overlap of the two templates is the point
    assert (la.label_align, na.label_align) == ("right", "left")  # the two labels sit side by side
    scene.set_layout(overlay_templates=False)
    assert ("la", "na") not in overlapping_pairs(scene) and overlapping_pairs(scene) == []


def test_one_shown_template_stands_in_the_middle_and_sources_do_not_move(result):
    scene = ReviewScene.from_result(result)
    scene.set_visible("la", False)
    scene.place()
    assert scene.footprint(scene.skeleton("na")).centre[0] == pytest.approx(0.0, abs=1e-9)
    assert overlapping_pairs(scene) == []
    before = [s.offset.copy() for s in scene.skeletons]
    scene.set_visible("X1", False)
    scene.place()
    for offset, skeleton in zip(before, scene.skeletons):
        np.testing.assert_array_equal(skeleton.offset, offset)


def test_switching_to_an_arc_keeps_everyone_apart(result):
    scene = ReviewScene.from_result(result)
    row = [scene.footprint(s).centre for s in scene.sources]
    scene.set_layout(arrangement="arc")
    arc = [scene.footprint(s).centre for s in scene.sources]
    assert overlapping_pairs(scene) == [] and not np.allclose(row, arc)
    with pytest.raises(ValueError):
        scene.set_layout(arrangement="circle")

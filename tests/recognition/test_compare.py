"""Master–student comparison: DTW alignment, per-joint deviation, moments; the compare command."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mocap_studio.cli.main import main
from mocap_studio.core.bvh import write_bvh
from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.preprocessing import resample_motion
from mocap_studio.core.recording import Recording
from mocap_studio.recognition.compare import align_to_template, compare_recordings, rotation_angle
from support.recognition_sets import kick, legs_skeleton


def test_a_recording_against_itself_deviates_nowhere():
    rec = kick()
    c = compare_recordings(rec, rec, joints="all")
    np.testing.assert_array_equal(c.warp, np.arange(rec.frames))
    np.testing.assert_allclose(c.deviation, 0.0, atol=1e-5)
    assert c.alignment_distance == pytest.approx(0.0, abs=1e-12)


def test_a_slower_performance_aligns_back_onto_the_template():
    template = kick(100)
    slower = template.with_motion(resample_motion(template.motion, 160))  # same poses, 1.6× slower
    c = compare_recordings(template, slower, joints="all")
    assert np.all(np.diff(c.warp) >= 0) and c.warp[0] == 0 and c.warp[-1] == 99
    # nearest-neighbour resampling repeats template frames: alignment finds the exact ones
    np.testing.assert_allclose(c.deviation, 0.0, atol=1e-5)


def test_a_knee_error_is_found_where_and_when_it_happens():
    # The standing knee stays straight in the template, so no re-timing can hide a bend of it:
    # the deviation there is exactly the bend.
    template = kick(120)
    student = template.motion.copy()
    knee = template.skeleton.channel_index("RightLeg.Rx")
    student[50:70, knee] += 35.0
    c = compare_recordings(template, template.with_motion(student), joints="all")
    name, mean = c.ranking()[0]
    assert name == "RightLeg" and mean == pytest.approx(35.0 * 20 / 120, abs=0.5)
    column = c.joints.index("RightLeg")
    np.testing.assert_allclose(c.deviation[50:70, column], 35.0, atol=1e-6)
    assert all(v < 1.0 for n, v in c.ranking()[1:])  # nothing else deviates
    first = c.moments[0]
    assert 50 <= first.frame < 70 and first.joint == "RightLeg"
    assert first.time == pytest.approx(first.frame * 0.01)
    # moments are separate events: no two closer than the separation
    frames = sorted(m.frame for m in c.moments)
    assert all(b - a >= 25 for a, b in zip(frames, frames[1:]))


def test_facing_another_wall_is_not_a_fault_but_turning_during_the_kick_is():
    template = kick(120)
    yaw = template.skeleton.channel_index("Hips.Ry")  # Hips.Rz = 0, so Ry adds a turn about Y
    turned = template.motion.copy()
    turned[:, yaw] += 70.0
    c = compare_recordings(template, template.with_motion(turned))
    assert c.root == "Hips"
    np.testing.assert_allclose(c.root_deviation, 0.0, atol=1e-5)
    turning = template.motion.copy()
    turning[60:, yaw] += 40.0
    c = compare_recordings(template, template.with_motion(turning))
    assert c.root_deviation[:20].max() < 1e-5 and c.root_deviation[80:].min() == pytest.approx(40.0, abs=1e-5)
    assert "Hips" not in [n for n, _ in c.ranking()]  # the body's orientation is not a joint angle


def test_rotation_angle_and_warp_helpers():
    from mocap_studio.core.kinematics import axis_rotation

    a = axis_rotation("X", np.array([10.0, 0.0]))
    b = axis_rotation("X", np.array([50.0, 0.0])) @ axis_rotation("Z", np.array([0.0, 30.0]))
    np.testing.assert_allclose(rotation_angle(a, b), [40.0, 30.0], atol=1e-9)


def test_alignment_against_brute_force_on_small_sequences():
    rng = np.random.default_rng(5)
    for n, m in ((4, 6), (6, 4), (5, 5), (3, 7)):
        x, y = rng.normal(size=(n, 2)), rng.normal(size=(m, 2))
        warp, cost = align_to_template(x, y)
        max_step = max(2, -(-(m - 1) // (n - 1)))
        best = np.inf
        for steps in np.ndindex(*([max_step + 1] * (n - 1))):  # every admissible warp
            w = np.concatenate([[0], np.cumsum(steps)])
            if w[-1] == m - 1:
                best = min(best, np.linalg.norm(x - y[w], axis=1).sum())
        assert cost.sum() == pytest.approx(best)
        assert warp[0] == 0 and warp[-1] == m - 1 and np.all(np.diff(warp) >= 0)


def test_different_skeletons_are_refused_with_the_difference():
    rec = kick()
    other = Recording(legs_skeleton(with_arm=False), 0.01, np.zeros((10, legs_skeleton(False).channel_count)))
    with pytest.raises(MocapInputError, match="cannot compare"):
        compare_recordings(rec, other)


def test_compare_command_text_and_json(tmp_path, capsys):
    template = kick(100)
    student = template.motion.copy()
    student[40:60, template.skeleton.channel_index("RightLeg.Rx")] += 30.0
    write_bvh(template, tmp_path / "master.bvh")
    write_bvh(template.with_motion(student), tmp_path / "student.bvh")
    assert main(["compare", str(tmp_path / "master.bvh"), str(tmp_path / "student.bvh"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["joints"][0]["joint"] == "RightLeg"
    assert set(data) >= {"template", "recording", "frames", "joints", "moments", "over_time", "warp", "root"}
    assert len(data["over_time"]) == data["frames"] == 100
    assert main(["compare", str(tmp_path / "master.bvh"), str(tmp_path / "student.bvh")]) == 0
    text = capsys.readouterr().out
    assert "RightLeg" in text.splitlines()[5] and "Moments of largest deviation" in text


def test_compare_command_bad_input_is_one_line(tmp_path, capsys):
    (tmp_path / "bad.bvh").write_text("HIERARCHY\nROOT Hips\n{\n")
    write_bvh(kick(20), tmp_path / "ok.bvh")
    assert main(["compare", str(tmp_path / "ok.bvh"), str(tmp_path / "bad.bvh")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mocap-studio: error:") and "bad.bvh" in err and err.count("\n") == 1
    assert main(["compare", str(tmp_path / "ok.bvh"), str(tmp_path / "missing.bvh")]) == 2
    assert "no such file" in capsys.readouterr().err


@pytest.mark.parametrize(
    "template_group, student_group, kicking_leg",
    [("yoko_geri_right", "mae_geri_right", "Right"), ("mae_geri_right", "mae_geri_left", "Left")],
)
def test_real_kicks_of_different_classes_rank_the_kicking_leg_first(
    real_session1, tmp_path, capsys, template_group, student_group, kicking_leg
):
    """A master's LA template of one kick against a recording of another kick."""
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.results import AveragingParameters

    result = average_group(
        load_group(real_session1 / template_group), AveragingParameters(methods=("la",), channel_set="paper16")
    )
    write_bvh(result.template("la"), tmp_path / "template.bvh")
    for sample in (1, 4):
        student = real_session1 / student_group / f"sample{sample}.bvh"
        assert main(["compare", str(tmp_path / "template.bvh"), str(student), "--json"]) == 0
        ranking = [j["joint"] for j in json.loads(capsys.readouterr().out)["joints"]]
        assert ranking[0] in (f"{kicking_leg}Thigh", f"{kicking_leg}Leg"), ranking[:4]


def test_compare_scene_places_the_figures_apart_and_follows_the_warp():
    from mocap_studio.recognition.compare_scene import CompareScene

    template = kick(100)
    slower = template.with_motion(resample_motion(template.motion, 150))
    for view in ("front", "side"):
        scene = CompareScene.build(template, slower, view=view)
        for frame in (0, 75, 149):
            t, s = scene.template_points(frame), scene.student_points(frame)
            assert t[:, 0].max() < s[:, 0].min()  # template on the left, never overlapping
            # the same pose at aligned frames: the two drawings differ by a shift only
            np.testing.assert_allclose(t - t.mean(axis=0), s - s.mean(axis=0), atol=1e-6)
        low, high = scene.bounds()
        assert low[1] == pytest.approx(0.0)  # feet on the floor line


@pytest.mark.slow
def test_recognition_core_does_not_load_qt():
    import subprocess
    import sys

    code = (
        "import sys, mocap_studio.recognition.classifier, mocap_studio.recognition.compare, "
        "mocap_studio.recognition.compare_scene, mocap_studio.cli.classify, mocap_studio.cli.compare; "
        "sys.exit(1 if any(m.startswith(('PySide6', 'pyqtgraph', 'pyvistaqt')) for m in sys.modules) else 0)"
    )
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0

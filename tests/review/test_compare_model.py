"""The Compare page's model without Qt: what is compared, the pair on screen, the viewpoint, the
joint picked, what the page says, and which of two alignments in flight is shown."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.bvh import write_bvh
from mocap_studio.core.recording import Recording
from mocap_studio.recognition.compare_scene import Viewpoint
from mocap_studio.review.compare_model import CompareModel, CompareSide
from support.background import HeldBackground
from support.recognition_sets import kick, legs_skeleton


@pytest.fixture(scope="module")
def pair():
    template = kick(80)
    student = template.motion.copy()
    student[20:50, template.skeleton.channel_index("RightLeg.Rx")] += 40.0
    return template, template.with_motion(student)


def test_a_pair_is_aligned_and_shown_from_its_first_frame(pair):
    model = CompareModel()
    model.playback.set_time_axis(200, 0.01)
    model.playback.set_frame(150)
    seen = []
    model.events.scene.connect(lambda scene: seen.append((scene, model.template_name, model.status)))
    model.compare(*pair, template_name="master", recording_name="student")
    scene = model.scene
    assert seen == [(scene, "master", "")]  # the names are in place when the scene is announced
    assert (model.recording_name, model.method) == ("student", "la")
    assert scene.comparison.ranking()[0][0] == "RightLeg"
    assert (model.playback.frames, model.playback.frame) == (scene.frames, 0)


def test_two_files_chosen_are_read_and_compared(pair, tmp_path):
    model = CompareModel()
    paths = tmp_path / "master.bvh", tmp_path / "student.bvh"
    for path, recording in zip(paths, pair):
        write_bvh(recording, path)
    model.choose_file(CompareSide.TEMPLATE, paths[0])
    assert model.scene is None and model.template_file == paths[0]
    model.choose_file("recording", paths[1])
    assert (model.template_name, model.recording_name) == ("master", "student")
    np.testing.assert_allclose(model.scene.recording.motion, pair[1].motion, atol=1e-4)
    with pytest.raises(ValueError, match="side must be one of template, recording"):
        model.choose_file("student", paths[1])


def test_a_pair_that_cannot_be_aligned_is_said_and_the_shown_one_stays(pair):
    model = CompareModel()
    model.compare(*pair)
    shown = model.scene
    other = Recording(legs_skeleton(with_arm=False), 0.01, np.zeros((10, legs_skeleton(False).channel_count)))
    model.compare(pair[0], other)
    assert "cannot compare" in model.status and model.scene is shown


def test_the_latest_alignment_wins_and_says_so_while_it_runs(pair):
    model, background = CompareModel(), HeldBackground()
    model.set_background(background)
    model.compare(*pair, recording_name="first")
    model.compare(*pair, recording_name="second")
    assert model.status == "Aligning…" and len(background.jobs) == 2
    background.answer(1)
    assert model.recording_name == "second" and model.status == ""
    background.answer(0)  # the earlier request answers late: not shown
    assert model.recording_name == "second"


def test_the_viewpoint_and_the_joint_picked(pair):
    model = CompareModel()
    model.compare(*pair)
    front = model.scene.placed_student(10).copy()
    model.set_viewpoint(Viewpoint.SIDE)
    assert model.scene.view is Viewpoint.SIDE
    model.compare(*pair)
    assert model.scene.view is Viewpoint.SIDE  # a new pair is seen from where the page looks
    with pytest.raises(ValueError, match="viewpoint must be one of front, side"):
        model.set_viewpoint("below")
    model.select_joint("RightLeg")
    assert model.joint == "RightLeg" and front.shape == model.scene.placed_student(10).shape

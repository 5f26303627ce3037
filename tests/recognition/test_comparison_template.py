"""The template a recognised recording is shown beside: which members, its name, and the cache."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.engine import average_group
from mocap_studio.core.results import AveragingParameters
from mocap_studio.recognition.classifier import PAPER_OPTIONS, run_recognition, with_method
from mocap_studio.recognition.comparison_template import ComparisonTemplates
from support.recognition_sets import synthetic_set


@pytest.fixture(scope="module")
def sets(tmp_path_factory):
    base = tmp_path_factory.mktemp("pairs")
    return synthetic_set(base / "a", 1), synthetic_set(base / "b", 2, scale=0.9)


@pytest.fixture(scope="module")
def loo_run(sets):
    return run_recognition(sets[0], options=with_method(PAPER_OPTIONS, "na"))


def expected_template(recordings, method):
    """The definition: the engine's average of exactly those recordings, every joint."""
    return average_group(list(recordings), AveragingParameters(methods=(method,))).template(method)


@pytest.mark.slow
def test_leave_one_out_shows_the_own_class_averaged_without_the_recording(loo_run):
    item = loo_run.train.items[0]
    others = [m for m in loo_run.train.of_class(item.label) if m.file != item.file]
    pair = ComparisonTemplates().pair(loo_run, item.file, item.label)
    assert pair.recording is item.recording and pair.recording_name == item.file and pair.method == "na"
    assert pair.template_name == f"{item.label} NA template ({len(others)} recordings without it)"
    wanted = expected_template([m.recording for m in others], "na")
    np.testing.assert_allclose(pair.template.motion, wanted.motion)
    assert pair.template.skeleton.channel_names == item.recording.skeleton.channel_names  # the whole body


def test_beside_another_class_every_member_of_that_class_counts(loo_run):
    item = loo_run.train.items[0]
    other = next(c for c in loo_run.train.classes if c != item.label)
    pair = ComparisonTemplates().pair(loo_run, item.file, other)
    members = loo_run.train.of_class(other)
    assert pair.template_name == f"{other} NA template ({len(members)} recordings)"
    np.testing.assert_allclose(pair.template.motion, expected_template([m.recording for m in members], "na").motion)


def test_cross_set_uses_the_training_class(sets):
    run = run_recognition(sets[0], test_root=sets[1], options=PAPER_OPTIONS)
    item = run.test.items[0]
    pair = ComparisonTemplates().pair(run, item.file, item.label)
    members = run.train.of_class(item.label)
    assert pair.recording is item.recording
    assert pair.template_name == f"{item.label} LA template ({len(members)} recordings)"  # nothing left out
    np.testing.assert_allclose(pair.template.motion, expected_template([m.recording for m in members], "la").motion)


def test_templates_are_built_once_per_method_and_members(loo_run, monkeypatch):
    import mocap_studio.recognition.comparison_template as module

    built = []
    original = module.full_template
    monkeypatch.setattr(
        module,
        "full_template",
        lambda members, method, label, base: built.append(label) or original(members, method, label, base),
    )
    templates = ComparisonTemplates()
    item = loo_run.train.items[0]
    first = templates.pair(loo_run, item.file, item.label)
    again = templates.pair(loo_run, item.file, item.label)
    assert again.template is first.template and built == [item.label] and len(templates) == 1
    sibling = next(m for m in loo_run.train.of_class(item.label) if m.file != item.file)
    templates.pair(loo_run, sibling.file, item.label)  # other members: another template
    assert len(templates) == 2 and built == [item.label, item.label]


def test_an_unknown_recording_is_a_key_error(loo_run):
    with pytest.raises(KeyError):
        ComparisonTemplates().pair(loo_run, "nowhere.bvh", loo_run.train.classes[0])


@pytest.mark.slow
def test_heading_frame_features_show_the_members_turned_to_face_one_way(sets):
    """The classifier turned them before averaging (``legs``, ``body``); so does the template shown."""
    from mocap_studio.recognition.facing import face_forward
    from mocap_studio.recognition.options import feature_set

    run = run_recognition(sets[0], options=feature_set("legs"))
    item = run.train.items[0]
    others = [m for m in run.train.of_class(item.label) if m.file != item.file]
    pair = ComparisonTemplates().pair(run, item.file, item.label)
    wanted = expected_template([face_forward(m.recording, m.roles) for m in others], "la")
    np.testing.assert_allclose(pair.template.motion, wanted.motion)
    unturned = expected_template([m.recording for m in others], "la")
    assert not np.allclose(pair.template.motion, unturned.motion)  # the turn mattered for these recordings
    np.testing.assert_allclose(pair.recording.motion, face_forward(item.recording, item.roles).motion)  # as they face
    assert not np.allclose(pair.recording.motion, item.recording.motion)
    paper = run_recognition(sets[0])
    assert ComparisonTemplates().pair(paper, item.file, item.label).recording is paper.item(item.file).recording


def test_a_single_recording_template_is_the_recording_and_says_so(sets):
    run = run_recognition(sets[0], test_root=sets[1], options=feature_set_knn())
    item = run.test.items[0]
    nearest = run.evaluation.items[0].templates[item.label]
    pair = ComparisonTemplates().pair(run, item.file, item.label)
    assert pair.template is nearest.members[0].recording
    assert pair.template_name == f"{item.label}: the recording {nearest.members[0].file}"


def feature_set_knn():
    from mocap_studio.recognition.options import feature_set

    return feature_set("paper", templates="knn")

"""What the Recognition tab asks for, without a screen: settings → options and runs, a single
recording classified against the training set, and the roles editor's model."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.errors import MocapInputError
from mocap_studio.recognition import protocols
from mocap_studio.recognition.classifier import Recogniser, load_labelled_set
from mocap_studio.recognition.options import (
    FEATURE_SET_LABELS,
    FEATURE_SETS,
    TEMPLATE_MODE_LABELS,
    TEMPLATE_MODES,
    feature_set,
)
from mocap_studio.recognition.role_editing import RoleEditing, training_skeleton
from mocap_studio.recognition.roles import read_roles_file, resolve_roles
from mocap_studio.recognition.settings import Recognisers, RecognitionSettings
from mocap_studio.recognition.templates import TemplateCache
from support.recognition_sets import synthetic_set


@pytest.fixture(scope="module")
def sets(tmp_path_factory):
    base = tmp_path_factory.mktemp("tab")
    return synthetic_set(base / "a", 1), synthetic_set(base / "b", 2, scale=0.9)


def test_every_feature_set_and_mode_has_a_label_for_the_form():
    assert list(FEATURE_SET_LABELS) == list(FEATURE_SETS)
    assert sorted(TEMPLATE_MODE_LABELS) == sorted(TEMPLATE_MODES)


def test_settings_make_the_named_options_and_say_what_is_missing(sets):
    settings = RecognitionSettings(str(sets[0]), features="legs", method="na", templates="knn", k=3)
    assert settings.options() == feature_set("legs", method="na", templates="knn", k=3)
    assert RecognitionSettings("").problem() == "Choose a training set first."
    assert "test set" in RecognitionSettings(str(sets[0]), protocol="cross-set").problem()
    with pytest.raises(MocapInputError, match="test set"):
        RecognitionSettings(str(sets[0]), protocol="cross-set").run()


def test_a_run_from_settings_is_the_protocol_run_on_the_same_data(sets):
    settings = RecognitionSettings(str(sets[0]), test=str(sets[1]), protocol="cross-set", features="improved")
    run = settings.run()
    oracle = protocols.cross_set(load_labelled_set(sets[0]), load_labelled_set(sets[1]), feature_set("improved"))
    assert [(i.file, i.predicted) for i in run.evaluation.items] == [(i.file, i.predicted) for i in oracle.items]
    assert run.evaluation.accuracy == oracle.accuracy


@pytest.mark.slow
def test_a_file_is_classified_as_the_recogniser_classifies_it(sets):
    settings = RecognitionSettings(str(sets[0]), features="legs")
    path = sets[1] / "side_kick" / "sample1.bvh"
    verdict = Recognisers(TemplateCache()).classify_file(path, settings)
    oracle = Recogniser(load_labelled_set(sets[0]), feature_set("legs")).classify(read_bvh(path))
    assert verdict.decision.predicted == oracle.predicted == "side_kick"
    assert verdict.decision.distances == pytest.approx(oracle.distances)
    assert [row[0] for row in verdict.rows()] == [c for c, _ in oracle.ranking]
    assert not verdict.in_training
    assert Recognisers(TemplateCache()).classify_file(sets[0] / "side_kick" / "sample1.bvh", settings).in_training


def test_the_recogniser_is_kept_while_the_training_settings_stay(sets, monkeypatch, tmp_path):
    made = []
    original = Recogniser.__init__
    monkeypatch.setattr(Recogniser, "__init__", lambda self, *a, **k: made.append(1) or original(self, *a, **k))
    recognisers = Recognisers(TemplateCache())
    path = sets[1] / "front_kick" / "sample0.bvh"
    settings = RecognitionSettings(str(sets[0]))
    recognisers.classify_file(path, settings)
    recognisers.classify_file(
        sets[1] / "knee_bend" / "sample0.bvh", RecognitionSettings(str(sets[0]), protocol="cross-set", test="x")
    )
    assert len(made) == 1  # the protocol and the test set do not change the templates
    recognisers.classify_file(path, RecognitionSettings(str(sets[0]), features="improved"))
    assert len(made) == 2
    roles = tmp_path / "roles.json"
    roles.write_text(json.dumps({"roles": {"chest": "SpineMid"}}))
    with_roles = RecognitionSettings(str(sets[0]), roles=str(roles))
    recognisers.classify_file(path, with_roles)
    recognisers.classify_file(path, with_roles)
    assert len(made) == 3
    roles.write_text(json.dumps({"roles": {"chest": "Chest"}}))  # saved again under the same name
    os.utime(roles, ns=(roles.stat().st_atime_ns, roles.stat().st_mtime_ns + 10**9))
    recognisers.classify_file(path, with_roles)
    assert len(made) == 4


@pytest.mark.slow
def test_a_run_of_the_same_training_set_is_reused_not_loaded_again(sets, monkeypatch):
    settings = RecognitionSettings(str(sets[0]), features="legs")
    run = settings.run()
    import mocap_studio.recognition.settings as module

    monkeypatch.setattr(module, "load_labelled_set", lambda *a, **k: pytest.fail("loaded again"))
    verdict = Recognisers(TemplateCache()).classify_file(sets[1] / "side_kick" / "sample0.bvh", settings, run, settings)
    assert verdict.decision.predicted == "side_kick"


def test_a_recording_lacking_roles_is_one_message(sets, tmp_path):
    from mocap_studio.core.bvh import write_bvh
    from mocap_studio.core.recording import Recording
    from mocap_studio.core.skeleton import Joint, Skeleton

    skeleton = Skeleton(
        (Joint("Root", -1, (0.0, 0.0, 0.0), ("Rx", "Ry", "Rz")), Joint("Tip", 0, (0.0, 10.0, 0.0), ("Rx", "Ry", "Rz")))
    )
    path = tmp_path / "stick.bvh"
    write_bvh(Recording(skeleton, 0.01, np.zeros((5, skeleton.channel_count))), path)
    with pytest.raises(MocapInputError, match="lacks .*left_hip.*its joints are Root, Tip"):
        Recognisers(TemplateCache()).classify_file(path, RecognitionSettings(str(sets[0])))


# ----- the roles editor's model -------------------------------------------------------------------


def test_the_editor_starts_from_what_a_run_resolves_and_saves_only_the_changes(sets, tmp_path):
    editing = RoleEditing.of_training_set(sets[0])
    skeleton, source = training_skeleton(sets[0])
    assert editing.resolved().joints == resolve_roles(skeleton, None, source).joints
    assert all(how == ("missing" if joint is None else "built-in") for _, joint, how in editing.rows())
    editing.assign("chest", "SpineMid")
    editing.assign("left_knee", "LeftLeg")  # the naming's own joint: not a change
    assert [r for r, _, how in editing.rows() if how == "yours"] == ["chest"]
    path = editing.save(tmp_path / "roles.json")
    assert read_roles_file(path).roles == {"chest": ("SpineMid",)}
    again = RoleEditing.of_training_set(sets[0], str(path))  # opened again with the saved file
    assert again.chosen == {"chest": "SpineMid"} and again.joint("chest") == "SpineMid"
    editing.assign("chest", None)
    assert editing.chosen == {}


def test_a_choice_that_does_not_fit_is_said_and_not_saved(sets, tmp_path):
    editing = RoleEditing.of_training_set(sets[0])
    editing.assign("left_knee", "Hips")  # above its hip
    assert "left_knee" in editing.problem() and "must lie below" in editing.problem()
    with pytest.raises(MocapInputError, match="do not fit"):
        editing.save(tmp_path / "bad.json")
    assert not (tmp_path / "bad.json").exists()
    with pytest.raises(ValueError, match="no joint"):
        editing.assign("chest", "NoSuchJoint")


def test_a_training_folder_without_recordings_is_said(tmp_path):
    with pytest.raises(MocapInputError, match="no readable BVH"):
        training_skeleton(tmp_path)
    with pytest.raises(MocapInputError, match="no such folder"):
        training_skeleton(tmp_path / "missing")

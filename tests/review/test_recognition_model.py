"""The Recognition page's model without Qt: a run from its settings, the cell looked at, a single
recording's verdict, what goes to the Compare page, the roles, and what it says while busy."""

from __future__ import annotations

from dataclasses import replace

import pytest

from mocap_studio.review.recognition_model import Beside, RecognitionModel
from mocap_studio.review.view_state import Page
from mocap_studio.review.workspace import Workspace
from support.background import HeldBackground
from support.recognition_sets import synthetic_set
from support.review_datasets import write_small_dataset


@pytest.fixture(autouse=True)
def private_config(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))  # the session's fallback place


@pytest.fixture(scope="module")
def leg_set(tmp_path_factory):
    return synthetic_set(tmp_path_factory.mktemp("recognition_model") / "a", 1)


def ran(leg_set, **settings) -> RecognitionModel:
    model = RecognitionModel()
    model.open_dataset(leg_set)
    model.set_settings(replace(model.settings, protocol="loo", features="paper", method="la", **settings))
    model.run_classification()
    return model


def test_the_open_dataset_is_the_training_set_and_a_run_comes_from_the_settings(leg_set):
    model = ran(leg_set)
    assert model.settings.train == str(leg_set) and model.folder == leg_set
    evaluation = model.run.evaluation
    assert evaluation.accuracy == 1.0 and evaluation.classes == ["front_kick", "knee_bend", "side_kick"]
    assert not model.busy and model.status == ""
    model.select_cell("side_kick", "side_kick")
    assert model.cell == ("side_kick", "side_kick")
    model.run_classification()  # a new run: no cell looked at yet, the templates reused
    assert model.cell is None


def test_what_the_user_must_fill_in_is_said_and_nothing_runs(tmp_path):
    model = RecognitionModel()
    model.run_classification()
    assert model.status == "Choose a training set first." and model.run is None
    model.set_settings(replace(model.settings, train=str(tmp_path / "missing")))
    model.run_classification()
    assert model.status.startswith("Could not classify:") and "no such folder" in model.status
    with pytest.raises(TypeError):
        model.set_settings({"train": "x"})


def test_a_recording_is_ranked_and_a_bad_file_is_said(leg_set, tmp_path):
    model = ran(leg_set)
    model.classify_file(leg_set / "side_kick" / "sample2.bvh")
    assert model.verdict.decision.predicted == "side_kick" and model.verdict.in_training
    broken = tmp_path / "broken.bvh"
    broken.write_text("HIERARCHY\nROOT Hips\n")
    model.classify_file(broken)
    assert model.status.startswith("Could not classify the recording:") and model.verdict.name == "sample2.bvh"


def test_a_cell_and_a_verdict_go_beside_their_templates_on_the_compare_page(leg_set):
    workspace = Workspace()
    workspace.recognition.open_dataset(leg_set)
    model = workspace.recognition
    model.set_settings(replace(model.settings, protocol="loo", features="paper", method="la"))
    model.run_classification()
    item = model.run.evaluation.items_in_cell("knee_bend", "knee_bend")[0]
    model.compare_item(item)
    assert workspace.view.page is Page.COMPARE
    assert "knee_bend LA template (3 recordings without it)" in workspace.compare.template_name
    assert workspace.compare.scene.recording.source.name == item.file.split("/")[-1]
    model.set_beside(Beside.PREDICTED)
    with pytest.raises(ValueError, match="beside must be one of true, predicted"):
        model.set_beside("nearest")
    model.classify_file(leg_set / "front_kick" / "sample1.bvh")
    workspace.view.set_page(Page.RECOGNITION)
    model.compare_verdict()
    assert workspace.view.page is Page.COMPARE and "front_kick" in workspace.compare.template_name
    alone = RecognitionModel()  # no Compare page to show it in: said
    alone.open_dataset(leg_set)
    alone.run_classification()
    alone.compare_item(item)
    assert alone.status == "No Compare view to show the comparison in."


def test_busy_while_classifying_and_a_cancel_keeps_the_previous_run(leg_set):
    model = ran(leg_set)
    previous = model.run
    background = HeldBackground()
    model.set_background(background)
    busy = []
    model.events.busy.connect(busy.append)
    model.run_classification()
    assert model.busy and model.status.startswith("Classifying (")
    model.classify_file(leg_set / "side_kick" / "sample2.bvh")  # one classification at a time
    assert model.status == "Wait for the current classification to finish (or cancel it)." and len(background.jobs) == 1
    model.cancel()
    background.answer()
    assert busy == [True, False] and model.run is previous
    assert model.status == "Cancelled; the previous result is kept."


def test_the_roles_editor_opens_each_time_it_is_asked_for_and_a_saved_file_is_used(leg_set, tmp_path):
    model = RecognitionModel()
    model.edit_roles()
    assert model.status == "Choose a training set first: its skeleton's roles are edited."
    model.open_dataset(leg_set)
    opened = []
    model.events.role_editing.connect(opened.append)
    model.edit_roles()
    model.edit_roles()  # the same skeleton again: the editor opens again
    assert len(opened) == 2 and opened[0] is not opened[1]
    assert opened[0].skeleton.joint_index("LeftLeg") >= 0
    model.use_roles_file(tmp_path / "roles.json")
    assert model.settings.roles == str(tmp_path / "roles.json") and "next classification" in model.status


def test_a_workspace_opening_a_dataset_tells_its_pages(tmp_path):
    dataset = write_small_dataset(tmp_path / "ds")
    workspace = Workspace()
    workspace.open_dataset(dataset)
    assert workspace.recognition.settings.train == str(dataset) and workspace.compare.folder == dataset
    assert workspace.playback_on_top() is workspace.view.playback
    workspace.view.set_page(Page.COMPARE)
    assert workspace.playback_on_top() is workspace.compare.playback
    workspace.view.set_page(Page.METRICS)
    assert workspace.playback_on_top() is None

"""The Qt-free review model: tree, states, cache, flags, LCAC with undo/redo, review, session restore."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from mocap_studio.core import engine
from mocap_studio.core.edits import FlagEdit, LcacEdit, apply_edit, default_companion
from mocap_studio.core.group_input import GroupInput
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.review.session import SESSION_FILENAME
from mocap_studio.review.session_reader import load_session
from mocap_studio.review.workspace import GroupState, Workspace
from support.review_datasets import write_broken_dataset, write_small_dataset

GROUP = "session1/kick_left"


@pytest.fixture(autouse=True)
def private_config(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))


@pytest.fixture
def dataset(tmp_path):
    return write_small_dataset(tmp_path / "ds")


@pytest.fixture
def workspace(dataset):
    ws = Workspace()
    ws.open_dataset(dataset)
    ws.view.select_group(GROUP)
    return ws


@pytest.mark.slow
def test_the_review_model_does_not_load_qt():
    code = "import sys, mocap_studio.review.workspace, mocap_studio.review.session; print('PySide6' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_tree_lists_folders_groups_recordings_and_broken_files(tmp_path):
    broken = write_broken_dataset(tmp_path / "broken")
    ws = Workspace()
    ws.open_dataset(tmp_path / "broken")
    nodes = {n.path: n for n in ws.tree.walk()}
    for rel in broken:
        assert nodes[rel].kind == "broken"
        assert nodes[rel].errors and rel in nodes[rel].errors[0]
    mixed = nodes["mixed"]
    assert mixed.recording_count == 4 and mixed.broken_count == 3
    assert ws.tree.group_count == 2
    assert [n.frames for n in mixed.children if n.kind == "recording"] == [60, 63, 66, 69]
    # the readable rest of a group with broken files still averages
    result = ws.average_now("mixed")
    assert len(result.recording_names) == 4
    assert any("left out" in w for w in result.warnings)


def test_tree_of_nested_folders(workspace):
    root = workspace.tree
    assert [c.name for c in root.children] == ["session1", "session2"]
    assert [c.kind for c in root.children[0].children] == ["group", "group"]
    assert root.recording_count == 15


def test_states_cache_and_stale_results(workspace):
    changed = []
    workspace.events.group_changed.connect(changed.append)
    assert workspace.group_state(GROUP) is GroupState.NOT_AVERAGED
    job = workspace.averaging_job(GROUP)
    workspace.begin_averaging(GROUP)
    assert workspace.group_state(GROUP) is GroupState.RUNNING
    outcome = workspace.run_job(job)
    result = workspace.finish_averaging(job, outcome)
    assert workspace.result(GROUP) is result
    assert workspace.group_state(GROUP) in (GroupState.AVERAGED, GroupState.FLAGGED)
    assert GROUP in changed
    assert GROUP not in workspace.groups_to_average()
    assert len(workspace.groups_to_average()) == 2

    old = workspace.parameters
    workspace.set_parameters(AveragingParameters(correction_tolerance=150.0))
    assert workspace.result(GROUP) is None
    assert workspace.group_state(GROUP) is GroupState.STALE
    assert workspace.latest_result(GROUP) is result
    workspace.set_parameters(old)  # back to the cached parameter set: no re-run needed
    assert workspace.result(GROUP) is result


def test_group_state_label_counts_flags(workspace):
    result = workspace.average_now(GROUP)
    workspace.set_manual_flag("Head.Rx", True)
    assert workspace.group_state(GROUP) is GroupState.FLAGGED
    assert workspace.group_state_label(GROUP) == f"flagged {len(result.flagged_channels())}"


def test_failures_become_an_error_state(tmp_path):
    root = tmp_path / "one"
    from support.review_datasets import write_group

    write_group(root / "lonely", count=1)
    ws = Workspace()
    ws.open_dataset(root)
    with pytest.raises(Exception) as info:
        ws.average_now("lonely")
    assert ws.group_state("lonely") is GroupState.ERROR
    assert "at least 2" in ws.group_error("lonely")
    assert "at least 2" in str(info.value)


def test_cancel_leaves_the_group_not_averaged(workspace):
    with pytest.raises(engine.AveragingCancelled):
        workspace.run_job(workspace.averaging_job(GROUP), cancel=lambda: True)
    workspace.cancel_averaging(GROUP)
    assert workspace.group_state(GROUP) is GroupState.NOT_AVERAGED


def test_manual_flags_and_unflags(workspace):
    result = workspace.average_now(GROUP)
    channel = "LeftLeg.Ry"
    assert channel not in workspace.flagged_channels()
    workspace.set_manual_flag(channel, True)
    assert channel in workspace.flagged_channels()
    workspace.set_manual_flag(channel, False)
    assert channel not in workspace.flagged_channels()
    if result.flags:
        automatic = result.flags[0].channel
        workspace.set_manual_flag(automatic, False)
        assert automatic not in workspace.flagged_channels()
        workspace.set_manual_flag(automatic, None)
        assert automatic in workspace.flagged_channels()


def test_lcac_edit_undo_redo_match_the_engine(workspace):
    result = workspace.average_now(GROUP)
    channel = "Chest.Rz"
    before = {m: result.curves[m][channel].copy() for m in result.methods}
    [edit] = workspace.apply_lcac([channel], targets=("la",))
    # oracle: the engine applied to a fresh copy of the same group gives the same curve
    fresh = engine.average_group(workspace.group(GROUP), workspace.parameters, group_path=GROUP)
    expected = LcacEdit.on(fresh, channel, targets=("la",))
    apply_edit(fresh, expected)
    np.testing.assert_allclose(result.curves["la"][channel], fresh.curves["la"][channel])
    assert edit == expected and edit.companion == default_companion(result, channel)
    np.testing.assert_array_equal(result.curves["na"][channel], before["na"])  # not a target
    assert workspace.session.review(GROUP).edits == [edit]

    undone = workspace.undo_edit(edit)
    assert undone is edit
    np.testing.assert_array_equal(result.curves["la"][channel], before["la"])
    assert workspace.session.review(GROUP).edits == []
    assert workspace.can_redo()
    workspace.redo()
    np.testing.assert_allclose(result.curves["la"][channel], fresh.curves["la"][channel])
    assert not workspace.can_redo()
    assert len(workspace.session.review(GROUP).edits) == 1


def test_several_channels_with_a_chosen_companion(workspace):
    workspace.average_now(GROUP)
    edits = workspace.apply_lcac(["Chest.Rz", "Head.Rz"], companion="Chest.Ry")
    # the chosen companion where it belongs to the joint, the default elsewhere
    assert edits[0].companion == "Chest.Ry"
    assert edits[1].companion == workspace.default_companion("Head.Rz")
    assert [e.channel for e in workspace.edits()] == ["Chest.Rz", "Head.Rz"]
    workspace.undo_edit(edits[0])  # undo per edit, not only the last
    assert [e.channel for e in workspace.edits()] == ["Head.Rz"]


def test_session_restores_edits_flags_status_note_after_reopening(dataset):
    first = Workspace()
    first.open_dataset(dataset)
    first.view.select_group(GROUP)
    result = first.average_now(GROUP)
    first.apply_lcac(["Chest.Rz"], targets=("la", "na"))
    first.set_manual_flag("Head.Rx", True)
    first.set_status("needs work")
    first.set_note("left arm jerky around frame 30")
    first.view.select_channel("Chest.Rz")
    edited = result.curves["na"]["Chest.Rz"].copy()
    assert (dataset / SESSION_FILENAME).is_file()
    del first  # as if the process were killed: only what is on disk counts

    second = Workspace()
    groups = []
    second.view.events.group.connect(groups.append)
    second.open_dataset(dataset)
    assert second.current_group == GROUP and second.current_channel == "Chest.Rz"
    assert groups == [GROUP]
    assert second.status(GROUP) == "needs work"
    assert second.note(GROUP) == "left arm jerky around frame 30"
    restored = second.average_now(GROUP)
    assert [(e.kind, e.channel) for e in restored.edits] == [("lcac", "Chest.Rz"), ("flag", "Head.Rx")]
    np.testing.assert_allclose(restored.curves["na"]["Chest.Rz"], edited)
    assert "Head.Rx" in restored.flagged_channels()


def test_edits_made_while_averaging_reach_the_new_result(workspace):
    workspace.average_now(GROUP)
    job = workspace.averaging_job(GROUP)  # a re-run starts...
    workspace.apply_lcac(["Head.Rz"])  # ...the expert edits the old result meanwhile
    outcome = workspace.run_job(job)
    result = workspace.finish_averaging(job, outcome)
    assert [e.channel for e in result.edits] == ["Head.Rz"]


def test_status_validation_and_autosave(workspace, dataset):
    with pytest.raises(ValueError):
        workspace.set_status("done")
    workspace.set_status("approved")
    assert load_session(dataset / SESSION_FILENAME).review(GROUP).status == "approved"


def test_metric_matrix_and_table1_follow_the_results(workspace):
    first = workspace.average_now(GROUP)
    second = workspace.average_now("session2/punch")
    rows, channels, matrix = workspace.metric_matrix("rmsd", "la")
    assert rows == [GROUP, "session2/punch"]
    assert channels == first.channels
    j = channels.index("Chest.Rz")
    assert matrix[1, j] == second.metrics["la"]["Chest.Rz"].rmsd
    summary = workspace.table1()
    values = matrix[np.isfinite(matrix)]
    assert summary["rmsd_la"]["max"] == pytest.approx(values.max())
    assert summary["rmsd_la"]["median"] == pytest.approx(np.median(values))


def test_export_templates_and_report_carry_the_lcac_edit(workspace, tmp_path):
    import json

    from mocap_studio.core.angles import wrap
    from mocap_studio.core.bvh import read_bvh
    from mocap_studio.core.csvio import read_csv

    result = workspace.average_now(GROUP)
    [edit] = workspace.apply_lcac(["Chest.Rz"], targets=("na",))
    written = workspace.export_templates(tmp_path / "out", "bvh")
    assert [p.name for p in written] == ["template_la.bvh", "template_na.bvh"]
    na = read_bvh(tmp_path / "out" / "template_na.bvh")
    np.testing.assert_allclose(na.channel("Chest.Rz"), wrap(result.curves["na"]["Chest.Rz"]), atol=1e-5)
    csv_paths = workspace.export_templates(tmp_path / "csv", "csv")
    la = read_csv(csv_paths[0], result.skeleton_template.skeleton)
    np.testing.assert_allclose(la.motion, result.template("la").motion, atol=1e-5)
    workspace.set_note("fine")
    report = json.loads(workspace.export_report(tmp_path / "report.json").read_text())
    [group] = report["groups"]
    chest = next(c for c in group["channels"] if c["name"] == "Chest.Rz")
    assert chest["lcac"][0]["companion"] == edit.companion
    assert report["review"]["note"] == "fine"


def test_a_version_1_session_reopens_with_its_edits(dataset):
    """A session written by the code before edits had one home (tests/data/session_v1.json) gives
    the same templates as that code did (tests/data/session_v1_expected.json)."""
    import json
    import shutil
    from pathlib import Path

    data = Path(__file__).parents[1] / "data"
    shutil.copy(data / "session_v1.json", dataset / SESSION_FILENAME)
    expected = json.loads((data / "session_v1_expected.json").read_text())
    ws = Workspace()
    ws.open_dataset(dataset)
    assert ws.current_group == GROUP and ws.parameters.dba_iterations == 30 and ws.parameters.dtw_window == 20
    result = ws.average_now(GROUP)
    assert [e.kind for e in result.edits] == ["flag", "flag", "lcac", "lcac"]
    assert result.flagged_channels() == expected["flagged"]
    for key, curve in expected["curves"].items():
        method, channel = key.split("/")
        np.testing.assert_allclose(result.curves[method][channel], curve, rtol=0, atol=1e-9)
    ws.set_note("seen again")  # the next save writes version 2, edits included
    saved = json.loads((dataset / SESSION_FILENAME).read_text())
    assert saved["version"] == 2 and len(saved["groups"][GROUP]["edits"]) == 4


def test_flags_are_edits_in_the_one_undo_list(workspace):
    result = workspace.average_now(GROUP)
    workspace.apply_lcac(["Chest.Rz"])
    workspace.set_manual_flag("LeftLeg.Ry", True)
    workspace.set_manual_flag("LeftLeg.Ry", True)  # already so: not a second edit
    assert workspace.session.review(GROUP).edits[1:] == [FlagEdit("LeftLeg.Ry", "flagged")]
    assert "LeftLeg.Ry" in result.flagged_channels()
    assert workspace.undo_edit().channel == "LeftLeg.Ry"  # the last edit, whatever its kind
    assert "LeftLeg.Ry" not in result.flagged_channels() and [e.kind for e in result.edits] == ["lcac"]
    assert workspace.redo() == FlagEdit("LeftLeg.Ry", "flagged") and "LeftLeg.Ry" in result.flagged_channels()
    workspace.set_manual_flag("LeftLeg.Ry", None)
    assert "LeftLeg.Ry" not in result.flagged_channels() and not workspace.can_redo()


def test_edits_from_the_parameters_stay_under_the_experts(workspace):
    workspace.set_parameters(AveragingParameters(lcac="flagged", outlier_factor=1.0, outlier_floor=0.0))
    result = workspace.average_now(GROUP)
    automatic = list(result.automatic_edits)
    assert automatic and result.edits == automatic and not workspace.can_undo()
    [mine] = workspace.apply_lcac([automatic[0].channel], targets=("na",), median_window=3)
    assert result.edits == [*automatic, mine]
    assert workspace.undo_edit() == mine and result.edits == automatic
    with pytest.raises(Exception, match="averaging parameters"):
        workspace.undo_edit(automatic[0])


def test_an_edit_that_changes_the_input_makes_its_own_result(workspace):
    from support.edits_support import LeaveOut

    first = workspace.average_now(GROUP)
    left = first.recording_names[1]
    workspace.add_edits([LeaveOut(left)])
    assert workspace.result(GROUP) is None and workspace.group_state(GROUP) is GroupState.STALE
    second = workspace.average_now(GROUP)
    assert left not in second.recording_names and len(second.recording_names) == len(first.recording_names) - 1
    assert second.edits == [LeaveOut(left)]
    workspace.undo_edit()
    assert workspace.result(GROUP) is first  # the result without it was kept
    expected = engine.average_group(
        GroupInput.from_group(workspace.group(GROUP)), workspace.parameters, edits=[LeaveOut(left)]
    )
    np.testing.assert_array_equal(second.curves["la"]["Chest.Rz"], expected.curves["la"]["Chest.Rz"])

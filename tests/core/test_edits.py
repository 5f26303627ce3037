"""Edits (core/edits): LCAC and manual flags applied, undone by replay, described, saved; the
undo/redo list; and an edit that acts before averaging, to show the interface carries one."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mocap_studio.core import lcac as lcac_algorithm
from mocap_studio.core.edits import (
    EDIT_KINDS,
    EditHistory,
    FlagEdit,
    LcacEdit,
    RotationJointEdit,
    apply_edit,
    apply_edits,
    default_companion,
    edit_from_json,
    edit_kind,
    flag_choice_in,
)
from mocap_studio.core.edits import base as edits_base
from mocap_studio.core.engine import average_group
from mocap_studio.core.errors import GroupError
from mocap_studio.core.lcac import last_chance_correction
from mocap_studio.core.metrics import channel_metrics
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.core.results import FlagChoice
from support.edits_support import LeaveOut
from support.synthetic import synthetic_group


@pytest.fixture(scope="module")
def flipped():
    return synthetic_group(6, flip=(1, 3))


@pytest.fixture
def result(flipped):
    return average_group(flipped, group_path="g")


def test_lcac_edit_puts_the_corrected_curve_into_its_targets_only(result):
    edit = LcacEdit("Arm.Rz", "Arm.Ry", ("la",), 5)
    record = apply_edit(result, edit)
    raw = result.stages["Arm.Rz"].raw
    companion = np.stack(
        [s.motion[:, result.skeleton_template.skeleton.channel_index("Arm.Ry")] for s in result.sources]
    )
    corrected = last_chance_correction(raw, companion, reference=0, median_window=5, shared_variance=True)
    shown = result.curves["la"]["Arm.Rz"]
    np.testing.assert_allclose(np.mod(shown - corrected + 180, 360) - 180, 0, atol=1e-9)  # the same angles
    assert abs(np.median(shown) - np.median(result.stages["Arm.Rz"].rescaled)) <= 180  # in their period
    np.testing.assert_array_equal(result.curves["na"]["Arm.Rz"], result.unedited_curves["na"]["Arm.Rz"])
    assert result.metrics["la"]["Arm.Rz"].rmsd == channel_metrics(shown, result.stages["Arm.Rz"].rescaled).rmsd
    assert record.before["la"]["Arm.Rz"] is result.unedited_metrics["la"]["Arm.Rz"]
    assert record.after["la"]["Arm.Rz"] is result.metrics["la"]["Arm.Rz"]
    assert list(record.after) == ["la"]


def test_undo_is_the_replay_without_the_edit_and_composes_edits_of_one_channel(result):
    first = LcacEdit("Arm.Rz", "Arm.Ry", ("la", "na"), 5)
    second = LcacEdit("Arm.Rz", "Arm.Rx", ("la",), 3)
    apply_edits(result, [first, second])
    after_both = {m: result.curves[m]["Arm.Rz"].copy() for m in ("la", "na")}
    apply_edits(result, [second])  # the first undone: LA keeps the second, NA goes back to as averaged
    np.testing.assert_array_equal(result.curves["la"]["Arm.Rz"], after_both["la"])
    np.testing.assert_array_equal(result.curves["na"]["Arm.Rz"], result.unedited_curves["na"]["Arm.Rz"])
    assert result.metrics["na"]["Arm.Rz"] is result.unedited_metrics["na"]["Arm.Rz"]
    apply_edits(result, [first])
    np.testing.assert_array_equal(result.curves["na"]["Arm.Rz"], after_both["na"])
    assert result.edits == [first]


def test_replay_reuses_the_computed_curve(result, monkeypatch):
    calls = []
    real = lcac_algorithm.last_chance_correction

    def counting(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr("mocap_studio.core.edits.lcac.last_chance_correction", counting)
    edit = LcacEdit("Arm.Rz", "Arm.Ry", ("la",), 5)
    for edits in ([edit], [], [edit], [edit, replace(edit, targets=("na",))]):
        apply_edits(result, edits)
    assert len(calls) == 1


def test_lcac_on_fills_in_spec_defaults(result):
    edit = LcacEdit.on(result, "Arm.Rz")
    # Arm.Ry swings ±30° (cos), Arm.Rx only 0..10°: Ry's sine varies more (docs/method.md §6)
    assert edit == LcacEdit("Arm.Rz", "Arm.Ry", ("la", "na"), 5) and default_companion(result, "Arm.Rz") == "Arm.Ry"
    assert LcacEdit.on(result, "Arm.Rz", targets=("na", "xx"), median_window=7).targets == ("na",)


def test_edits_that_cannot_apply_are_refused_and_skipped_with_a_reason(flipped):
    result = average_group(flipped, AveragingParameters(methods=("la",)), group_path="g")
    with pytest.raises(GroupError, match="companion Hips.Ry is not another rotation channel of Arm"):
        apply_edit(result, LcacEdit("Arm.Rz", "Hips.Ry", ("la",), 5))
    with pytest.raises(GroupError, match="not averaged"):
        apply_edit(result, LcacEdit("Leg.Rz", "Leg.Ry", ("la",), 5))
    skipped = apply_edits(
        result,
        [
            LcacEdit("Arm.Rz", "Arm.Ry", ("na",), 5),
            LcacEdit("Arm.Rx", "Arm.Ry", ("la",), 5),
            LcacEdit("Leg.Rz", "Leg.Ry", ("la",), 5),
        ],
    )
    assert [r.edit.channel for r in result.applied] == ["Arm.Rx"]
    assert skipped == ["LCAC on Arm.Rz (companion Arm.Ry, NA): none of the templates NA was computed (not applied)"]
    with pytest.raises(ValueError, match="odd"):
        LcacEdit("Arm.Rz", "Arm.Ry", ("la",), 4)
    with pytest.raises(ValueError, match="targets"):
        LcacEdit("Arm.Rz", "Arm.Ry", (), 5)


def test_manual_flag_tri_state(result):
    automatic = result.flags[0].channel
    assert [c for c in result.flagged_channels()] == sorted(
        {f.channel for f in result.flags}, key=result.channels.index
    )
    apply_edits(result, [FlagEdit("Hips.Rx", FlagChoice.FLAGGED), FlagEdit(automatic, FlagChoice.UNFLAGGED)])
    assert "Hips.Rx" in result.flagged_channels() and automatic not in result.flagged_channels()
    assert result.flag_choice("Hips.Rx") is FlagChoice.FLAGGED and result.flag_choice("Arm.Ry") is FlagChoice.AUTOMATIC
    apply_edit(result, FlagEdit(automatic, "automatic"))
    assert automatic in result.flagged_channels() and automatic not in result.flag_choices
    edits = [FlagEdit("Hips.Rx", "flagged"), FlagEdit("Hips.Rx", "unflagged")]
    assert (
        flag_choice_in(edits, "Hips.Rx") is FlagChoice.UNFLAGGED
        and flag_choice_in(edits, "Arm.Rz") is FlagChoice.AUTOMATIC
    )
    assert FlagChoice.from_bool(True) is FlagChoice.FLAGGED and FlagChoice.from_bool(None) is FlagChoice.AUTOMATIC
    assert [c.decide(True) for c in FlagChoice] == [True, True, False]
    assert [c.decide(False) for c in FlagChoice] == [False, True, False]


def test_records_describe_the_change_of_their_metrics(result):
    record = apply_edit(result, LcacEdit("Arm.Rz", "Arm.Ry", ("la", "na"), 5))
    before, after = record.before["la"]["Arm.Rz"].rmsd, record.after["la"]["Arm.Rz"].rmsd
    la_3d = (record.before_3d["la"]["Arm"].geodesic, record.after_3d["la"]["Arm"].geodesic)
    assert record.describe().startswith(
        f"LCAC on Arm.Rz (companion Arm.Ry, LA+NA): LA RMSD {before:.2f}° → {after:.2f}°, "
        f"LA 3D Arm {la_3d[0]:.1f}° → {la_3d[1]:.1f}°, NA RMSD"
    )
    assert apply_edit(result, FlagEdit("Arm.Rx", "flagged")).describe() == "flagged Arm.Rx by hand"
    entry = record.to_json("Arm.Rz")
    assert entry["kind"] == "lcac" and entry["companion"] == "Arm.Ry" and entry["automatic"] is False
    assert entry["metrics_before"]["la"] == {"rmsd": before, "dtwn": record.before["la"]["Arm.Rz"].dtwn}


def test_every_kind_round_trips_through_json():
    edits = [LcacEdit("Arm.Rz", "Arm.Ry", ("la", "na"), 7), FlagEdit("Hips.Rx", FlagChoice.UNFLAGGED)]
    data = [e.to_json() for e in edits]
    assert data[1] == {"kind": "flag", "channel": "Hips.Rx", "choice": "unflagged"}
    assert data[0] == {
        "kind": "lcac",
        "channel": "Arm.Rz",
        "companion": "Arm.Ry",
        "targets": ["la", "na"],
        "median_window": 7,
    }
    assert [edit_from_json(d) for d in data] == edits
    assert set(EDIT_KINDS) >= {"lcac", "flag"}
    for bad in ({"kind": "nope"}, {"channel": "A.Rz"}):
        with pytest.raises(ValueError, match="edit kind"):
            edit_from_json(bad)
    with pytest.raises(KeyError):
        edit_from_json({"kind": "lcac", "channel": "A.Rz"})


def test_history_undo_redo_are_list_operations():
    a, b, c = (FlagEdit(ch, "flagged") for ch in ("A.Rz", "B.Rz", "C.Rz"))
    history = EditHistory()
    for edit in (a, b, a):
        history.push(edit)
    assert history.undo(b) == b and history.edits == [a, a] and history.undone == [b]
    assert history.undo() == a and history.edits == [a] and history.undone == [b, a]
    assert history.redo() == a and history.edits == [a, a] and history.undone == [b]
    history.push(c)  # a new edit forgets what was undone
    assert history.undone == [] and history.redo() is None
    with pytest.raises(ValueError, match="not among"):
        history.undo(b)
    assert EditHistory().undo() is None


def test_an_edit_can_change_what_is_averaged(flipped, monkeypatch):
    monkeypatch.setattr(edits_base, "EDIT_KINDS", dict(EDIT_KINDS))  # registered for this test only
    edit_kind(LeaveOut)
    names = [f"recording{i + 1}" for i in range(6)]
    edited = average_group(flipped, edits=[LeaveOut("recording2"), LeaveOut("recording4")], group_path="g")
    without = average_group([r for i, r in enumerate(flipped) if i not in (1, 3)], group_path="g")
    assert edited.recording_names == [n for n in names if n not in ("recording2", "recording4")]
    np.testing.assert_array_equal(edited.curves["la"]["Arm.Rz"], without.curves["la"]["Arm.Rz"])
    assert [r.describe() for r in edited.applied] == ["left recording2 out", "left recording4 out"]
    assert edit_from_json(LeaveOut("recording2").to_json()) == LeaveOut("recording2")
    assert EditHistory([LeaveOut("x"), FlagEdit("A.Rz", "flagged")]).input_edits() == (LeaveOut("x"),)


# ---- 3D: every edit measured before → after, the rotation-space repair, lcac = auto ----------


def plain_joint_geodesic(result, recordings, method: str, joint: str) -> float:
    """docs/method.md §13's plain geodesic error of one joint, written out with scipy: the template's
    channels composed by Rotation.from_euler, each recording slerped (scipy's Slerp) onto the
    template's frames, 2·acos|⟨q, q'⟩| averaged over frames and recordings."""
    from scipy.spatial.transform import Rotation, Slerp

    skeleton = result.skeleton_template.skeleton
    spec = skeleton.joints[skeleton.joint_index(joint)]
    channels = [f"{joint}.{c}" for c in spec.channels if c[0] == "R"]
    template = result.template(method).motion[:, [skeleton.channel_index(c) for c in channels]]
    ours = Rotation.from_euler(spec.rotation_order, template, degrees=True)
    errors = []
    for source in recordings:
        values = source.motion[:, [skeleton.channel_index(c) for c in channels]]
        times = np.arange(len(values), dtype=float)
        at = np.arange(result.frames) * (len(values) - 1) / (result.frames - 1)
        theirs = Slerp(times, Rotation.from_euler(spec.rotation_order, values, degrees=True))(at)
        errors.append(np.degrees((ours.inv() * theirs).magnitude()).mean())
    return float(np.mean(errors))


@pytest.fixture
def measured(flipped):
    return average_group(flipped, group_path="g")


def test_an_lcac_edit_records_its_joints_3d_error_before_and_after(measured, flipped):
    before = plain_joint_geodesic(measured, flipped, "la", "Arm")
    record = apply_edit(measured, LcacEdit("Arm.Rz", "Arm.Ry", ("la", "na"), 5))
    assert record.before_3d["la"]["Arm"].geodesic == pytest.approx(before, abs=1e-9)
    assert record.after_3d["la"]["Arm"].geodesic == pytest.approx(
        plain_joint_geodesic(measured, flipped, "la", "Arm"), abs=1e-9
    )
    assert record.before_3d["la"]["Arm"].measure == "plain" and record.after_3d["na"]["Arm"].measure == "aligned"
    assert record.after_3d["la"]["Arm"].limb is None  # Arm carries an End Site only: nothing below it moves
    assert measured.pose_errors["la"] is not measured.unedited_pose_errors["la"]
    entry = record.to_json("Arm.Rz")
    assert entry["errors_3d_before"]["la"]["geodesic"] == record.before_3d["la"]["Arm"].geodesic
    apply_edits(measured, [])  # undo: back to the 3D errors as averaged
    assert measured.pose_errors["la"] is measured.unedited_pose_errors["la"]


def test_the_limb_error_is_the_position_error_of_the_joints_below():
    from mocap_studio.core.pose_measures import descendants

    parents = np.array([-1, 0, 1, 2, 0, 4, 0])
    assert descendants(parents, 0) == [1, 2, 3, 4, 5, 6]
    assert descendants(parents, 1) == [2, 3] and descendants(parents, 4) == [5] and descendants(parents, 3) == []


def test_the_rotation_space_repair_puts_the_twins_joint_into_the_paper_template(measured):
    edit = RotationJointEdit.on(measured, "Arm")
    assert edit == RotationJointEdit("Arm", ("Arm.Rz", "Arm.Ry", "Arm.Rx"), ("la", "na"))
    assert edit.describe() == "rotation-space template for Arm (LA ← LA-rot, NA ← NA-rot)"
    record = apply_edit(measured, edit)
    skeleton = measured.skeleton_template.skeleton
    for paper, twin in (("la", "la-rot"), ("na", "na-rot")):
        for channel in edit.channels:
            np.testing.assert_array_equal(
                measured.curves[paper][channel], measured.rotation_motion[twin][:, skeleton.channel_index(channel)]
            )
            assert (
                measured.metrics[paper][channel].rmsd
                == channel_metrics(measured.curves[paper][channel], measured.stages[channel].rescaled).rmsd
            )
        np.testing.assert_array_equal(measured.curves[paper]["Hips.Rz"], measured.unedited_curves[paper]["Hips.Rz"])
    # the joint's own rotation is now the twin's: by the plain measure its error is the twin's
    twin_error = measured.pose_errors["la-rot"].plain.geodesic_joint[skeleton.joint_index("Arm")]
    assert record.after_3d["la"]["Arm"].geodesic == pytest.approx(twin_error, abs=1e-9)
    assert record.after_3d["la"]["Arm"].geodesic < record.before_3d["la"]["Arm"].geodesic
    assert "LA 3D Arm" in record.describe()
    apply_edits(measured, [])
    np.testing.assert_array_equal(measured.curves["la"]["Arm.Rz"], measured.unedited_curves["la"]["Arm.Rz"])


def test_the_rotation_space_repair_needs_its_twin(flipped):
    result = average_group(flipped, AveragingParameters(methods=("la",), geodesic_threshold=None), group_path="g")
    edit = RotationJointEdit("Arm", ("Arm.Rz", "Arm.Ry", "Arm.Rx"), ("la",))
    assert apply_edits(result, [edit]) == [
        "rotation-space template for Arm (LA ← LA-rot): the LA-rot template was not "
        "computed (the 3D flag is off) (not applied)"
    ]
    with pytest.raises(ValueError, match="targets must be among la, na"):
        RotationJointEdit("Arm", ("Arm.Rz",), ("la-rot",))
    with pytest.raises(ValueError, match="channels of Arm"):
        RotationJointEdit("Arm", ("Hips.Rz",), ("la",))
    with pytest.raises(GroupError, match="Leg: no rotation channel"):
        RotationJointEdit.on(result, "Leg")


def test_the_rotation_space_repair_round_trips_through_json_and_the_session(tmp_path):
    from mocap_studio.review.session import Session
    from mocap_studio.review.session_reader import load_session

    edit = RotationJointEdit("Arm", ("Arm.Rz", "Arm.Ry", "Arm.Rx"), ("la", "na"))
    assert edit.to_json() == {
        "kind": "rotation_joint",
        "joint": "Arm",
        "joint_channels": ["Arm.Rz", "Arm.Ry", "Arm.Rx"],
        "targets": ["la", "na"],
    }
    assert edit_from_json(edit.to_json()) == edit
    session = Session(dataset=str(tmp_path))
    session.review("kicks/front").history.push(edit)
    session.review("kicks/front").history.push(LcacEdit("Arm.Rz", "Arm.Ry", ("la",), 5))
    back = load_session(session.save(tmp_path / "session.json"))
    assert back.groups["kicks/front"].edits == [edit, LcacEdit("Arm.Rz", "Arm.Ry", ("la",), 5)]


@pytest.mark.slow
def test_the_workspace_makes_undoes_and_restores_the_rotation_space_repair(tmp_path, monkeypatch):
    from mocap_studio.review.workspace import Workspace
    from support.review_datasets import write_small_dataset

    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    dataset = write_small_dataset(tmp_path / "ds")
    first = Workspace()
    first.open_dataset(dataset)
    group = "session1/kick_left"
    first.view.select_group(group)
    result = first.average_now(group)
    first.add_edits([RotationJointEdit.on(result, "Chest")], group)
    repaired = result.curves["la"]["Chest.Rz"].copy()
    skeleton = result.skeleton_template.skeleton
    np.testing.assert_array_equal(repaired, result.rotation_motion["la-rot"][:, skeleton.channel_index("Chest.Rz")])
    first.close_session()  # the window closes: only what is on disk counts
    second = Workspace()
    second.open_dataset(dataset)
    restored = second.average_now(group)
    assert [e.kind for e in restored.edits] == ["rotation_joint"]
    np.testing.assert_array_equal(restored.curves["la"]["Chest.Rz"], repaired)
    second.undo_edit(group_path=group)
    assert restored.edits == [] and not np.array_equal(restored.curves["la"]["Chest.Rz"], repaired)


def test_lcac_auto_keeps_an_edit_only_where_it_lowers_its_joints_3d_error():
    # every channel flagged (no outlier floor): LCAC on Hips makes that joint worse for LA in 3D
    recordings = synthetic_group(6, seed=3, flip=(1, 3))
    everything = dict(outlier_factor=1.0, outlier_floor=0.0)
    flagged = average_group(recordings, AveragingParameters(lcac="flagged", **everything), group_path="g")
    auto = average_group(recordings, AveragingParameters(lcac="auto", **everything), group_path="g")
    hips = flagged.joint_names.index("Hips")

    def la_hips(result):
        return float(result.pose_errors["la"].plain.geodesic_joint[hips])

    unedited = float(auto.unedited_pose_errors["la"].plain.geodesic_joint[hips])
    assert la_hips(flagged) > unedited + 0.5  # flagged: LCAC made the joint worse
    assert la_hips(auto) == unedited  # auto took it back: LA's Hips is as averaged
    for channel in ("Hips.Rz", "Hips.Ry"):
        np.testing.assert_array_equal(auto.curves["la"][channel], auto.unedited_curves["la"][channel])
    [rejected] = [r for r in auto.rejected_edits if r.method == "la"]
    assert rejected.channels == ("Hips.Rz", "Hips.Ry") and rejected.after.geodesic >= rejected.before.geodesic
    assert rejected.describe().startswith("LCAC on Hips.Rz, Hips.Ry not kept for LA: 3D Hips ")
    # what it kept lowered its joint's error: Arm, both templates
    kept = {(e.channel, t) for e in auto.automatic_edits for t in e.targets}
    assert {("Arm.Rz", "la"), ("Arm.Rz", "na")} <= kept and ("Hips.Rz", "la") not in kept
    arm = auto.joint_names.index("Arm")
    for method in ("la", "na"):
        errors = auto.pose_errors[method].natural(method).geodesic_joint[arm]
        assert errors < auto.unedited_pose_errors[method].natural(method).geodesic_joint[arm]
    assert all(r.automatic for r in auto.applied)


def test_lcac_auto_rejects_what_made_a_real_limb_worse(real_session2):
    """session2/hiza_geri_right: `flagged` moves NA's left foot from 12.6 to 25.5 cm (aligned, mean
    over recordings) off its recordings; `auto` takes back whatever LCAC made worse in 3D."""
    from mocap_studio.core.dataset import load_group

    group = load_group(real_session2 / "hiza_geri_right", real_session2)
    flagged = average_group(group, AveragingParameters(lcac="flagged"))
    auto = average_group(group, AveragingParameters(lcac="auto"))
    foot = auto.joint_names.index("LeftFoot")

    def foot_error(result, which="pose_errors"):
        return float(getattr(result, which)["na"].aligned.mpjpe_joint[foot])

    assert foot_error(flagged) > foot_error(flagged, "unedited_pose_errors") + 10.0
    assert foot_error(auto) <= foot_error(auto, "unedited_pose_errors") + 1e-9
    assert auto.rejected_edits and all(r.after.geodesic >= r.before.geodesic for r in auto.rejected_edits)
    for record in auto.applied:  # each joint kept only where its geodesic error fell, per template
        assert record.automatic
    for method in ("la", "na"):
        natural = {"la": "plain", "na": "aligned"}[method]
        edited = {j for e in auto.automatic_edits if method in e.targets for j in e.joints}
        for joint in edited:
            j = auto.joint_names.index(joint)
            after = auto.pose_errors[method].by(natural).geodesic_joint[j]
            assert after < auto.unedited_pose_errors[method].by(natural).geodesic_joint[j], (method, joint)

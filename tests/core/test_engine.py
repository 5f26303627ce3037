"""average_group and its steps (preprocess, average, measure, flag): shapes, metrics, flags,
progress and cancel, bad groups, and the method interface. Edits: test_edits.py."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core import methods
from mocap_studio.core.angles import angular_difference, correct, rescale, wrap
from mocap_studio.core.dataset import load_group
from mocap_studio.core.edits import FlagEdit, LcacEdit, apply_edit, apply_edits
from mocap_studio.core.engine import AveragingCancelled, average, average_group, flag, measure
from mocap_studio.core.errors import GroupError
from mocap_studio.core.flagging import flag_channel
from mocap_studio.core.group_input import GroupInput
from mocap_studio.core.la import fit_local_level
from mocap_studio.core.lcac import last_chance_correction, warp_onto_reference
from mocap_studio.core.methods import AveragingMethod, MethodOutput, Task
from mocap_studio.core.metrics import channel_metrics, rmsd_per_recording
from mocap_studio.core.na import na_average
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.core.pose_measures import measure_templates
from mocap_studio.core.preprocessing import preprocess_group
from mocap_studio.core.recording import Recording
from mocap_studio.core.skeleton import Joint, Skeleton
from mocap_studio.kernels.dtw import dtw_distance
from support.synthetic import SKELETON, synthetic_group


def test_result_shapes_and_template_recording():
    recs = synthetic_group()
    result = average_group(recs, group_path="g")
    frames = max(r.frames for r in recs)
    assert result.frames == frames and len(result.sources) == len(recs)
    assert result.channels == ["Hips.Rz", "Hips.Ry", "Hips.Rx", "Arm.Rz", "Arm.Ry", "Arm.Rx"]
    for method in ("la", "na"):
        template = result.template(method)
        assert template.motion.shape == (frames, 9)
        assert template.motion[:, 3].min() >= -180 and template.motion[:, 3].max() < 180
        np.testing.assert_allclose(template.motion[:, 1], 90)  # root translation: the mean
    assert result.la_variance["Arm.Rz"].shape == (frames,)


def test_metrics_equal_direct_computation():
    result = average_group(synthetic_group())
    for method in ("la", "na"):
        for c in result.channels:
            curve, rec = result.curves[method][c], result.stages[c].rescaled
            direct = np.sqrt(np.mean(angular_difference(rec, curve[None]) ** 2, axis=1))
            np.testing.assert_allclose(result.metrics[method][c].rmsd_per_recording, direct)
            dtwn = [dtw_distance(curve, r, metric="angle") / (2 * len(curve)) for r in rec]
            np.testing.assert_allclose(result.metrics[method][c].dtwn_per_recording, dtwn)


def test_la_template_is_the_smoothed_state_of_the_rescaled_stage():
    result = average_group(synthetic_group(), AveragingParameters(methods=("la",)))
    fit = fit_local_level(result.stages["Hips.Rz"].rescaled.T)
    np.testing.assert_allclose(result.curves["la"]["Hips.Rz"], fit.mean)
    assert result.methods == ("la",) and "na" not in result.curves


def test_clean_group_has_no_flags_and_yaw_is_unwrapped():
    result = average_group(synthetic_group())
    assert result.flags == []
    assert np.ptp(result.curves["la"]["Hips.Rz"]) > 60  # continuous through ±180, not a 360° jump
    assert np.abs(np.diff(result.curves["la"]["Hips.Rz"])).max() < 20


def test_branch_flip_is_flagged_and_lcac_repairs_it():
    clean = average_group(synthetic_group(flip=()))
    result = average_group(synthetic_group(flip=(1, 3)))
    assert "Arm.Rz" in result.flagged_channels()
    assert {f.kind for f in result.flags_of("Arm.Rz")} & {"residual_jump", "period_disagreement"}
    truth = clean.curves["la"]["Arm.Rz"]
    before = np.sqrt(np.mean(angular_difference(result.curves["la"]["Arm.Rz"], truth) ** 2))
    edit = LcacEdit.on(result, "Arm.Rz", companion="Arm.Ry")
    record = apply_edit(result, edit)
    after = np.sqrt(np.mean(angular_difference(result.curves["la"]["Arm.Rz"], truth) ** 2))
    assert before > 20 and after < 5, (before, after)
    assert record.after["la"]["Arm.Rz"].rmsd < record.before["la"]["Arm.Rz"].rmsd
    assert result.edits == [edit]
    apply_edits(result, [])  # undone
    np.testing.assert_array_equal(result.curves["la"]["Arm.Rz"], result.unedited_curves["la"]["Arm.Rz"])
    assert result.metrics["la"]["Arm.Rz"].rmsd == pytest.approx(record.before["la"]["Arm.Rz"].rmsd)
    apply_edits(result, [edit])  # redone
    assert result.metrics["la"]["Arm.Rz"].rmsd == pytest.approx(record.after["la"]["Arm.Rz"].rmsd)


def test_lcac_flagged_option_applies_to_every_flagged_channel():
    result = average_group(synthetic_group(flip=(1, 3)), AveragingParameters(lcac="flagged"))
    assert {e.channel for e in result.edits} == set(result.flagged_channels())
    assert all(e.targets == ("la", "na") for e in result.edits)
    assert result.automatic_edits == tuple(result.edits) and all(r.automatic for r in result.applied)
    apply_edits(result, [])  # the expert's edits replayed: the automatic ones stay
    assert result.automatic_edits == tuple(result.edits)


def test_warp_onto_reference_means_aligned_samples():
    path = np.array([[0, 0], [0, 1], [1, 2], [2, 2], [2, 3]])
    np.testing.assert_allclose(warp_onto_reference(path, np.array([1.0, 3.0, 5.0, 7.0]), 3), [2, 5, 6])


def test_lcac_of_identical_recordings_returns_them():
    x = np.tile(wrap(np.linspace(100, 260, 60)), (4, 1))
    companion = np.tile(np.linspace(-30, 30, 60), (4, 1))
    out = last_chance_correction(x, companion, median_window=1)
    np.testing.assert_allclose(angular_difference(out, x[0]), 0, atol=1e-6)


def test_manual_flags():
    result = average_group(synthetic_group(flip=(1, 3)))
    apply_edits(result, [FlagEdit("Hips.Rx", "flagged"), FlagEdit("Arm.Rz", "unflagged")])
    flagged = result.flagged_channels()
    assert "Hips.Rx" in flagged and "Arm.Rz" not in flagged
    apply_edit(result, FlagEdit("Arm.Rz", "automatic"))
    assert "Arm.Rz" in result.flagged_channels()


def test_progress_reports_and_cancel_stops():
    calls = []
    average_group(synthetic_group(), progress=lambda d, t, m: calls.append((d, t)))
    # 6 channels of LA and of NA, and of the rotation-space twins the 3D flag measures them with
    assert calls[-1][0] == calls[-1][1] == 24 and all(a <= b for (a, _), (b, _) in zip(calls, calls[1:]))
    with pytest.raises(AveragingCancelled):
        average_group(synthetic_group(), cancel=lambda: True)


def test_bad_groups_raise_group_error():
    recs = synthetic_group(3)
    with pytest.raises(GroupError, match="at least 2"):
        average_group(recs[:1])
    other = Skeleton((SKELETON.joints[0], Joint("Leg", 0, (1, 0, 0), ("Rz", "Ry", "Rx"))))
    with pytest.raises(GroupError, match="does not match"):
        average_group([recs[0], Recording(other, 0.01, recs[1].motion)])
    broken = recs[1].with_motion(recs[1].motion.copy())
    broken.motion[5, 6] = np.nan
    with pytest.raises(GroupError, match="NaN"):
        average_group([recs[0], broken])
    with pytest.raises(GroupError, match="reference"):
        average_group(recs, AveragingParameters(reference=7))
    # each message, and the group it is about
    with pytest.raises(GroupError) as error:
        preprocess_group(GroupInput.from_recordings(recs, path="kicks/mae_geri"), AveragingParameters(reference=7))
    assert str(error.value) == "kicks/mae_geri: reference recording 8 is not among the 3"
    with pytest.raises(GroupError) as error:
        preprocess_group(
            GroupInput.from_recordings(recs, path="kicks/mae_geri"), AveragingParameters(channel_set="paper16")
        )
    assert error.value.message.startswith("channel set paper16 needs joints missing here")
    assert str(error.value).startswith("kicks/mae_geri: channel set paper16")


@pytest.mark.real_data
def test_real_group_paper16(real_session1):
    group = load_group(real_session1 / "mae_geri_left", real_session1)
    result = average_group(group, AveragingParameters(channel_set="paper16"))
    assert len(result.channels) == 48 and result.frames == 152
    assert result.recording_names[0] == "mae_geri_left/sample0.bvh"
    rmsd = [result.metrics["la"][c].rmsd for c in result.channels]
    assert 0 < np.median(rmsd) < 10
    np.testing.assert_allclose(
        result.metrics["la"]["Hips.Rz"].rmsd_per_recording,
        rmsd_per_recording(result.curves["la"]["Hips.Rz"], result.stages["Hips.Rz"].rescaled),
    )


# ---- the steps, one by one -------------------------------------------------------------------


def prepared_group(k=5, flip=(), parameters=AveragingParameters()):
    return preprocess_group(GroupInput.from_recordings(synthetic_group(k, flip=flip), path="g"), parameters)


def test_preprocess_resamples_to_the_longest_and_runs_alg2_and_3_per_channel():
    recordings = synthetic_group(5)
    parameters = AveragingParameters(reference=2, correction_tolerance=100.0)
    prepared = preprocess_group(GroupInput.from_recordings(recordings, path="g"), parameters)
    frames = max(r.frames for r in recordings)
    assert prepared.frames == frames and prepared.stack.shape == (5, frames, 9)
    for k, recording in enumerate(recordings):  # nearest-neighbour indices of docs/method.md §3
        index = np.rint(np.arange(frames) * (recording.frames - 1) / (frames - 1)).astype(int)
        np.testing.assert_array_equal(prepared.sources[k].motion, recording.motion[index])
    column = SKELETON.channel_index("Hips.Rz")
    expected = rescale(correct(prepared.stack[:, :, column], 100.0), 2, parameters.rescaling_tolerance)
    np.testing.assert_array_equal(prepared.stages["Hips.Rz"].rescaled, expected)
    assert prepared.channels == SKELETON.rotation_channel_names


def test_average_step_equals_each_method_run_on_its_own():
    prepared = prepared_group()
    parameters = AveragingParameters(dba_iterations=7, dtw_window=12)
    averages = average(prepared, parameters)
    curves, variances, seconds = averages.curves, averages.variances, averages.seconds
    assert list(curves) == ["la", "na"] and list(curves["la"]) == prepared.channels
    assert list(averages.motions) == ["la-rot", "na-rot"]  # the twins of the 3D flag: run, not templates
    for c in prepared.channels:
        rescaled = prepared.stages[c].rescaled
        fit = fit_local_level(rescaled.T, shared_variance=True)
        np.testing.assert_array_equal(curves["la"][c], fit.mean)
        np.testing.assert_array_equal(variances["la"][c], fit.var)
        np.testing.assert_array_equal(curves["na"][c], na_average(rescaled, max_iter=7, tol=1e-5, window=12).average)
    assert variances["na"] == {} and seconds["la"] > 0 and seconds["na"] > 0


def test_measure_and_flag_steps_equal_the_per_channel_functions():
    prepared = prepared_group(flip=(1, 3))
    parameters = AveragingParameters()
    curves = average(prepared, parameters).curves
    metrics = measure(prepared, curves)
    expected_flags = []
    for c in prepared.channels:
        for m in curves:
            direct = channel_metrics(curves[m][c], prepared.stages[c].rescaled)
            np.testing.assert_array_equal(metrics[m][c].rmsd_per_recording, direct.rmsd_per_recording)
            np.testing.assert_array_equal(metrics[m][c].dtwn_per_recording, direct.dtwn_per_recording)
        expected_flags += flag_channel(
            c,
            prepared.stages[c],
            {m: curves[m][c] for m in curves},
            {m: metrics[m][c] for m in curves},
            correction_tolerance=120.0,
            outlier_factor=3.0,
            outlier_floor=10.0,
            frame_time=prepared.input.recordings[0].frame_time,
        )
    flags = flag(prepared, curves, metrics, parameters)
    assert flags == expected_flags and any(f.channel == "Arm.Rz" for f in flags)


def test_average_group_is_the_four_steps():
    recordings = synthetic_group(5, flip=(2,))
    result = average_group(recordings, group_path="g")
    prepared = preprocess_group(GroupInput.from_recordings(recordings, path="g"), AveragingParameters())
    averages = average(prepared, AveragingParameters())
    curves = averages.curves
    metrics = measure(prepared, curves)
    for m in curves:
        for c in prepared.channels:
            np.testing.assert_array_equal(result.curves[m][c], curves[m][c])
            assert result.metrics[m][c].rmsd == metrics[m][c].rmsd
    for m, motion in averages.motions.items():
        np.testing.assert_array_equal(result.rotation_motion[m], motion)
    templates = {m: result.template(m).motion for m in ("la", "na", "la-rot", "na-rot")}
    measured = measure_templates(prepared.poses, prepared.skeleton, templates)
    assert list(result.pose_errors) == list(measured)
    for m, errors in measured.items():
        for measure_name in ("aligned", "plain"):
            np.testing.assert_array_equal(
                result.pose_errors[m].by(measure_name).mpjpe_per_joint, errors.by(measure_name).mpjpe_per_joint
            )
    assert result.flags == flag(prepared, curves, metrics, AveragingParameters(), pose_errors=measured)


def _whole_body_mean(prepared):
    """A method that yields every channel from one task, as a rotation-space method does."""
    return MethodOutput({c: prepared.stages[c].rescaled.mean(axis=0) for c in prepared.channels})


def test_a_whole_body_method_is_one_registered_planner(monkeypatch):
    method = AveragingMethod(
        "mean",
        "Mean",
        "Mean",
        "#009E73",
        lambda prepared, _parameters: [Task(tuple(prepared.channels), _whole_body_mean, (prepared,))],
    )
    monkeypatch.setattr(methods, "_METHODS", [*methods.methods(), method])
    calls = []
    recordings = synthetic_group(4)
    result = average_group(
        recordings,
        AveragingParameters(methods=("la", "mean"), geodesic_threshold=None),
        progress=lambda d, t, m: calls.append((d, t, m)),
    )
    assert result.methods == ("la", "mean")
    for c in result.channels:
        np.testing.assert_allclose(result.curves["mean"][c], result.stages[c].rescaled.mean(axis=0))
        assert result.metrics["mean"][c].rmsd == pytest.approx(
            float(rmsd_per_recording(result.curves["mean"][c], result.stages[c].rescaled).mean())
        )
    assert result.template("mean").motion.shape == (result.frames, 9)
    assert calls[-1][:2] == (12, 12) and calls[-1][2].startswith("Mean")


def test_group_input_from_a_group_with_broken_files_names_what_is_left_out(tmp_path):
    from mocap_studio.core.bvh import write_bvh
    from mocap_studio.core.dataset import scan_dataset

    for i, recording in enumerate(synthetic_group(3)):
        write_bvh(recording, tmp_path / "kick" / f"take{i}.bvh")
    (tmp_path / "kick" / "take9.bvh").write_text("HIERARCHY\nROOT Hips\n{\n")
    [group] = scan_dataset(tmp_path).groups
    with pytest.raises(GroupError, match="take9.bvh"):
        average_group(group)  # a group is refused as it is; its input leaves the file out, saying so
    group_input = GroupInput.from_group(group)
    assert group_input.names == ("kick/take0.bvh", "kick/take1.bvh", "kick/take2.bvh")
    assert [left.name for left in group_input.left_out] == ["kick/take9.bvh"]
    result = average_group(group_input)
    assert result.group_path == "kick" and result.recording_names == list(group_input.names)
    assert any(w.startswith("left out kick/take9.bvh: ") for w in result.warnings)

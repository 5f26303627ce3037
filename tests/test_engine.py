"""average_group and LCAC: shapes, metrics, flags, edits, progress and cancel, bad groups."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.angles import angular_difference, wrap
from mocap_studio.core.dataset import load_group
from mocap_studio.core.engine import (
    AveragingCancelled,
    apply_lcac,
    average_group,
    default_companion,
    redo_lcac,
    set_manual_flag,
    undo_lcac,
)
from mocap_studio.core.errors import GroupError
from mocap_studio.core.la import fit_local_level
from mocap_studio.core.lcac import last_chance_correction, warp_onto_reference
from mocap_studio.core.metrics import rmsd_per_recording
from mocap_studio.core.recording import Recording
from mocap_studio.core.results import AveragingParameters
from mocap_studio.core.skeleton import Joint, Skeleton
from mocap_studio.kernels.dtw import dtw_distance

SKELETON = Skeleton((
    Joint("Hips", -1, (0, 0, 0), ("Dx", "Dy", "Dz", "Rz", "Ry", "Rx")),
    Joint("Arm", 0, (10, 0, 0), ("Rz", "Ry", "Rx"), end_sites=((5, 0, 0),)),
))  # fmt: skip


def synthetic_group(k=6, seed=0, flip=()):
    """K recordings of one motion with time warps; recordings in ``flip`` take a 180° branch."""
    rng = np.random.default_rng(seed)
    recordings = []
    for i in range(k):
        n = int(rng.integers(80, 100))
        u = np.linspace(0, 1, n) ** rng.uniform(0.9, 1.1)
        motion = np.zeros((n, 9))
        motion[:, 1] = 90
        motion[:, 3] = wrap(150 + 80 * np.sin(np.pi * u))  # Hips yaw crossing ±180
        motion[:, 4] = 20 * np.sin(2 * np.pi * u)
        motion[:, 6] = 60 * np.sin(np.pi * u) + rng.normal(0, 0.5, n)  # Arm.Rz
        motion[:, 7] = 30 * np.cos(np.pi * u) + rng.normal(0, 0.5, n)
        motion[:, 8] = 10 * u
        if i in flip:
            segment = slice(n // 3, 2 * n // 3)
            motion[segment, 6] = wrap(motion[segment, 6] + 180)
        recordings.append(Recording(SKELETON, 0.01, motion, warnings=[]))
    return recordings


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
    edit = apply_lcac(result, "Arm.Rz", companion="Arm.Ry")
    after = np.sqrt(np.mean(angular_difference(result.curves["la"]["Arm.Rz"], truth) ** 2))
    assert before > 20 and after < 5, (before, after)
    assert edit.metrics_after["la"].rmsd < edit.metrics_before["la"].rmsd
    assert result.edits == [edit]
    undo_lcac(result, edit)
    np.testing.assert_array_equal(result.curves["la"]["Arm.Rz"], result.unedited_curves["la"]["Arm.Rz"])
    assert result.metrics["la"]["Arm.Rz"].rmsd == pytest.approx(edit.metrics_before["la"].rmsd)
    redo_lcac(result, edit)
    assert result.metrics["la"]["Arm.Rz"].rmsd == pytest.approx(edit.metrics_after["la"].rmsd)


def test_lcac_flagged_option_applies_to_every_flagged_channel():
    result = average_group(synthetic_group(flip=(1, 3)), AveragingParameters(lcac="flagged"))
    assert {e.channel for e in result.edits} == set(result.flagged_channels())
    assert all(e.targets == ("la", "na") for e in result.edits)


def test_default_companion_is_the_sibling_whose_sine_varies_most():
    result = average_group(synthetic_group())
    # Arm.Ry swings ±30° (cos), Arm.Rx only 0..10°: Ry's sine varies more
    assert default_companion(result, "Arm.Rz") == "Arm.Ry"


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
    set_manual_flag(result, "Hips.Rx", True)
    set_manual_flag(result, "Arm.Rz", False)
    flagged = result.flagged_channels()
    assert "Hips.Rx" in flagged and "Arm.Rz" not in flagged
    set_manual_flag(result, "Arm.Rz", None)
    assert "Arm.Rz" in result.flagged_channels()


def test_progress_reports_and_cancel_stops():
    calls = []
    average_group(synthetic_group(), progress=lambda d, t, m: calls.append((d, t)))
    assert calls[-1][0] == calls[-1][1] == 12 and all(a <= b for (a, _), (b, _) in zip(calls, calls[1:]))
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

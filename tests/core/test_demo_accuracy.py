"""How the engine does on the demo dataset, measured against the truth its manifest holds:
preprocessing repairs the wrap-arounds, LA and NA land on the truth, flagging finds exactly the
injected correction failures and LCAC repairs them.

What the generator writes is tests/test_demo_generator.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mocap_studio.core.angles import CORRECTION_TOLERANCE
from mocap_studio.core.dataset import load_group, scan_dataset
from mocap_studio.core.edits import LcacEdit, apply_edit
from mocap_studio.core.engine import average_group
from mocap_studio.core.la import fit_local_level
from mocap_studio.core.preprocessing import preprocess_channel, resample_motion
from support.demo import injected_failures, manifest_of, rmsd, truths

FEW_DEGREES = 5.0  # "within a few degrees" of the truth
FAR_OFF = 20.0  # a failed channel group's LA is at least this far from the truth


@pytest.fixture(scope="module")
def averaged(demo_dataset):
    return {g.path: average_group(g) for g in scan_dataset(demo_dataset).groups}


def group_stages(root: Path):
    """Per technique group: (manifest entry, {channel: ChannelStages}) on the common L-frame axis."""
    for entry in manifest_of(root)["groups"]:
        group = load_group(root / entry["path"], root)
        assert not group.errors and not group.warnings
        skeleton = group.recordings[0].skeleton
        resampled = np.stack([resample_motion(r.motion, entry["frames"]) for r in group.recordings])
        yield entry, {c: preprocess_channel(resampled[:, :, skeleton.channel_index(c)]) for c in entry["truth"]}


# ---- preprocessing and LA, channel by channel --------------------------------------------------


def test_correction_repairs_the_hips_yaw_crossing_180(demo_any):
    crossing = [(e, s) for e, s in group_stages(demo_any) if "Hips.Rz" in e["channels_crossing_180"]]
    assert crossing
    for entry, stages in crossing:
        hips = stages["Hips.Rz"]
        assert np.abs(np.diff(hips.rescaled, axis=1)).max() < CORRECTION_TOLERANCE
        truth = entry["truth"]["Hips.Rz"]
        assert rmsd(hips.rescaled.mean(axis=0), truth) < FEW_DEGREES
        assert rmsd(fit_local_level(hips.rescaled.T).mean, truth) < FEW_DEGREES


def test_injected_failures_fail_and_every_other_channel_group_passes(demo_any):
    failures = injected_failures(demo_any)
    assert len(failures) >= 2
    passed = failed = 0
    for entry, stages in group_stages(demo_any):
        for channel, stage in stages.items():
            truth = entry["truth"][channel]
            la = fit_local_level(stage.rescaled.T).mean
            plain = stage.rescaled.mean(axis=0)
            where = f"{entry['path']} {channel}"
            if (entry["path"], channel) in failures:
                assert rmsd(la, truth) > FAR_OFF, where
                assert rmsd(plain, truth) > FAR_OFF, where
                failed += 1
            else:
                assert rmsd(la, truth) < FEW_DEGREES, where
                assert rmsd(plain, truth) < FEW_DEGREES, where
                assert np.abs(np.diff(stage.rescaled, axis=1)).max() <= CORRECTION_TOLERANCE, where
                assert np.abs(stage.rescaled - np.median(stage.rescaled, axis=0)).max() <= 180.0, where
                passed += 1
    assert failed == len(failures)
    assert passed >= 5 * 57


# ---- the engine, group by group ------------------------------------------------------------------


def test_templates_match_the_truth_where_correction_works(averaged, demo_dataset):
    truth, failures = truths(demo_dataset), injected_failures(demo_dataset)
    assert len(averaged) >= 5
    for path, result in averaged.items():
        for channel in result.channels:
            if (path, channel) in failures:
                continue
            t = truth[path][channel]
            assert rmsd(result.curves["la"][channel], t) < 3.0, (path, channel)
            # NA keeps the medoid's timing, so fast channels carry a time shift: allow 10% of the range
            assert rmsd(result.curves["na"][channel], t) < max(3.0, 0.1 * np.ptp(t)), (path, channel)


def test_flagging_finds_exactly_the_injected_failures(averaged, demo_dataset):
    """Every correction failure, and besides them only the outlier rule on a joint the manifest
    says moves late (a repetition 0.1 s late on a fast joint is an outlier there), naming
    exactly the late repetition."""
    flagged = {(path, c) for path, r in averaged.items() for c in r.flagged_channels()}
    failures = injected_failures(demo_dataset)
    late = {
        (g["path"], e["joint"]): {r["file"] for r in e["recordings"]}
        for g in manifest_of(demo_dataset)["groups"]
        for e in g["technique_errors"]
        if e["kind"] == "late"
    }
    assert failures <= flagged, f"missed: {failures - flagged}"
    for path, channel in flagged - failures:
        joint = channel.split(".")[0]
        assert (path, joint) in late, f"false flag: {path} {channel}"
        result = averaged[path]
        for flag in result.flags_of(channel):
            named = {result.recording_names[k].rsplit("/", 1)[-1] for k in flag.recordings}
            assert flag.kind == "outlier" and named == late[path, joint], flag


def test_lcac_repairs_the_injected_failures(averaged, demo_dataset):
    truth, failures = truths(demo_dataset), injected_failures(demo_dataset)
    for path, channel in sorted(failures):
        result = averaged[path]
        t = truth[path][channel]
        assert rmsd(result.curves["la"][channel], t) > 15.0, (path, channel)
        na_before = result.curves["na"][channel].copy()
        record = apply_edit(result, LcacEdit.on(result, channel, targets=("la",)))
        assert rmsd(result.curves["la"][channel], t) < FEW_DEGREES, (path, channel)
        np.testing.assert_array_equal(result.curves["na"][channel], na_before)  # only the chosen template
        assert record.after["la"][channel].rmsd < record.before["la"][channel].rmsd

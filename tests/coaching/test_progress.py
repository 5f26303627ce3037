"""Progress across sessions (coaching/progress.py): two demo "sessions" (seeds 0 and 1, so the
templates differ a little), a technique only one of them holds, the template's change per joint
against a naive reference, the consistency verdict, and the real sessions 1 and 2."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from mocap_studio.coaching.progress import aligned_templates, session_progress
from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.pose_positions import root_relative_positions, skeleton_arrays
from support.naive_pose import naive_alignment
from support.rotation_support import wxyz_to_scipy

BOTH = ("punches/tsuki_right", "blocks/gedan_barai_left")


@pytest.fixture(scope="module")
def two_sessions(demo_dataset, demo_seed1, tmp_path_factory):
    root = tmp_path_factory.mktemp("athlete")
    for session, demo, only in (("week1", demo_dataset, "stances/kiba_dachi"), ("week2", demo_seed1, None)):
        for group in BOTH + ((only,) if only else ()):
            shutil.copytree(demo / group, root / session / group)
    return root


@pytest.fixture(scope="module")
def progress(two_sessions):
    return session_progress([two_sessions / "week1", two_sessions / "week2"])


def naive_change(earlier, later) -> np.ndarray:
    """Per joint: the mean over the earlier template's frames of the mean geodesic angle to the
    later template's frames the pose alignment pairs with it (loops, scipy's rotations)."""
    parents, offsets = skeleton_arrays(earlier.template.skeleton)
    a, b = earlier.quaternions, later.quaternions
    _, path = naive_alignment(
        root_relative_positions(a, parents, offsets), root_relative_positions(b, parents, offsets)
    )
    angles = {i: [] for i in range(len(a))}
    for i, j in path:
        relative = wxyz_to_scipy(a[i]).inv() * wxyz_to_scipy(b[j])
        angles[int(i)].append(np.degrees(relative.magnitude()))
    return np.mean([np.mean(angles[i], axis=0) for i in range(len(a))], axis=0)


def test_every_technique_of_any_session_with_the_missing_ones_said(progress):
    assert progress.sessions == ("week1", "week2") and progress.template == "na-rot"
    assert [t.technique for t in progress.techniques] == sorted(BOTH + ("stances/kiba_dachi",))
    stance = next(t for t in progress.techniques if t.technique == "stances/kiba_dachi")
    assert stance.missing == [1] and not stance.changes
    data = json.loads(json.dumps(progress.to_json(), allow_nan=False))
    assert next(t for t in data["techniques"] if t["technique"] == "stances/kiba_dachi")["missing"] == ["week2"]


def test_the_templates_change_per_joint_equals_the_naive_reference(progress):
    for technique in progress.techniques:
        if technique.technique not in BOTH:
            continue
        [change] = technique.changes
        earlier, later = technique.entries
        expected = naive_change(earlier, later)
        np.testing.assert_allclose([j.degrees for j in change.joints], expected, atol=1e-6)
        assert change.degrees == pytest.approx(expected.mean())
        for joint in change.joints:
            assert joint.largest >= joint.degrees and 0 <= joint.at < earlier.template.frames * 0.01
        before, after = earlier.consistency.mean, later.consistency.mean
        assert change.consistency == (before, after)
        word = "more" if after < 0.95 * before else "less" if after > 1.05 * before else "about as"
        assert change.verdict.startswith(word)


def test_the_templates_side_by_side_share_the_first_ones_time_axis(progress):
    technique = next(t for t in progress.techniques if t.technique == BOTH[0])
    templates = aligned_templates(technique)
    assert [s for s, _ in templates] == ["week1", "week2"]
    first, second = (r for _, r in templates)
    assert first.frames == second.frames == technique.entries[0].template.frames
    rows = {tuple(row) for row in np.round(technique.entries[1].template.motion, 9)}
    assert all(tuple(row) in rows for row in np.round(second.motion, 9))  # the later template's own frames


def test_fewer_than_two_sessions_or_a_missing_folder_is_a_clear_error(two_sessions):
    with pytest.raises(MocapInputError, match="at least two session folders"):
        session_progress([two_sessions / "week1"])
    with pytest.raises(MocapInputError, match="no such folder"):
        session_progress([two_sessions / "week1", two_sessions / "week9"])


@pytest.mark.slow
def test_sessions_1_and_2_give_every_technique_a_change(real_session1, real_session2):
    progress = session_progress([real_session1, real_session2])
    assert len(progress.techniques) == 12
    for technique in progress.techniques:
        assert not technique.missing and len(technique.changes) == 1
        [change] = technique.changes
        assert change.error is None and 0 < change.degrees < 90
        assert change.verdict in ("more consistent", "less consistent", "about as consistent")

"""core/flagging.py (docs/method.md §7): each rule against its naive statement in tests/support/naive.py.

A rule's flag is checked for what it finds (kind, recordings, method) and for the facts its
reason tells the user (which recording, how far, where).
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mocap_studio.core.flagging import (
    flag_channel,
    geodesic_3d_flags,
    outlier_flags,
    period_disagreement_flags,
    recording_label,
    residual_jump_flags,
)
from mocap_studio.core.metrics3d import PoseErrors
from mocap_studio.core.pose_measures import TemplateErrors
from mocap_studio.core.preprocessing import ChannelStages
from mocap_studio.core.results import ChannelMetrics
from support import fixed_examples, naive
from support.rotation_support import random_skeleton
from support.strategies import grid_angle, grid_groups

CHANNEL = "LeftArm.Rz"


def stages_of(rescaled) -> ChannelStages:
    rescaled = np.asarray(rescaled, dtype=np.float64)
    return ChannelStages(raw=np.mod(rescaled + 180.0, 360.0) - 180.0, corrected=rescaled.copy(), rescaled=rescaled)


def metrics_of(per_recording) -> ChannelMetrics:
    per = np.asarray(per_recording, dtype=np.float64)
    return ChannelMetrics(
        rmsd=float(per.mean()), dtwn=0.0, rmsd_per_recording=per, dtwn_per_recording=np.zeros_like(per)
    )


def numbers(text: str) -> list[float]:
    return [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", text)]


def test_recordings_are_named_from_x1():
    assert [recording_label(k) for k in (0, 1, 9)] == ["X1", "X2", "X10"]


# ---- residual jump ----------------------------------------------------------------------------


@st.composite
def templates(draw, length):
    methods = draw(st.lists(st.sampled_from(["la", "na"]), unique=True, max_size=2))
    return {m: np.array(draw(st.lists(grid_angle, min_size=length, max_size=length))) for m in methods}


@pytest.mark.slow
@fixed_examples(150)
@given(grid_groups(max_length=12), st.sampled_from([120.0, 60.0, 200.0]), st.data())
def test_residual_jump_finds_the_recordings_and_templates_that_still_jump(group, tolerance, data):
    rescaled, _ = group
    curves = data.draw(templates(rescaled.shape[1]))
    flags = residual_jump_flags(CHANNEL, stages_of(rescaled), curves, tolerance)
    jumping, methods = naive.residual_jumps(rescaled, curves, tolerance)
    assert all(f.channel == CHANNEL and f.kind == "residual_jump" for f in flags)
    recording_flags = [f for f in flags if f.method is None]
    template_flags = [f for f in flags if f.method is not None]
    assert [f.recordings for f in recording_flags] == ([tuple(jumping)] if jumping else [])
    assert [f.method for f in template_flags] == methods and all(f.recordings == () for f in template_flags)
    if jumping:
        k = jumping[0]
        size, t = naive.largest_step(rescaled[k])
        reason = recording_flags[0].reason
        assert all(recording_label(i) in reason for i in jumping)
        assert (
            f"{recording_label(k)}: {size:.0f}° between frames {t + 1} and {t + 2}" in reason
        )  # counted from 1, as the 3D view
        assert f"{tolerance:g}°" in reason
    for flag in template_flags:
        size, t = naive.largest_step(curves[flag.method])
        assert numbers(flag.reason) == [round(size), t + 1, t + 2]


def test_residual_jump_is_strictly_more_than_the_tolerance():
    rescaled = [[0.0, 120.0, 0.0], [0.0, 120.125, 120.125], [0.0, 10.0, 20.0]]
    curves = {"la": np.array([0.0, -120.0, 0.0]), "na": np.array([0.0, 0.0, -121.0])}
    flags = residual_jump_flags(CHANNEL, stages_of(rescaled), curves, 120.0)
    assert [(f.recordings, f.method) for f in flags] == [((1,), None), ((), "na")]
    assert "X2 still jumps after correction (X2: 120° between frames 1 and 2; τc = 120°)" == flags[0].reason
    assert "the NA template jumps by 121° between frames 2 and 3" == flags[1].reason


def test_residual_jump_names_every_jumping_recording_and_the_first_ones_worst_step():
    rescaled = [[0.0, 1.0, 2.0, 3.0], [0.0, 10.0, 200.0, 0.0], [0.0, 0.0, 0.0, 300.0]]
    (flag,) = residual_jump_flags(CHANNEL, stages_of(rescaled), {}, 120.0)
    assert flag.recordings == (1, 2)
    assert flag.reason.startswith("X2, X3 still jump after correction (X2: 200° between frames 3 and 4")


def test_residual_jump_of_a_single_frame_group_finds_nothing():
    assert residual_jump_flags(CHANNEL, stages_of([[500.0], [-500.0]]), {"la": np.array([0.0])}, 120.0) == []


# ---- period disagreement ----------------------------------------------------------------------


@pytest.mark.slow
@fixed_examples(150)
@given(grid_groups(max_length=12))
def test_period_disagreement_finds_samples_far_from_the_median(group):
    rescaled, _ = group
    flags = period_disagreement_flags(CHANNEL, stages_of(rescaled))
    involved, frames, largest = naive.period_disagreement(rescaled)
    if not involved:
        assert flags == []
        return
    (flag,) = flags
    assert flag.kind == "period_disagreement" and flag.channel == CHANNEL and flag.method is None
    assert flag.recordings == tuple(involved)
    assert f" in {frames} frame{'s' if frames != 1 else ''} " in flag.reason
    assert flag.reason.endswith(f"(largest {largest:.0f}°)")
    assert flag.reason.startswith(", ".join(recording_label(k) for k in involved) + " lie more than 180°")


def test_period_disagreement_uses_the_median_of_an_even_group_and_is_strict():
    # K = 4: the median of 0, 0, 360, 400 is 180, so only 400 (220 away) is far; 0 is exactly 180 away
    rescaled = [[0.0, 5.0], [0.0, 5.0], [360.0, 5.0], [400.0, 5.0]]
    (flag,) = period_disagreement_flags(CHANNEL, stages_of(rescaled))
    assert flag.recordings == (3,)
    assert flag.reason == "X4 lie more than 180° from the group's median in 1 frame after rescaling (largest 220°)"
    # K = 2: the median is the mean, so two recordings are far only when 360° or more apart
    assert period_disagreement_flags(CHANNEL, stages_of([[0.0, 0.0], [360.0, 359.0]])) == []
    (flag,) = period_disagreement_flags(CHANNEL, stages_of([[0.0, 0.0, 0.0], [361.0, 362.0, 1.0]]))
    assert flag.recordings == (0, 1) and " in 2 frames " in flag.reason


# ---- outlier ----------------------------------------------------------------------------------


@pytest.mark.slow
@fixed_examples(150)
@given(
    st.lists(st.lists(st.floats(0.0, 60.0, allow_nan=False), min_size=2, max_size=8), min_size=1, max_size=2),
    st.sampled_from([3.0, 2.0]),
    st.sampled_from([10.0, 0.5, 0.0]),
)
def test_outlier_is_far_above_the_median_and_above_the_floor(per_method, factor, floor):
    metrics = {m: metrics_of(per) for m, per in zip(("la", "na"), per_method)}
    flags = outlier_flags(CHANNEL, metrics, factor, floor)
    expected = [(m, tuple(naive.outliers(per, factor, floor))) for m, per in zip(("la", "na"), per_method)]
    assert [(f.method, f.recordings) for f in flags] == [(m, bad) for m, bad in expected if bad]
    for flag in flags:
        per = metrics[flag.method].rmsd_per_recording
        assert all(f"{recording_label(k)} ({per[k]:.1f}°)" in flag.reason for k in flag.recordings)
        assert f"exceeds {factor:g}× the group median ({naive.median(per):.1f}°)" in flag.reason
        assert f"the {flag.method.upper()} template" in flag.reason


def test_outlier_floor_keeps_tiny_deviations_quiet():
    metrics = {"la": metrics_of([0.3, 0.2, 0.3, 1.0])}
    assert outlier_flags(CHANNEL, metrics, 3.0, 10.0) == []
    (flag,) = outlier_flags(CHANNEL, metrics, 3.0, 0.5)
    assert flag.recordings == (3,) and flag.kind == "outlier" and flag.method == "la"
    # strictly more than factor × median, and than the floor: 0.75 = 3 × 0.25 and 10 = floor are no outliers
    assert outlier_flags(CHANNEL, {"la": metrics_of([0.25, 0.25, 0.75])}, 3.0, 0.0) == []
    assert outlier_flags(CHANNEL, {"la": metrics_of([1.0, 1.0, 10.0])}, 3.0, 10.0) == []
    assert len(outlier_flags(CHANNEL, {"la": metrics_of([1.0, 1.0, 10.125])}, 3.0, 10.0)) == 1


def test_outliers_of_both_templates_are_reported_each():
    metrics = {"la": metrics_of([2.0, 2.0, 40.0, 2.0]), "na": metrics_of([30.0, 3.0, 3.0, 3.0])}
    flags = outlier_flags(CHANNEL, metrics, 3.0, 10.0)
    assert [(f.method, f.recordings) for f in flags] == [("la", (2,)), ("na", (0,))]


# ---- the rules together -----------------------------------------------------------------------


def test_flag_channel_runs_every_rule_with_its_own_parameter():
    rescaled = np.array([[0.0, 10.0, 20.0, 30.0], [0.0, 100.0, 20.0, 30.0], [0.0, 10.0, 400.0, 30.0]])
    curves = {"la": np.array([0.0, 10.0, 20.0, 30.0])}
    metrics = {"la": metrics_of([1.0, 1.0, 9.0])}
    flags = flag_channel(
        CHANNEL, stages_of(rescaled), curves, metrics, correction_tolerance=95.0, outlier_factor=2.0, outlier_floor=5.0
    )
    assert [(f.kind, f.recordings) for f in flags] == [
        ("residual_jump", (1, 2)),
        ("period_disagreement", (2,)),
        ("outlier", (2,)),
    ]
    quiet = flag_channel(
        CHANNEL,
        stages_of(rescaled[:2]),
        curves,
        {"la": metrics_of([1.0, 1.0])},
        correction_tolerance=120.0,
        outlier_factor=3.0,
        outlier_floor=10.0,
    )
    assert quiet == []


# ---- the fourth rule (docs/method.md §13): a joint's paper template far from the recordings in 3D --------


def template_errors(plain, aligned) -> TemplateErrors:
    """Geodesic errors (K, J) by the two measures; the rule reads nothing else."""

    def errors(geodesic):
        k, j = geodesic.shape
        return PoseErrors(np.zeros((k, j)), geodesic, np.zeros((3, j)), np.zeros((3, j)))

    return TemplateErrors(aligned=errors(aligned), plain=errors(plain))


def naive_geodesic_3d_flags(pose_errors, skeleton, channels, threshold):
    """docs/method.md §13 read literally: LA by the plain measure, NA by the aligned one, each against its
    rotation-space twin; a joint whose mean gap exceeds the threshold names its averaged
    rotation channels, with the recordings whose own gap exceeds it."""
    found = []
    for method, twin, measure in (("la", "la-rot", "plain"), ("na", "na-rot", "aligned")):
        if method not in pose_errors or twin not in pose_errors:
            continue
        paper = getattr(pose_errors[method], measure).geodesic_per_joint
        rotation = getattr(pose_errors[twin], measure).geodesic_per_joint
        for j, joint in enumerate(skeleton.joints):
            gaps = [paper[k][j] - rotation[k][j] for k in range(len(paper))]
            named = [
                f"{joint.name}.{c}" for c in joint.channels if c.startswith("R") and f"{joint.name}.{c}" in channels
            ]
            if sum(gaps) / len(gaps) > threshold and named:
                over = tuple(k for k, g in enumerate(gaps) if g > threshold)
                found += [(c, method, over) for c in named]
    return found


@fixed_examples(30)
@given(st.integers(0, 10_000), st.sets(st.sampled_from(["la", "la-rot", "na", "na-rot"])))
def test_the_fourth_rule_equals_spec_13(seed, methods):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, joints=5)
    every = [f"{j.name}.{c}" for j in skeleton.joints for c in j.channels if c.startswith("R")]
    channels = [c for c in every if rng.random() < 0.7]
    # the two measures disagree on purpose: a rule reading the wrong one flags other joints
    pose_errors = {m: template_errors(rng.uniform(0, 40, (4, 5)), rng.uniform(0, 40, (4, 5))) for m in sorted(methods)}
    flags = geodesic_3d_flags(pose_errors, skeleton, channels, threshold=8.0)
    assert [(f.channel, f.method, f.recordings) for f in flags] == naive_geodesic_3d_flags(
        pose_errors, skeleton, channels, 8.0
    )
    assert all(f.kind == "geodesic_3d" for f in flags)


def test_the_fourth_rule_needs_the_paper_template_and_its_twin():
    skeleton = random_skeleton(np.random.default_rng(3), joints=2)
    channels = [f"{j.name}.{c}" for j in skeleton.joints for c in j.channels if c.startswith("R")]
    far, near = np.full((3, 2), 30.0), np.zeros((3, 2))
    complete = {"la": template_errors(far, far), "la-rot": template_errors(near, near)}
    assert {f.channel for f in geodesic_3d_flags(complete, skeleton, channels, 8.0)} == set(channels)
    for alone in ({"la": complete["la"]}, {"la-rot": complete["la-rot"]}, {"na": complete["la"]}):
        assert geodesic_3d_flags(alone, skeleton, channels, 8.0) == []

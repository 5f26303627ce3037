"""core/preprocessing.py (docs/method.md §3) against the naive resampling and Alg. 2–3 of tests/support/naive.py."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mocap_studio.core.angles import wrap
from mocap_studio.core.preprocessing import ChannelStages, preprocess_channel, resample_indices, resample_motion
from support import fixed_examples, naive
from support.real_data import BANDAI_CROSSING, SHORIN_CROSSING, group_channels
from support.strategies import grid_groups

# ---- step 1: nearest-neighbour resampling --------------------------------------------------------


@pytest.mark.slow
@fixed_examples(200)
@given(st.integers(1, 400), st.integers(1, 400))
def test_resample_indices_equal_the_rule(source, target):
    ours = resample_indices(source, target)
    assert ours.dtype == np.int64 and ours.shape == (target,)
    assert ours.tolist() == naive.resample_indices(source, target)


def test_resampling_edges():
    assert resample_indices(7, 1).tolist() == [0]  # a one-frame target: the first frame
    assert resample_indices(1, 4).tolist() == [0, 0, 0, 0]  # a one-frame source, repeated
    assert resample_indices(9, 2).tolist() == [0, 8]  # two frames: the ends
    assert resample_indices(5, 9).tolist() == [0, 0, 1, 2, 2, 2, 3, 4, 4]  # halves round to even
    assert resample_indices(227, 227).tolist() == list(range(227))
    assert resample_indices(10, 4).tolist() == [0, 3, 6, 9]  # fewer frames: every third


def test_resample_motion_takes_whole_frames():
    motion = np.arange(30.0).reshape(10, 3)
    out = resample_motion(motion, 17)
    assert out.shape == (17, 3)
    np.testing.assert_array_equal(out, motion[naive.resample_indices(10, 17)])
    np.testing.assert_array_equal(resample_motion(motion, 1), motion[:1])
    np.testing.assert_array_equal(resample_motion(list(motion), 10), motion)


# ---- steps 2–4: the stages of one channel --------------------------------------------------------


def _naive_stages(raw, correction_tolerance=120.0, rescaling_tolerance=300.0, reference=0):
    corrected = [naive.correct(row, correction_tolerance) for row in raw]
    return corrected, naive.rescale(corrected, reference, rescaling_tolerance)


@pytest.mark.slow
@fixed_examples(120)
@given(grid_groups(), st.sampled_from([(120.0, 300.0), (90.0, 250.0)]))
def test_stages_equal_alg2_then_alg3(group, tolerances):
    raw, reference = group
    stages = preprocess_channel(raw, *tolerances, reference=reference)
    corrected, rescaled = _naive_stages(raw, *tolerances, reference=reference)
    assert isinstance(stages, ChannelStages)
    np.testing.assert_array_equal(stages.raw, raw)
    np.testing.assert_array_equal(stages.corrected, corrected)
    np.testing.assert_array_equal(stages.rescaled, rescaled)


def test_stages_are_float_arrays_whatever_the_input():
    stages = preprocess_channel([[170, -170, 10], [0, 5, 10]])
    for stage in (stages.raw, stages.corrected, stages.rescaled):
        assert isinstance(stage, np.ndarray) and stage.dtype == np.float64 and stage.shape == (2, 3)
    np.testing.assert_array_equal(stages.rescaled, [[170.0, 190.0, 370.0], [0.0, 5.0, 370.0]])  # 370 − 10 > τr


def test_default_tolerances_and_reference_are_the_papers():
    # the defaults are visible: a 130° → −130° wrap (τc = 120) and a 310° gap (τr = 300)
    raw = np.array([[0.0, 0.0, 175.0, -175.0], [-310.0, 20.0, 160.0, -160.0], [5.0, 10.0, 130.0, -130.0]])
    stages = preprocess_channel(raw)
    corrected, rescaled = _naive_stages(raw)
    np.testing.assert_array_equal(stages.corrected, corrected)
    np.testing.assert_array_equal(stages.rescaled, rescaled)
    np.testing.assert_array_equal(stages.rescaled[1:], [[50.0, 20.0, 160.0, 200.0], [5.0, 10.0, 130.0, 230.0]])


def test_stages_of_real_crossings():
    for group, channel, _ in (SHORIN_CROSSING, BANDAI_CROSSING):
        (raw,) = group_channels(group, [channel])
        stages = preprocess_channel(raw, reference=2)
        corrected, rescaled = _naive_stages(raw, reference=2)
        np.testing.assert_allclose(stages.corrected, corrected, rtol=0, atol=1e-9)
        np.testing.assert_allclose(stages.rescaled, rescaled, rtol=0, atol=1e-9)


def test_correction_unwraps_a_yaw_crossing_180():
    truth = np.linspace(150, 230, 50)
    stages = preprocess_channel(np.stack([wrap(truth), wrap(truth + 5)]))
    np.testing.assert_allclose(stages.rescaled, [truth, truth + 5], atol=1e-9)

"""core/angles.py against the naive Alg. 1–3 and eq. 6 of tests/support/naive.py.

Inputs are the grid angles of tests/support/strategies.py (exact in floating point, edges
included), so the comparisons are exact.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mocap_studio.core.angles import (
    CORRECTION_TOLERANCE,
    RESCALING_TOLERANCE,
    angular_difference,
    circular_mean,
    correct,
    rescale,
    wrap,
)
from support import fixed_examples, naive
from support.real_data import BANDAI_CROSSING, SHORIN_CROSSING, group_channels
from support.strategies import grid_angle, grid_groups, grid_series


def test_tolerances_are_the_papers():
    assert CORRECTION_TOLERANCE == 120.0 and RESCALING_TOLERANCE == 300.0


# ---- Alg. 1 -------------------------------------------------------------------------------------


@pytest.mark.slow
@fixed_examples(150)
@given(st.lists(grid_angle, min_size=1, max_size=30))
def test_wrap_equals_alg1(values):
    out = wrap(np.array(values))
    np.testing.assert_array_equal(out, [naive.wrap(v) for v in values])
    assert np.all((out >= -180.0) & (out < 180.0))


def test_wrap_of_scalars_and_the_edges():
    assert wrap(180.0) == -180.0 and wrap(-180.0) == -180.0 and wrap(540.0) == -180.0
    assert wrap(179.875) == 179.875 and wrap(-180.125) == 179.875 and wrap(0.0) == 0.0
    assert wrap(-720.0) == 0.0 and wrap(1000.0) == naive.wrap(1000.0)


@pytest.mark.slow
@fixed_examples(100)
@given(st.lists(st.floats(-1e4, 1e4, allow_nan=False), min_size=1, max_size=30))
def test_wrap_of_any_float_is_alg1_up_to_rounding(values):
    out = wrap(np.array(values))
    expected = np.array([naive.wrap(v) for v in values])
    # np.mod and repeated subtraction round differently in the last bits, and a value one ulp
    # from −180 may land on either end of the period: compare on the circle
    np.testing.assert_allclose(angular_difference(out, expected), 0.0, atol=1e-9)


@pytest.mark.xfail(
    strict=True, reason="wrap(−180 − 1 ulp) returns 180.0, outside [−180, 180): np.mod(−2.8e−14, 360) rounds to 360.0"
)
def test_wrap_stays_below_180_a_hair_under_minus_180():
    just_below = np.nextafter(-180.0, -np.inf)
    assert wrap(just_below) < 180.0


# ---- Alg. 2 -------------------------------------------------------------------------------------


@pytest.mark.slow
@fixed_examples(200)
@given(grid_series, st.sampled_from([CORRECTION_TOLERANCE, 90.0, 150.0]))
def test_correct_equals_alg2_literally(values, tolerance):
    ours = correct(np.array(values), tolerance) if tolerance != CORRECTION_TOLERANCE else correct(np.array(values))
    np.testing.assert_array_equal(ours, naive.correct(values, tolerance))


@pytest.mark.slow
@fixed_examples(60)
@given(grid_groups(min_k=1))
def test_correct_works_along_the_last_axis_of_a_stack(group):
    signals, _ = group
    np.testing.assert_array_equal(correct(signals), [naive.correct(row) for row in signals])


@pytest.mark.parametrize("p", [-120.125, -120.0, 120.0, 120.125])
@pytest.mark.parametrize("a", [-120.125, -120.0, 120.0, 120.125])
def test_correct_at_the_tolerance_itself_does_nothing(p, a):
    # p > τc and a < −τc are strict on both sides: only 120.125 → −120.125 (and back) wraps
    expected = {(120.125, -120.125): a + 360.0, (-120.125, 120.125): a - 360.0}.get((p, a), a)
    np.testing.assert_array_equal(correct([p, a]), [p, expected])
    np.testing.assert_array_equal(correct([p, a]), naive.correct([p, a]))


def test_correct_accumulates_several_turns_and_keeps_the_input():
    x = np.array([170.0, -170.0, -10.0, 170.0, -170.0, 170.0])
    before = x.copy()
    np.testing.assert_array_equal(correct(x), naive.correct(x))
    np.testing.assert_array_equal(correct(x), [170, 190, 350, 530, 550, 530])
    np.testing.assert_array_equal(x, before)
    assert correct(np.array([42.0])).tolist() == [42.0]


def test_plain_lists_of_integers_are_angles_too():
    np.testing.assert_array_equal(correct([170, -170, -10]), [170.0, 190.0, 350.0])
    np.testing.assert_array_equal(rescale([[0, 0], [350, -320]]), [[0.0, 0.0], [-10.0, 40.0]])
    np.testing.assert_array_equal(wrap([180, -181]), [-180.0, 179.0])
    np.testing.assert_array_equal(angular_difference([350], [10]), [20.0])


def test_correct_unwraps_real_crossings():
    for group, channel, _ in (SHORIN_CROSSING, BANDAI_CROSSING):
        (raw,) = group_channels(group, [channel])
        ours = correct(raw)
        np.testing.assert_allclose(ours, [naive.correct(row) for row in raw], rtol=0, atol=1e-9)
        assert np.abs(np.diff(raw, axis=1)).max() > 300 and np.abs(np.diff(ours, axis=1)).max() < 300


# ---- Alg. 3 -------------------------------------------------------------------------------------


@pytest.mark.slow
@fixed_examples(200)
@given(grid_groups(), st.sampled_from([RESCALING_TOLERANCE, 200.0]))
def test_rescale_equals_alg3(group, tolerance):
    signals, reference = group
    ours = rescale(signals, reference) if tolerance == RESCALING_TOLERANCE else rescale(signals, reference, tolerance)
    np.testing.assert_array_equal(ours, naive.rescale(signals, reference, tolerance))


def test_rescale_moves_by_one_turn_at_most_and_exactly_beyond_the_tolerance():
    reference = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    other = [300.0, 300.125, -300.0, -300.125, 700.0, -700.0]
    out = rescale(np.array([reference, other]))
    np.testing.assert_array_equal(out[0], reference)
    np.testing.assert_array_equal(out[1], [300.0, -59.875, -300.0, 59.875, 340.0, -340.0])


def test_rescale_with_a_zero_tolerance_moves_everything_but_the_reference():
    signals = np.array([[10.0, -20.0, 30.0], [0.0, 5.0, 400.0], [10.0, -20.0, 30.0]])
    out = rescale(signals, reference=2, tolerance=0.0)
    np.testing.assert_array_equal(out, naive.rescale(signals, 2, 0.0))
    np.testing.assert_array_equal(out, [[10.0, -20.0, 30.0], [360.0, -355.0, 40.0], [10.0, -20.0, 30.0]])


def test_rescale_toward_another_reference_and_leaves_the_input():
    signals = np.array([[0.0, 10.0], [350.0, 360.0], [-340.0, 5.0]])
    before = signals.copy()
    out = rescale(signals, reference=1)
    np.testing.assert_array_equal(out, naive.rescale(signals, 1))
    np.testing.assert_array_equal(out, [[360.0, 370.0], [350.0, 360.0], [20.0, 365.0]])
    np.testing.assert_array_equal(signals, before)


# ---- eq. 6 and the circular mean ----------------------------------------------------------------


@pytest.mark.slow
@fixed_examples(150)
@given(st.lists(st.tuples(grid_angle, grid_angle), min_size=1, max_size=30))
def test_angular_difference_equals_eq6(pairs):
    x, y = (np.array(v) for v in zip(*pairs))
    out = angular_difference(x, y)
    np.testing.assert_array_equal(out, [naive.angular_difference(a, b) for a, b in pairs])
    assert np.all((out >= 0) & (out <= 180))


def test_angular_difference_folds_at_180_and_broadcasts():
    np.testing.assert_array_equal(
        angular_difference([200.0, 181.0, 180.0, 179.0, 359.0, 721.0], 0.0), [160.0, 179.0, 180.0, 179.0, 1.0, 1.0]
    )
    np.testing.assert_array_equal(
        angular_difference([[10.0], [-170.0]], [[-190.0, 10.0]]), [[160.0, 0.0], [20.0, 180.0]]
    )
    assert angular_difference(-170.0, 170.0) == 20.0


def _naive_circular_mean(column):
    s = sum(math.sin(math.radians(v)) for v in column) / len(column)
    c = sum(math.cos(math.radians(v)) for v in column) / len(column)
    return naive.wrap(math.degrees(math.atan2(s, c))), math.hypot(s, c)


@pytest.mark.slow
@fixed_examples(100)
@given(grid_groups(min_k=1))
def test_circular_mean_is_the_mean_direction(group):
    signals, _ = group
    for axis, columns in ((0, signals.T), (1, signals)):
        out = circular_mean(signals, axis=axis)
        assert out.shape == (len(columns),)
        for value, column in zip(out, columns):
            expected, length = _naive_circular_mean(column)
            if length > 1e-6:  # the direction of a (near) zero resultant is not defined
                assert naive.angular_difference(value, expected) < 1e-9
            assert -180.0 <= value < 180.0


def test_circular_mean_default_axis_and_across_the_seam():
    out = circular_mean(np.array([[170.0, 10.0], [-170.0, 30.0], [180.0, 20.0]]))
    np.testing.assert_allclose(out, [-180.0, 20.0], atol=1e-12)

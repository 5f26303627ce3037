"""core/na.py (docs/method.md §5) against the naive medoid and DBA of tests/support/naive_dba.py.

NA runs docs/method.md §5's DBA and, from the same medoid, the classic squared-cost DBA, and keeps the
average with the lower symmetric2 cost (kernels/dba.py). So the product's average must be one
the naive runs also make (to rounding: the sums run in another order), its cost the naive total
DTW cost of that average, and no worse than either naive run's result.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mocap_studio.core.na import NaResult, na_average, na_average_many
from support import fixed_examples, naive, naive_dba
from support.real_data import BANDAI_CROSSING, SHORIN_CROSSING, group_channels

ROUNDING = 1e-9  # relative; the product and the naive DBA sum aligned samples in other orders


def repetitions(seed: int, k: int, length: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, length)
    rows = []
    for _ in range(k):
        warp = np.clip(t + rng.uniform(-0.15, 0.15) * np.sin(np.pi * t), 0.0, 1.0)
        rows.append(30.0 * np.sin(2 * np.pi * warp) + rng.normal(0.0, 2.0, length))
    return np.array(rows)


def bursts(seed: int, k: int, length: int, noise: float, shift: int) -> np.ndarray:
    """K noisy sine bursts, each delayed by fewer than ``shift`` samples: here a band, or a few
    more DBA updates, change the result."""
    rng = np.random.default_rng(seed)
    t = np.arange(length)
    return np.array([10 * np.sin((t - rng.integers(0, shift)) / 2.0) + rng.normal(0, noise, length) for _ in range(k)])


def check_against_naive(series: np.ndarray, result: NaResult, window=None, max_iter=50, tol=1e-5):
    rows = [list(r) for r in series]
    medoid = naive_dba.medoid(rows, window)
    assert result.medoid == medoid
    assert result.average.shape == (series.shape[1],)
    scale = float(np.abs(series).max()) or 1.0
    _, classic_cost, classic_seen = naive_dba.dba(rows, rows[medoid], max_iter, tol, window)
    refined = naive_dba.squared_dba(rows, rows[medoid], max_iter, tol, window)
    nearest = min(float(np.abs(np.array(c) - result.average).max()) for c in classic_seen + refined)
    assert nearest <= ROUNDING * scale, "the average is none the naive DBA runs make"
    assert result.cost == pytest.approx(naive_dba.total_cost(rows, list(result.average), window), rel=1e-12)
    assert result.cost <= classic_cost * (1 + 1e-12)
    if refined:
        assert result.cost <= naive_dba.total_cost(rows, refined[-1], window) * (1 + 1e-12)
    assert 0 <= result.iterations <= max_iter


@fixed_examples(30)
@given(st.integers(0, 10_000), st.integers(2, 6), st.integers(2, 20), st.sampled_from([None, None, 1, 4]))
def test_na_average_is_one_of_the_naive_dba_averages(seed, k, length, window):
    series = repetitions(seed, k, length)
    check_against_naive(series, na_average(series, window=window), window)


def test_a_window_changes_the_medoid_and_the_average():
    # four shifted sine bursts: with a Sakoe–Chiba band of 1 the shifts cost more, and another
    # recording becomes the medoid
    series = bursts(3, 4, 12, noise=0.5, shift=5)
    banded, free = na_average(series, window=1), na_average(series)
    assert (banded.medoid, free.medoid) == (
        naive_dba.medoid([list(r) for r in series], 1),
        naive_dba.medoid([list(r) for r in series]),
    )
    assert banded.medoid != free.medoid
    check_against_naive(series, banded, window=1)
    check_against_naive(series, free)


def test_no_update_leaves_the_medoid():
    series = repetitions(3, 5, 12)
    result = na_average(series, max_iter=0)
    medoid = naive_dba.medoid([list(r) for r in series])
    np.testing.assert_array_equal(result.average, series[medoid])
    assert result.iterations == 0 and result.medoid == medoid
    assert result.cost == pytest.approx(
        naive_dba.total_cost([list(r) for r in series], list(series[medoid])), rel=1e-12
    )


def test_stopping_rule_defaults_are_the_specs():
    # docs/method.md §5: stop when the total cost falls by less than 1e-5 relative, or after 50 iterations
    for function in (na_average, na_average_many):
        parameters = inspect.signature(function).parameters
        assert parameters["max_iter"].default == 50 and parameters["tol"].default == 1e-5
        assert parameters["window"].default is None


def test_iteration_limit_and_tolerance_are_passed_on():
    series = repetitions(8, 4, 15)
    one = na_average(series, max_iter=1)
    check_against_naive(series, one, max_iter=1)
    loose = na_average(series, tol=0.5)
    check_against_naive(series, loose, tol=0.5)


@pytest.mark.parametrize("shape", [(3, 5, 7), (4, 2, 9), (2, 6, 3)], ids=["C<K", "K=2", "L<K"])
def test_many_channels_equal_one_at_a_time(shape):
    channels, k, length = shape
    stack = np.array([repetitions(40 + c, k, length) for c in range(channels)])
    results = na_average_many(stack, n_jobs=2)
    assert len(results) == channels
    for series, many in zip(stack, results):
        one = na_average(series)
        assert isinstance(many, NaResult)
        np.testing.assert_array_equal(many.average, one.average)
        assert (many.cost, many.iterations, many.medoid) == (one.cost, one.iterations, one.medoid)
        check_against_naive(series, many)


@pytest.mark.parametrize("options", [{"window": 1}, {"max_iter": 1}, {"tol": 0.05}], ids=str)
def test_many_channels_pass_the_options_on(options):
    stack = np.array([bursts(seed, 5, 16, noise=1.0, shift=6) for seed in (1, 3, 6)])
    plain = na_average_many(stack)
    results = na_average_many(stack, **options)
    assert any(not np.array_equal(a.average, b.average) for a, b in zip(results, plain)), "the option must matter here"
    for series, many in zip(stack, results):
        one = na_average(series, **options)
        np.testing.assert_array_equal(many.average, one.average)
        assert (many.cost, many.iterations, many.medoid) == (one.cost, one.iterations, one.medoid)
        check_against_naive(series, many, **options)


def test_shapes_are_checked():
    # one channel at a time: neither a single series nor a multivariate (K, L, d) stack
    for wrong in (np.zeros(5), np.zeros((3, 4, 2))):
        with pytest.raises(ValueError, match=r"series must be \(K, L\); got shape"):
            na_average(wrong)
    with pytest.raises(ValueError, match=r"\(C, K, L\)"):
        na_average_many(np.zeros((3, 5)))


@pytest.mark.slow
@pytest.mark.parametrize("case", [SHORIN_CROSSING, BANDAI_CROSSING], ids=["shorin_ryu", "bandai_namco_1"])
def test_na_of_real_preprocessed_channels(case):
    group, channel, companion = case
    raw = group_channels(group, [channel, companion], count=5, frames=30)
    stack = np.array([naive.rescale([naive.correct(row) for row in r]) for r in raw])
    for series, result in zip(stack, na_average_many(stack)):
        check_against_naive(series, result)

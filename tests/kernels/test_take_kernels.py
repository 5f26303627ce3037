"""The take kernels against plain references (tests/support/naive_takes.py): the lag profile by
its definition, and the one-pass cut of a take by trying every way to cut a tiny one."""

from __future__ import annotations

import numpy as np
import pytest

from mocap_studio.core.takes.features import reduce_rate
from mocap_studio.core.takes.occurrences import find_occurrences, occurrences_with_count
from mocap_studio.kernels.take_lags import lag_profile
from mocap_studio.kernels.take_segments import segment_take
from support import naive_takes


def test_lag_profile_is_the_mean_squared_distance_at_every_lag():
    x = np.random.default_rng(0).normal(size=(60, 4))
    assert np.allclose(lag_profile(x, 25), naive_takes.lag_profile(x, 25))
    with pytest.raises(ValueError):
        lag_profile(x, 60)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(40))
def test_the_cut_is_the_cheapest_of_every_possible_cut(seed):
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 8)), int(rng.integers(2, 4))
    x, template = rng.normal(size=(n, 2)), rng.normal(size=(m, 2))
    filler, penalty = float(rng.uniform(0.3, 4.0)), float(rng.uniform(-1.0, 1.0))
    stay, skip = float(rng.uniform(0.0, 0.5)), float(rng.uniform(0.0, 0.5))
    total, phase, cost, _ = segment_take(x, template, filler=filler, penalty=penalty, stay=stay, skip=skip)
    assert total == pytest.approx(naive_takes.best_cut(x, template, filler, penalty, stay, skip))
    assert naive_takes.cut_cost(list(phase), x, template, filler, penalty, stay, skip) == pytest.approx(total)
    matched = phase >= 0
    assert np.allclose(cost[matched], ((x[matched] - template[phase[matched]]) ** 2).sum(axis=1))
    assert np.all(cost[~matched] == filler)


def _repeated(template, times, gap=0):
    rest = np.repeat(template[-1:] + 50.0, gap, axis=0)
    return np.concatenate([np.concatenate([template, rest]) for _ in range(times)])


def test_back_to_back_repetitions_and_gaps_between_them():
    template = np.linspace(0.0, 1.0, 8)[:, None] * np.array([[1.0, -2.0]])
    cut = find_occurrences(_repeated(template, 4), template, filler=1.0)
    assert [(o.first, o.last) for o in cut.occurrences] == [(8 * k, 8 * k + 7) for k in range(4)]
    assert all(cut.back_to_back(k) for k in range(3))
    cut = find_occurrences(_repeated(template, 3, gap=5), template, filler=1.0)
    assert [(o.first, o.last) for o in cut.occurrences] == [(13 * k, 13 * k + 7) for k in range(3)]
    assert not any(cut.back_to_back(k) for k in range(2)) and np.all(cut.phase[8:13] == -1)


def test_a_count_is_forced_by_the_price_of_an_occurrence():
    template = np.sin(np.linspace(0.0, np.pi, 10))[:, None] * np.array([[1.0, 0.5]])
    x = _repeated(template, 6)
    for count in (3, 6, 9):
        assert len(occurrences_with_count(x, template, count, filler=0.5, scale=1.0).occurrences) == count


def test_the_search_rate_is_the_mean_of_every_block_of_frames():
    x = np.arange(23.0)[:, None] * np.array([[1.0, 2.0]])
    reduced = reduce_rate(x, 5)
    assert np.allclose(reduced, [x[k : k + 5].mean(axis=0) for k in range(0, 23, 5)])
    assert np.array_equal(reduce_rate(x, 1), x)

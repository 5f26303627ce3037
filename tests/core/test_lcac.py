"""core/lcac.py (docs/method.md §6, Alg. 4) against the naive LCAC of tests/support/naive_lcac.py.

The naive LCAC aligns with an O(NM) DTW table, warps by averaging in a loop, averages with the
local-level model written as one dense Gaussian (tests/support/naive_la.py), median-filters in a
loop and comes back with math.atan2. Where its LA takes the product's fitted q and h (only the
variances: the smoothing, warping, filtering and atan2 are its own) the two agree to rounding,
1e-9°; with its own maximum-likelihood fit they agree to 1e-5°, because the likelihood is flat
near its optimum and two optimisers stop a little apart (measured: 3e-7° at most).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mocap_studio.core.la import fit_local_level
from mocap_studio.core.lcac import companion_by_sine_variance, last_chance_correction, warp_onto_reference
from support import fixed_examples, naive, naive_la, naive_lcac
from support.real_data import BANDAI_CROSSING, SHORIN_CROSSING, group_channels

ROUNDING = 1e-9  # degrees; the naive and the product sum in different orders
TWO_OPTIMISERS = 1e-5  # degrees; see the module docstring


def product_variances(shared=True):
    def variances(z):
        fit = fit_local_level(z, shared_variance=shared)
        return fit.q, fit.h

    return variances


def circle_distance(a, b) -> float:
    return max(naive.angular_difference(x, y) for x, y in zip(a, b))


def repetitions(seed: int, k: int, length: int, centre: float = 170.0, noise: float = 3.0):
    """K time-warped, noisy repetitions of one movement around ``centre`` (default: across ±180),
    wrapped as a file stores them, and a companion channel of the same joint."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, length)
    channel, companion = [], []
    for _ in range(k):
        warp = np.clip(t + rng.uniform(-0.15, 0.15) * np.sin(np.pi * t), 0.0, 1.0)
        channel.append(centre + 60.0 * np.sin(2 * np.pi * warp) + rng.normal(0.0, noise, length))
        companion.append(40.0 * np.cos(2 * np.pi * warp) + rng.normal(0.0, noise, length))
    wrap = lambda a: np.mod(np.asarray(a) + 180.0, 360.0) - 180.0  # noqa: E731  (as a BVH file holds them)
    return wrap(channel), wrap(companion)


groups = st.tuples(st.integers(0, 10_000), st.integers(2, 6), st.integers(3, 30))


# ---- step 3: warping onto the reference's time axis ----------------------------------------------


@fixed_examples(60)
@given(st.integers(0, 10_000), st.integers(1, 25), st.integers(1, 25))
def test_warp_onto_reference_is_the_mean_of_the_aligned_samples(seed, n, m):
    rng = np.random.default_rng(seed)
    reference, query = rng.normal(size=n), rng.normal(size=m)
    _, path = naive.dtw(list(reference), list(query))
    ours = warp_onto_reference(np.array(path), query, n)
    assert ours.shape == (n,)
    np.testing.assert_allclose(ours, naive.warp_onto_reference(path, query, n), rtol=1e-15, atol=0)


def test_warp_onto_reference_of_a_hand_made_path():
    path = np.array([[0, 0], [0, 1], [1, 2], [2, 2], [2, 3], [2, 4]])
    query = np.array([1.0, 3.0, 5.0, 7.0, 12.0])
    np.testing.assert_array_equal(warp_onto_reference(path, query, 3), [2.0, 5.0, 8.0])


# ---- the default companion ------------------------------------------------------------------------


@fixed_examples(60)
@given(st.integers(0, 10_000), st.integers(1, 4), st.integers(2, 6), st.integers(2, 20))
def test_companion_is_the_sibling_whose_sine_varies_most(seed, count, k, length):
    rng = np.random.default_rng(seed)
    candidates = {
        f"J.R{'xyz'[i % 3]}{i}": rng.uniform(-180, 180, (k, length)) * rng.uniform(0.05, 1) for i in range(count)
    }
    assert companion_by_sine_variance(candidates) == naive.sine_variance_companion(candidates)


def test_companion_looks_at_the_sine_not_the_angle():
    # the wide channel swings between ±170° where the sine barely moves; the narrow one swings ±60°
    wide = np.array([[170.0, -170.0] * 10] * 3)
    narrow = np.array([[60.0, -60.0] * 10] * 3)
    assert companion_by_sine_variance({"J.Rx": wide, "J.Ry": narrow}) == "J.Ry"
    assert companion_by_sine_variance({"J.Ry": narrow, "J.Rx": wide}) == "J.Ry"


# ---- step 4: LA of the warped sines and cosines ---------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("shared", [True, False])
def test_la_of_the_warped_sines_is_the_maximum_likelihood_smoothed_state(shared):
    channel, companion = repetitions(seed=11, k=4, length=25)
    for warped in naive_lcac.warped_sines_and_cosines(channel, companion):
        z = warped.T
        fit = fit_local_level(z, shared_variance=shared)
        assert fit.loglik == pytest.approx(naive_la.loglik(z, fit.q, fit.h), rel=1e-10)
        _, _, best = naive_la.fit(z, shared)
        assert fit.loglik >= best - 1e-7 * abs(best)
        mean, var = naive_la.smooth(z, fit.q, fit.h)
        np.testing.assert_allclose(fit.mean, mean, rtol=0, atol=1e-10)
        np.testing.assert_allclose(fit.var, var, rtol=1e-8, atol=1e-14)


# ---- the whole of Alg. 4 -------------------------------------------------------------------------


@fixed_examples(25)
@given(groups, st.data())
def test_lcac_equals_alg4(group, data):
    seed, k, length = group
    reference = data.draw(st.integers(0, k - 1))
    window = data.draw(st.sampled_from([1, 3, 5, 7]))
    channel, companion = repetitions(seed, k, length)
    ours = last_chance_correction(channel, companion, reference=reference, median_window=window)
    expected = naive_lcac.last_chance_correction(channel, companion, reference, window, variances=product_variances())
    assert ours.shape == (length,)
    assert np.all((ours >= -180.0) & (ours < 180.0))
    assert circle_distance(ours, expected) < ROUNDING


@pytest.mark.slow
@pytest.mark.parametrize("shared", [True, False])
def test_lcac_equals_alg4_with_its_own_maximum_likelihood(shared):
    channel, companion = repetitions(seed=5, k=4, length=24)
    ours = last_chance_correction(channel, companion, shared_variance=shared)
    expected = naive_lcac.last_chance_correction(channel, companion, shared=shared)
    assert circle_distance(ours, expected) < TWO_OPTIMISERS


def test_defaults_are_the_first_recording_and_a_window_of_5():
    channel, companion = repetitions(seed=21, k=3, length=20, noise=8.0)
    expected = naive_lcac.last_chance_correction(channel, companion, 0, 5, variances=product_variances())
    assert circle_distance(last_chance_correction(channel, companion), expected) < ROUNDING
    for other in (
        naive_lcac.last_chance_correction(channel, companion, 1, 5, variances=product_variances()),
        naive_lcac.last_chance_correction(channel, companion, 0, 3, variances=product_variances()),
    ):
        assert circle_distance(expected, other) > 1e-3  # so the defaults are seen


def test_two_recordings_far_out_of_step_are_aligned_before_averaging():
    # the second repetition is the first delayed by a third of the movement: only an alignment
    # makes the two agree
    t = np.arange(40)
    first = 150.0 + 60.0 * np.sin(2 * np.pi * np.clip(t - 5, 0, 30) / 30.0)
    second = 150.0 + 60.0 * np.sin(2 * np.pi * np.clip(t - 15, 0, 30) / 30.0)
    channel = np.mod(np.array([first, second]) + 180.0, 360.0) - 180.0
    companion = 0.5 * (channel - 150.0)
    ours = last_chance_correction(channel, companion, median_window=1)
    expected = naive_lcac.last_chance_correction(channel, companion, median_window=1, variances=product_variances())
    assert circle_distance(ours, expected) < ROUNDING


@pytest.mark.parametrize("reference", [0, 2])
def test_only_the_other_recordings_are_aligned_to_the_reference(monkeypatch, reference):
    # Alg. 4 step 3 aligns every k ≠ r: K − 1 alignments, each of a recording to the reference
    # (aligning the reference to itself would give the identity path, so only the count shows it)
    from mocap_studio.core import lcac

    channel, companion = repetitions(seed=8, k=4, length=16)
    reference_signal = np.column_stack(
        [np.sin(np.radians(channel[reference])), np.sin(np.radians(companion[reference]))]
    )
    queries = []

    def recording_dtw_path(x, y, *args, **kwargs):
        assert np.array_equal(x, reference_signal)
        queries.append(next(k for k in range(4) if np.array_equal(y[:, 0], np.sin(np.radians(channel[k])))))
        return dtw_path(x, y, *args, **kwargs)

    dtw_path = lcac.dtw_path
    monkeypatch.setattr(lcac, "dtw_path", recording_dtw_path)
    last_chance_correction(channel, companion, reference=reference)
    assert sorted(queries) == [k for k in range(4) if k != reference]


def test_shape_errors():
    with pytest.raises(ValueError, match=r"\(K, L\)"):
        last_chance_correction(np.zeros((3, 10)), np.zeros((3, 9)))
    with pytest.raises(ValueError, match=r"\(K, L\)"):
        last_chance_correction(np.zeros(10), np.zeros(10))


@pytest.mark.parametrize("case", [SHORIN_CROSSING, BANDAI_CROSSING], ids=["shorin_ryu", "bandai_namco_1"])
def test_lcac_equals_alg4_on_real_crossings(case):
    group, channel_name, companion_name = case
    # 8 recordings at 45 frames (docs/method.md §3's resampling) keep the dense Gaussian oracle small
    channel, companion = group_channels(group, [channel_name, companion_name], count=8, frames=45)
    assert np.abs(np.diff(channel, axis=1)).max() > 300  # the raw values cross ±180
    for reference in (0, 3):
        ours = last_chance_correction(channel, companion, reference=reference)
        expected = naive_lcac.last_chance_correction(channel, companion, reference, variances=product_variances())
        assert circle_distance(ours, expected) < ROUNDING

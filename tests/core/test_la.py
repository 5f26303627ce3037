"""LA maximum-likelihood fit against statsmodels (docs/method.md §4)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mocap_studio.core.la import LocalLevelFit, fit_local_level, la_average, la_average_many
from mocap_studio.kernels.kalman import local_level_loglik, local_level_smooth
from support.fuzz_support import count, fuzz_counts, fuzz_examples  # noqa: F401
from support.oracles import LocalLevelSM  # noqa: E402  (same oracle model)

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data"


def _data(seed, length, k, scales=None):
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.normal(0, 2.0, length)) - 40
    s = rng.uniform(0.5, 3, k) if scales is None else np.asarray(scales)
    return x[:, None] + rng.normal(size=(length, k)) * s


def _sm_fit(z, shared, start):
    model = LocalLevelSM(z, shared=shared)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = model.fit(start_params=start, method="bfgs", maxiter=1000, disp=False, gtol=1e-8)
    return res


def _check_against_statsmodels(z, shared):
    fit = fit_local_level(z, shared_variance=shared)
    assert isinstance(fit, LocalLevelFit) and fit.converged
    start = np.r_[fit.q, fit.h[:1]] * 1.5 if shared else np.r_[fit.q, fit.h] * 1.5
    ref = _sm_fit(z, shared, start)
    assert fit.loglik >= ref.llf - 1e-6
    assert fit.loglik == pytest.approx(ref.llf, rel=1e-3)
    ours = np.r_[fit.q, fit.h[:1]] if shared else np.r_[fit.q, fit.h]
    np.testing.assert_allclose(ours, ref.params, rtol=0.03)
    # reported loglik / smoothed state are those of the kernels at the fitted parameters
    assert fit.loglik == pytest.approx(local_level_loglik(z, fit.q, fit.h), rel=1e-12)
    mean, var = local_level_smooth(z, fit.q, fit.h)
    np.testing.assert_allclose(fit.mean, mean)
    np.testing.assert_allclose(fit.var, var)
    return fit


@pytest.mark.slow
@pytest.mark.parametrize("shared", [True, False])
@pytest.mark.parametrize("seed,length,k", [(0, 100, 5), (1, 150, 10), (2, 60, 3)])
def test_fit_matches_statsmodels(shared, seed, length, k):
    _check_against_statsmodels(_data(seed, length, k), shared)


@pytest.mark.real_data
def test_fit_matches_statsmodels_real():
    folder = DATA / "shorin_ryu" / "session1" / "empi_left"
    if not folder.is_dir():
        pytest.skip(f"real recordings not found at {DATA.resolve()}")
    from mocap_studio.core.bvh import read_bvh

    recs = [read_bvh(p) for p in sorted(folder.glob("*.bvh"))]
    length = max(r.motion.shape[0] for r in recs)
    for name in ("LeftArm.Rz", "Hips.Rx"):
        cols = []
        for r in recs:
            x = r.channel(name)
            cols.append(x[np.rint(np.arange(length) * (len(x) - 1) / (length - 1)).astype(int)])
        _check_against_statsmodels(np.array(cols).T, shared=True)


def test_constant_and_identical_channels():
    z = np.full((40, 4), 12.5)
    fit = fit_local_level(z)
    assert np.all(fit.mean == 12.5) and np.all(fit.var == 0) and fit.q == 0
    assert not np.any(np.isnan(fit.mean))
    # identical recordings that vary in time: no NaN, template = the recording
    x = np.cumsum(np.random.default_rng(0).normal(size=50))
    z = np.repeat(x[:, None], 3, axis=1)
    for shared in (True, False):
        fit = fit_local_level(z, shared_variance=shared)
        assert np.all(np.isfinite(fit.mean)) and np.all(np.isfinite(fit.var))
        np.testing.assert_allclose(fit.mean, x, atol=1e-3)
    # one recording duplicated inside a varied group (happens in the real data)
    z = _data(3, 80, 4)
    z[:, 3] = z[:, 0]
    fit = fit_local_level(z, shared_variance=False)
    assert np.all(np.isfinite(fit.mean)) and np.all(np.isfinite(fit.var))


def test_many_and_alias():
    stack = np.array([_data(s, 70, 4) for s in range(5)])
    fits = la_average_many(stack)
    assert len(fits) == 5
    for c in range(5):
        single = la_average(stack[c])
        np.testing.assert_array_equal(fits[c].mean, single.mean)
        assert fits[c].q == single.q
    fits = la_average_many(stack, shared_variance=False)
    assert all(f.h.shape == (4,) for f in fits)


def _assert_sane_fit(z, fit):
    lo, hi = float(np.min(z)), float(np.max(z))
    slack = 1e-9 * max(abs(lo), abs(hi))
    assert np.all(np.isfinite(fit.mean))
    # the smoothed state is a weighted mean of the observations with non-negative weights
    assert np.all(fit.mean >= lo - slack) and np.all(fit.mean <= hi + slack)
    variances = np.r_[fit.var, fit.q, fit.h]
    assert not np.any(np.isnan(variances)) and np.all(variances >= 0)
    if hi / 2 - lo / 2 < 1e150:  # beyond, a variance (spread squared) exceeds float64
        assert np.all(np.isfinite(variances))
    assert not np.isnan(fit.loglik)


@pytest.mark.parametrize("shared", [True, False])
def test_one_value_of_1e100_does_not_break_the_fit(shared):
    z = _data(4, 60, 5)
    z[17, 2] = 1e100
    _assert_sane_fit(z, fit_local_level(z, shared_variance=shared))


@pytest.mark.parametrize("scale", [1e-300, 1e-150, 1e150, 1e300])
@pytest.mark.parametrize("shared", [True, False])
def test_extreme_but_finite_scales(scale, shared):
    z = _data(5, 40, 3) * scale
    fit = fit_local_level(z, shared_variance=shared)
    _assert_sane_fit(z, fit)
    # the model is scale-equivariant: the same fit as on ordinary numbers, scaled
    plain = fit_local_level(z / scale, shared_variance=shared)
    np.testing.assert_allclose(fit.mean / scale, plain.mean, rtol=1e-6, atol=1e-9 * np.ptp(plain.mean))


@pytest.mark.parametrize("shape", [(2, 2), (1, 2), (2, 1), (1, 1), (3, 2)])
def test_tiny_groups(shape):
    z = np.arange(1.0, 1.0 + np.prod(shape)).reshape(shape) ** 2
    for shared in (True, False):
        _assert_sane_fit(z, fit_local_level(z, shared_variance=shared))


finite = st.floats(allow_nan=False, allow_infinity=False)


@pytest.mark.usefixtures("fuzz_counts")
@settings(max_examples=fuzz_examples(150), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    arrays(np.float64, st.tuples(st.integers(1, 30), st.integers(1, 6)), elements=finite),
    st.booleans(),
)
def test_never_raises_for_finite_input(z, shared):
    _assert_sane_fit(z, fit_local_level(z, shared_variance=shared))
    count("la: finite arrays", "cases")


@pytest.mark.usefixtures("fuzz_counts")
@settings(max_examples=fuzz_examples(100), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.integers(0, 2**32 - 1),
    st.integers(2, 40),
    st.integers(2, 6),
    st.sampled_from([1e-200, 1e-8, 1.0, 1e6, 1e100, 1e200]),
    st.lists(st.tuples(st.integers(0, 10**6), finite), max_size=3),
    st.booleans(),
)
def test_never_raises_on_real_shaped_series_with_outliers(seed, length, k, scale, outliers, shared):
    z = _data(seed % 1000, length, k) * scale
    for position, value in outliers:
        z.flat[position % z.size] = value
    _assert_sane_fit(z, fit_local_level(z, shared_variance=shared))
    count("la: series with outliers", "cases")


@pytest.mark.parametrize("scale", [1e-25, 1e25])
def test_a_standardised_fit_reports_the_likelihood_of_the_original_numbers(scale):
    z = _data(6, 50, 4) * scale + 3 * scale  # spread beyond 2^60 or below 2^-60: standardised
    fit = fit_local_level(z)
    assert fit.converged
    # the kernel evaluates these scales directly; it is the oracle for the scaled-back fit
    assert fit.loglik == pytest.approx(local_level_loglik(z, fit.q, fit.h), rel=1e-9)
    mean, var = local_level_smooth(z, fit.q, fit.h)
    np.testing.assert_allclose(fit.mean, mean, rtol=1e-9)
    np.testing.assert_allclose(fit.var, var, rtol=1e-6)

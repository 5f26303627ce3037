"""Local-level Kalman kernels against statsmodels' MLEModel with diffuse initialisation (docs/method.md §4)."""

from __future__ import annotations

import numpy as np
import pytest

sm_mle = pytest.importorskip("statsmodels.tsa.statespace.mlemodel")

from mocap_studio.kernels.kalman import (  # noqa: E402
    local_level_filter,
    local_level_loglik,
    local_level_smooth,
)
from support.oracles import LocalLevelSM  # noqa: E402


def _data(seed, length, k):
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.normal(0, 1.5, length)) + 20
    return x[:, None] + rng.normal(size=(length, k)) * rng.uniform(0.3, 3, k)


@pytest.mark.parametrize("shared", [True, False])
@pytest.mark.parametrize("seed,length,k", [(0, 50, 4), (1, 120, 10), (2, 30, 1), (3, 80, 2)])
def test_loglik_and_smoother_match_statsmodels(shared, seed, length, k):
    z = _data(seed, length, k)
    rng = np.random.default_rng(seed + 100)
    q = rng.uniform(0.1, 3)
    h = np.full(k, rng.uniform(0.2, 4)) if shared else rng.uniform(0.2, 4, k)
    model = LocalLevelSM(z, shared=shared)
    params = np.r_[q, h[:1]] if shared else np.r_[q, h]
    ref_ll = model.loglike(params)
    assert local_level_loglik(z, q, h) == pytest.approx(ref_ll, rel=1e-6)
    res = model.smooth(params)
    mean, var = local_level_smooth(z, q, h)
    np.testing.assert_allclose(mean, res.smoothed_state[0], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(var, res.smoothed_state_cov[0, 0], rtol=1e-6, atol=1e-12)
    a, p, ll = local_level_filter(z, q, h)
    np.testing.assert_allclose(a, res.filtered_state[0], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(p, res.filtered_state_cov[0, 0], rtol=1e-6, atol=1e-12)
    assert ll == pytest.approx(ref_ll, rel=1e-6)


def test_missing_values_match_statsmodels():
    z = _data(5, 60, 3)
    z[0, :] = np.nan  # the state stays diffuse through an all-missing first step
    z[10, 1] = np.nan
    z[20:23, :] = np.nan
    q, h = 0.7, np.array([0.5, 1.5, 2.0])
    model = LocalLevelSM(z, shared=False)
    params = np.r_[q, h]
    assert local_level_loglik(z, q, h) == pytest.approx(model.loglike(params), rel=1e-6)
    res = model.smooth(params)
    mean, var = local_level_smooth(z, q, h)
    np.testing.assert_allclose(mean, res.smoothed_state[0], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(var, res.smoothed_state_cov[0, 0], rtol=1e-6, atol=1e-12)


def test_shared_scalar_h_and_validation():
    z = _data(6, 20, 3)
    assert local_level_loglik(z, 1.0, 2.0) == local_level_loglik(z, 1.0, [2.0, 2.0, 2.0])
    with pytest.raises(ValueError):
        local_level_loglik(z, -1.0, 1.0)
    with pytest.raises(ValueError):
        local_level_loglik(z, 1.0, [1.0, 0.0, 1.0])
    with pytest.raises(ValueError):
        local_level_loglik(z, 1.0, [1.0, 1.0])


@pytest.mark.parametrize("shared", [True, False])
def test_analytic_score_matches_finite_differences(shared):
    """The forward-mode gradient used by the ML fit against central differences of the
    likelihood itself (relative step 1e-6), with missing values and a diffuse all-NaN start."""
    from mocap_studio.kernels.kalman import local_level_score

    z = _data(8, 70, 4)
    z[0, :] = np.nan
    z[5, 2] = np.nan
    z[30:33, :] = np.nan
    z[40, 0] = np.nan
    q = 0.9
    h = np.full(4, 1.7) if shared else np.array([0.6, 1.4, 2.5, 0.9])
    ll, grad = local_level_score(z, q, h, shared=shared)
    assert ll == pytest.approx(local_level_loglik(z, q, h), rel=1e-12)
    params = np.r_[q, h[:1]] if shared else np.r_[q, h]

    def loglik(p):
        hh = np.full(4, p[1]) if shared else p[1:]
        return local_level_loglik(z, p[0], hh)

    for i in range(params.size):
        step = 1e-6 * params[i]
        up, down = params.copy(), params.copy()
        up[i] += step
        down[i] -= step
        numeric = (loglik(up) - loglik(down)) / (2 * step)
        assert grad[i] == pytest.approx(numeric, rel=1e-5, abs=1e-6)

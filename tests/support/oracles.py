"""statsmodels' MLEModel of the local-level model (docs/method.md §4): the Kalman kernels' oracle."""

from __future__ import annotations

import numpy as np
import pytest

sm_mle = pytest.importorskip("statsmodels.tsa.statespace.mlemodel")


class LocalLevelSM(sm_mle.MLEModel):
    """Oracle: x_t = x_{t-1} + w, z_t = 1 x_t + v, v ~ N(0, diag(h)); params (q, h...)."""

    def __init__(self, endog, shared=True):
        k = endog.shape[1]
        super().__init__(endog, k_states=1, initialization="diffuse")
        self.k, self.shared = k, shared
        self["design"] = np.ones((k, 1))
        self["transition"] = [[1.0]]
        self["selection"] = [[1.0]]

    @property
    def start_params(self):
        return np.ones(2 if self.shared else self.k + 1)

    def transform_params(self, unconstrained):
        return np.exp(unconstrained)

    def untransform_params(self, constrained):
        return np.log(constrained)

    def update(self, params, **kwargs):
        params = super().update(params, **kwargs)
        self["state_cov", 0, 0] = params[0]
        h = np.full(self.k, params[1]) if self.shared else params[1:]
        self["obs_cov"] = np.diag(h)

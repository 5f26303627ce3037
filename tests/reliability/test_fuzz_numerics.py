"""DBA (NA) never raises for finite input: hypothesis over arbitrary finite series."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mocap_studio.core.na import na_average
from support.fuzz_support import count, fuzz_counts, fuzz_examples  # noqa: F401

pytestmark = pytest.mark.usefixtures("fuzz_counts")

finite = st.floats(allow_nan=False, allow_infinity=False)
# below this the sums of a DBA update cannot overflow for the K <= 6 series drawn here
moderate = st.floats(min_value=-1e300, max_value=1e300, allow_nan=False)
shapes = st.tuples(st.integers(2, 6), st.integers(1, 25))


@settings(max_examples=fuzz_examples(150), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(arrays(np.float64, shapes, elements=finite), st.sampled_from([None, 1, 3]))
def test_dba_never_raises_for_finite_input(series, window):
    result = na_average(series, window=window)
    assert result.average.shape == (series.shape[1],)
    assert 0 <= result.medoid < series.shape[0] and result.iterations >= 0
    assert not np.isnan(result.cost) and result.cost >= 0
    count("dba: finite arrays", "cases")


@settings(max_examples=fuzz_examples(150), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(arrays(np.float64, shapes, elements=moderate), st.sampled_from([None, 2]))
def test_dba_average_is_a_mean_of_aligned_samples(series, window):
    result = na_average(series, window=window)
    # every sample of the average is a mean of recorded samples: inside their range, finite
    assert np.all(np.isfinite(result.average)) and np.isfinite(result.cost)
    assert np.all(result.average >= series.min()) and np.all(result.average <= series.max())
    count("dba: moderate arrays", "cases")

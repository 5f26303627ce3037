"""SPEC §3 preprocessing against literal transcriptions of the paper's Alg. 1–3."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mocap_studio.core.angles import angular_difference, correct, rescale, wrap
from mocap_studio.core.preprocessing import resample_indices, resample_motion


def wrap_literal(a):
    while a >= 180:
        a -= 360
    while a < -180:
        a += 360
    return a


def correct_literal(x, tolerance=120.0):
    out = list(map(float, x))
    corr = 0.0
    for t in range(1, len(out)):
        p, a = wrap_literal(out[t - 1]), wrap_literal(out[t])
        if p > tolerance and a < -tolerance:
            corr += 360
        elif p < -tolerance and a > tolerance:
            corr -= 360
        out[t] = x[t] + corr
    return np.array(out)


def rescale_literal(signals, reference=0, tolerance=300.0):
    s = [list(map(float, r)) for r in signals]
    ref = s[reference]
    for k in range(len(s)):
        if k == reference:
            continue
        for t in range(len(ref)):
            d = ref[t] - s[k][t]
            if d > tolerance:
                s[k][t] += 360
            elif d < -tolerance:
                s[k][t] -= 360
    return np.array(s)


angles = arrays(np.float64, st.integers(2, 60), elements=st.floats(-540, 540, allow_nan=False))


@settings(max_examples=200, deadline=None)
@given(angles)
def test_wrap_and_correct_equal_the_literal_algorithms(x):
    np.testing.assert_allclose(wrap(x), [wrap_literal(v) for v in x], atol=1e-9)
    np.testing.assert_allclose(correct(x), correct_literal(x), atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.integers(2, 6), st.integers(2, 40), st.integers(0, 10_000), st.integers(0, 5))
def test_rescale_equals_the_literal_algorithm(k, length, seed, ref):
    rng = np.random.default_rng(seed)
    signals = rng.uniform(-700, 700, size=(k, length))
    ref = ref % k
    np.testing.assert_allclose(rescale(signals, ref), rescale_literal(signals, ref))


def test_correction_unwraps_a_yaw_crossing_180():
    truth = np.linspace(150, 230, 50)
    np.testing.assert_allclose(correct(wrap(truth)), truth, atol=1e-9)


def test_angular_difference():
    np.testing.assert_allclose(angular_difference([170, -170, 10, 720], [-170, 170, 350, 0]), [20, 20, 20, 0])


def test_resampling_is_nearest_neighbour_and_keeps_values():
    assert resample_indices(5, 9).tolist() == [round(i * 4 / 8) for i in range(9)]
    assert resample_indices(227, 227).tolist() == list(range(227))
    motion = np.arange(30.0).reshape(10, 3)
    out = resample_motion(motion, 17)
    assert out.shape == (17, 3) and set(out[:, 0]) <= set(motion[:, 0])
    assert out[0, 0] == 0 and out[-1, 0] == 27

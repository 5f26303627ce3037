"""symmetric2 DTW kernels against dtw-python (docs/method.md §5, §8)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

dtw_ref = pytest.importorskip("dtw")

from mocap_studio.kernels.dtw import (  # noqa: E402
    dtw_distance,
    dtw_distances_to,
    dtw_normalized_distance,
    dtw_path,
)

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data"


def _ref(x, y, window=None, **kw):
    if window is not None:
        kw.update(window_type="sakoechiba", window_args={"window_size": window})
    return dtw_ref.dtw(x, y, step_pattern="symmetric2", **kw)


def _random_pairs(seed, n_pairs, dim, integer=False):
    rng = np.random.default_rng(seed)
    for _ in range(n_pairs):
        n, m = rng.integers(1, 60, 2)
        shape_x = (n,) if dim == 1 else (n, dim)
        shape_y = (m,) if dim == 1 else (m, dim)
        if integer:  # many ties: exercises tie-breaking
            x = rng.integers(0, 4, shape_x).astype(float)
            y = rng.integers(0, 4, shape_y).astype(float)
        else:
            x = np.cumsum(rng.normal(size=shape_x), axis=0)
            y = np.cumsum(rng.normal(size=shape_y), axis=0)
        yield rng, x, y


@pytest.mark.parametrize("dim", [1, 3])
@pytest.mark.parametrize("use_window", [False, True])
def test_distance_matches_dtw_python(dim, use_window):
    for rng, x, y in _random_pairs(10 + dim, 40, dim):
        w = int(abs(len(x) - len(y)) + rng.integers(0, 8)) if use_window else None
        ref = _ref(x, y, window=w, distance_only=True)
        assert dtw_distance(x, y, window=w) == pytest.approx(ref.distance, rel=1e-12, abs=1e-9)
        assert dtw_normalized_distance(x, y, window=w) == pytest.approx(ref.normalizedDistance, rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("dim", [1, 2])
@pytest.mark.parametrize("integer", [False, True])
@pytest.mark.parametrize("use_window", [False, True])
def test_path_matches_dtw_python(dim, integer, use_window):
    for rng, x, y in _random_pairs(100 + dim, 30, dim, integer=integer):
        w = int(abs(len(x) - len(y)) + rng.integers(0, 5)) if use_window else None
        ref = _ref(x, y, window=w)
        dist, path = dtw_path(x, y, window=w)
        assert path.dtype == np.int64 and path.shape[1] == 2
        assert dist == pytest.approx(ref.distance, rel=1e-12, abs=1e-9)
        np.testing.assert_array_equal(path[:, 0], ref.index1)
        np.testing.assert_array_equal(path[:, 1], ref.index2)


def _angle_cost(x, y):
    d = np.abs(x[:, None] - y[None, :]) % 360.0
    return np.where(d > 180.0, 360.0 - d, d)


def test_angle_metric_matches_dtw_python_cost_matrix():
    rng = np.random.default_rng(7)
    for _ in range(30):
        n, m = rng.integers(2, 50, 2)
        x = rng.uniform(-400, 400, n)
        y = rng.uniform(-400, 400, m)
        ref = dtw_ref.dtw(_angle_cost(x, y), step_pattern="symmetric2")  # x = local cost matrix
        dist, path = dtw_path(x, y, metric="angle")
        assert dist == pytest.approx(ref.distance, rel=1e-12, abs=1e-9)
        assert dtw_distance(x, y, metric="angle") == pytest.approx(ref.distance, rel=1e-12)
        assert dtw_normalized_distance(x, y, metric="angle") == pytest.approx(ref.normalizedDistance, rel=1e-12)
        np.testing.assert_array_equal(path[:, 0], ref.index1)
        np.testing.assert_array_equal(path[:, 1], ref.index2)


def test_angle_metric_is_circular():
    x = np.array([179.0, -179.0, 10.0])
    y = np.array([-179.0, 179.0, 370.0])
    # window=0 forces the diagonal: d(0,0) + 2 * (d(1,1) + d(2,2)) with circular differences
    assert dtw_distance(x, y, metric="angle", window=0) == pytest.approx(2.0 + 2.0 * (2.0 + 0.0))
    assert dtw_distance(x, y, metric="abs", window=0) == pytest.approx(358.0 + 2.0 * (358.0 + 360.0))


def test_window_too_narrow_raises():
    with pytest.raises(ValueError, match="unreachable"):
        dtw_distance(np.zeros(10), np.zeros(20), window=5)
    with pytest.raises(ValueError):
        dtw_path(np.zeros(10), np.zeros(20), window=9)
    assert dtw_distance(np.zeros(10), np.ones(20), window=10) > 0


def test_input_validation():
    with pytest.raises(ValueError):
        dtw_distance(np.zeros(3), np.zeros((3, 2)))
    with pytest.raises(ValueError):
        dtw_distance(np.zeros((3, 2)), np.zeros((3, 2)), metric="angle")
    with pytest.raises(ValueError):
        dtw_distance(np.array([np.nan, 1.0]), np.zeros(2))
    with pytest.raises(ValueError):
        dtw_distance(np.zeros(3), np.zeros(3), metric="cosine")
    # (N, 1) is treated as 1-D
    x = np.arange(5.0)
    assert dtw_distance(x[:, None], x[::-1, None]) == dtw_distance(x, x[::-1])


def _real_channels():
    folder = DATA / "shorin_ryu" / "session1" / "mae_geri_left"
    if not folder.is_dir():
        pytest.skip(f"real recordings not found at {DATA.resolve()} (the shared/ folder beside the repo)")
    from mocap_studio.core.bvh import read_bvh

    return [read_bvh(folder / f"sample{i}.bvh") for i in (1, 2, 3)]


@pytest.mark.real_data
def test_real_signals_match_dtw_python():
    recs = _real_channels()
    for name in ("Hips.Rz", "LeftLeg.Rx", "RightArm.Ry"):
        a = recs[0].channel(name)
        b = recs[1].channel(name)
        ref = _ref(a, b)
        dist, path = dtw_path(a, b)
        assert dist == pytest.approx(ref.distance, rel=1e-12)
        assert dtw_normalized_distance(a, b) == pytest.approx(ref.normalizedDistance, rel=1e-12)
        np.testing.assert_array_equal(path[:, 0], ref.index1)
        np.testing.assert_array_equal(path[:, 1], ref.index2)
        w = abs(len(a) - len(b)) + 10
        assert dtw_distance(a, b, window=w) == pytest.approx(_ref(a, b, window=w).distance, rel=1e-12)
    # multivariate: the three rotations of one joint
    cols = ["LeftThigh.Rz", "LeftThigh.Ry", "LeftThigh.Rx"]
    a = np.stack([recs[0].channel(c) for c in cols], axis=1)
    b = np.stack([recs[2].channel(c) for c in cols], axis=1)
    ref = _ref(a, b)
    dist, path = dtw_path(a, b)
    assert dist == pytest.approx(ref.distance, rel=1e-12)
    np.testing.assert_array_equal(path[:, 0], ref.index1)
    np.testing.assert_array_equal(path[:, 1], ref.index2)


@pytest.mark.parametrize("metric", ["abs", "angle"])
@pytest.mark.parametrize("use_window", [False, True])
def test_batched_distances_equal_single_pair_bit_for_bit(metric, use_window):
    """dtw_distances_to (one pass over K series) equals K dtw_distance calls exactly, and both
    equal dtw-python. Wide ranges exercise the angle cost with |x - y| >= 720 too."""
    rng = np.random.default_rng(21)
    for spread in (100.0, 2000.0):
        for _ in range(8):
            n, m, k = rng.integers(1, 40), rng.integers(1, 40), rng.integers(1, 12)
            x = rng.uniform(-spread, spread, n)
            ys = rng.uniform(-spread, spread, (k, m))
            w = int(abs(n - m) + rng.integers(0, 6)) if use_window else None
            batched = dtw_distances_to(x, ys, window=w, metric=metric)
            single = np.array([dtw_distance(x, y, window=w, metric=metric) for y in ys])
            np.testing.assert_array_equal(batched, single)
            for y, d in zip(ys, single):
                if metric == "abs":
                    ref = _ref(x, y, window=w, distance_only=True).distance
                else:
                    kw = {} if w is None else {"window_type": "sakoechiba", "window_args": {"window_size": w}}
                    ref = dtw_ref.dtw(_angle_cost(x, y), step_pattern="symmetric2", distance_only=True, **kw).distance
                assert d == pytest.approx(ref, rel=1e-12, abs=1e-9)

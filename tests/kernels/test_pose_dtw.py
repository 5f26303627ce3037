"""symmetric1 pose DTW (docs/method.md §12/§13) against a naive DP, scipy's cdist and dtw-python."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.distance import cdist

from mocap_studio.kernels.pose import pairwise_pose_dtw, pose_cost_matrix, pose_dtw, pose_dtw_distance
from support.naive_pose import naive_symmetric1

dtw_ref = pytest.importorskip("dtw")


def _pose_pairs(seed, count, integer=False):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        n, m, joints = rng.integers(1, 45), rng.integers(1, 45), rng.integers(1, 6)
        if integer:  # many exact ties: exercises the tie rule
            yield (
                rng,
                rng.integers(-2, 3, (n, joints, 3)).astype(float),
                rng.integers(-2, 3, (m, joints, 3)).astype(float),
            )
        else:
            walk = lambda k: np.cumsum(rng.normal(0, 3, (k, joints, 3)), axis=0) + rng.normal(0, 40, (1, joints, 3))
            yield rng, walk(n), walk(m)


def _flat(x):
    return x.reshape(len(x), -1)


def test_cost_matrix_is_summed_squared_joint_distances():
    for _, a, b in _pose_pairs(1, 20):
        ref = cdist(_flat(a), _flat(b), "sqeuclidean")
        loops = np.array([[np.sum((a[i] - b[j]) ** 2) for j in range(len(b))] for i in range(len(a))])
        np.testing.assert_allclose(ref, loops, rtol=1e-12)
        np.testing.assert_allclose(pose_cost_matrix(a, b), ref, rtol=1e-9, atol=1e-9 * ref.max())
        assert pose_cost_matrix(a, a).min() >= 0.0


@pytest.mark.parametrize("integer", [False, True])
@pytest.mark.parametrize("banded", [False, True])
def test_distance_and_path_equal_naive_dp(integer, banded):
    for rng, a, b in _pose_pairs(2 + integer + 2 * banded, 25, integer):
        w = int(abs(len(a) - len(b)) + rng.integers(0, 5)) if banded else None
        cost = cdist(_flat(a), _flat(b), "sqeuclidean")
        want, want_path = naive_symmetric1(cost, w)
        got, path = pose_dtw(a, b, window=w)
        assert got == pytest.approx(want, rel=1e-9, abs=1e-9)
        assert pose_dtw_distance(a, b, window=w) == got
        np.testing.assert_array_equal(path, want_path)


@pytest.mark.parametrize("integer", [False, True])
@pytest.mark.parametrize("banded", [False, True])
def test_distance_and_path_equal_dtw_python(integer, banded):
    for rng, a, b in _pose_pairs(10 + integer + 2 * banded, 25, integer):
        w = int(abs(len(a) - len(b)) + rng.integers(0, 5)) if banded else None
        kw = {} if w is None else {"window_type": "sakoechiba", "window_args": {"window_size": w}}
        ref = dtw_ref.dtw(cdist(_flat(a), _flat(b), "sqeuclidean"), step_pattern="symmetric1", **kw)
        got, path = pose_dtw(a, b, window=w)
        assert got == pytest.approx(ref.distance, rel=1e-9, abs=1e-9)
        np.testing.assert_array_equal(path, np.stack([ref.index1, ref.index2], axis=1))


def test_identical_sequences_cost_nothing_on_the_diagonal():
    _, a, _ = next(_pose_pairs(20, 1))
    dist, path = pose_dtw(a, a)
    assert dist == pytest.approx(0.0, abs=1e-9 * np.sum(a**2))
    np.testing.assert_array_equal(path, np.stack([np.arange(len(a))] * 2, axis=1))


def test_pairwise_equals_one_pair_at_a_time():
    rng = np.random.default_rng(30)
    poses = np.cumsum(rng.normal(0, 2, (7, 25, 4, 3)), axis=1)
    for w in (None, 3):
        dist = pairwise_pose_dtw(poses, window=w)
        want = np.array(
            [
                [pose_dtw_distance(x, y, window=w) if i != j else 0.0 for j, y in enumerate(poses)]
                for i, x in enumerate(poses)
            ]
        )
        np.testing.assert_array_equal(dist, want)
        np.testing.assert_array_equal(pairwise_pose_dtw(poses, window=w, n_jobs=1), dist)


def test_bad_inputs_are_named():
    a = np.zeros((5, 2, 3))
    with pytest.raises(ValueError, match="too narrow"):
        pose_dtw(a, np.zeros((9, 2, 3)), window=2)
    with pytest.raises(ValueError, match="same pose size"):
        pose_dtw(a, np.zeros((5, 3, 3)))
    with pytest.raises(ValueError, match="NaN"):
        pose_dtw_distance(a, np.full((5, 2, 3), np.nan))
    with pytest.raises(ValueError, match=r"\(N, J, 3\)"):
        pose_dtw(np.zeros((0, 2, 3)), a)

"""DBA and medoid (docs/method.md §5) against tslearn and against their definitions."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from mocap_studio.core.na import NaResult, na_average, na_average_many
from mocap_studio.kernels.dba import dba, dba_many, medoid_index
from mocap_studio.kernels.dtw import dtw_distance

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data"
PAPER16 = [
    "Hips",
    "LeftThigh",
    "LeftLeg",
    "RightThigh",
    "RightLeg",
    "SpineLow",
    "SpineMid",
    "Chest",
    "LeftShoulder",
    "LeftArm",
    "LeftForearm",
    "RightShoulder",
    "RightArm",
    "RightForearm",
    "Neck",
    "Head",
]


def _total_cost(series, avg):
    return sum(dtw_distance(avg, s) for s in series)


def _random_group(seed, k=6, length=40):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 1, length)
    out = []
    for _ in range(k):
        shift = rng.uniform(-0.1, 0.1)
        warp = np.clip(t + shift * np.sin(np.pi * t), 0, 1)
        out.append(30 * np.sin(2 * np.pi * warp) + rng.normal(0, 2, length))
    return np.array(out)


def _real_group(name="mae_geri_left", joints=("LeftLeg", "RightArm")):
    folder = DATA / "shorin_ryu" / "session1" / name
    if not folder.is_dir():
        pytest.skip(f"real recordings not found at {DATA.resolve()} (the shared/ folder beside the repo)")
    from mocap_studio.core.bvh import read_bvh

    recs = [read_bvh(p) for p in sorted(folder.glob("*.bvh"))]
    length = max(r.motion.shape[0] for r in recs)
    chans = []
    for j in joints:
        for a in ("Rx", "Ry", "Rz"):
            rows = []
            for r in recs:
                x = r.channel(f"{j}.{a}")
                idx = np.rint(np.arange(length) * (len(x) - 1) / (length - 1)).astype(int)
                rows.append(x[idx])
            chans.append(rows)
    return np.array(chans)  # (C, K, L)


def test_medoid_is_argmin_of_distance_sums():
    x = _random_group(1)
    d = np.array([[dtw_distance(a, b) for b in x] for a in x])
    assert medoid_index(x) == int(np.argmin(d.sum(axis=1)))


def test_dba_length_cost_and_monotone_in_iterations():
    x = _random_group(2)
    init = x[medoid_index(x)]
    costs = []
    for n in range(0, 8):
        avg, cost, it = dba(x, init, max_iter=n)
        assert avg.shape == (x.shape[1],)
        assert it <= n
        assert cost == pytest.approx(_total_cost(x, avg), rel=1e-12)
        costs.append(cost)
    assert costs[0] == pytest.approx(_total_cost(x, init), rel=1e-12)
    assert all(b <= a * (1 + 1e-12) for a, b in zip(costs, costs[1:]))


def test_dba_history_and_best_seen():
    x = _random_group(3)
    init = x[medoid_index(x)]
    avg, cost, it, hist = dba(x, init, refine=False, return_history=True)
    assert cost == pytest.approx(hist.min(), rel=1e-12)
    assert hist[0] == pytest.approx(_total_cost(x, init), rel=1e-12)


def _tslearn_cost(x, init):
    tsb = pytest.importorskip("tslearn.barycenters")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        b = tsb.dtw_barycenter_averaging(
            x[:, :, None],
            barycenter_size=x.shape[1],
            init_barycenter=init[:, None],
            max_iter=50,
            tol=1e-5,
        )
    return _total_cost(x, b[:, 0])


@pytest.mark.slow
@pytest.mark.parametrize("seed", [4, 5, 6])
def test_dba_no_worse_than_tslearn_random(seed):
    x = _random_group(seed, k=5, length=30)
    init = x[medoid_index(x)]
    _, cost, _ = dba(x, init, max_iter=50, tol=1e-5)
    assert cost <= _tslearn_cost(x, init) * (1 + 1e-9)


@pytest.mark.slow
@pytest.mark.real_data
def test_dba_no_worse_than_tslearn_real():
    stack = _real_group()
    avgs, costs, iters = dba_many(stack)
    for c in range(stack.shape[0]):
        x = stack[c]
        init = x[medoid_index(x)]
        assert costs[c] == pytest.approx(_total_cost(x, avgs[c]), rel=1e-9)
        assert costs[c] <= _tslearn_cost(x, init) * (1 + 1e-9)


def test_dba_many_matches_single_and_na():
    stack = np.array([_random_group(s, k=4, length=25) for s in range(7, 11)])
    avgs, costs, iters = dba_many(stack)
    res = na_average_many(stack)
    assert avgs.shape == (4, 25) and costs.shape == (4,) and iters.shape == (4,)
    for c in range(4):
        m = medoid_index(stack[c])
        a, cost, it = dba(stack[c], stack[c][m])
        np.testing.assert_allclose(avgs[c], a, rtol=0, atol=0)
        assert costs[c] == cost and iters[c] == it
        r = na_average(stack[c])
        assert isinstance(r, NaResult) and r.medoid == m == res[c].medoid
        np.testing.assert_array_equal(r.average, a)
        np.testing.assert_array_equal(res[c].average, a)
    a1 = dba_many(stack, initial_indices=[0, 1, 2, 3])[0]
    for c in range(4):
        np.testing.assert_array_equal(a1[c], dba(stack[c], stack[c][c])[0])


def test_dba_multivariate_and_window():
    rng = np.random.default_rng(12)
    x = rng.normal(size=(4, 20, 2)).cumsum(axis=1)
    init = x[medoid_index(x)]
    avg, cost, it = dba(x, init, max_iter=10)
    assert avg.shape == (20, 2)
    assert cost <= sum(dtw_distance(init, s) for s in x) * (1 + 1e-12)
    y = _random_group(13)
    avg, cost, it = dba(y, y[0], window=5)
    assert cost == pytest.approx(sum(dtw_distance(avg, s, window=5) for s in y), rel=1e-12)


def test_validation():
    with pytest.raises(ValueError):
        dba(np.zeros((3, 5)), np.zeros(4), window=0)
    with pytest.raises(ValueError):
        dba(np.full((3, 5), np.nan), np.zeros(5))
    with pytest.raises(ValueError):
        dba_many(np.zeros((3, 5)))


def _literal_dba(series, initial, max_iter, tol, window):
    """docs/method.md §5 written out plainly on top of dtw_path (itself checked against dtw-python): align
    every series, mean of the aligned samples, stop on a relative fall below tol, keep the best.
    Sums run series by series along each path from its end, the order the kernel uses, so the
    comparison can be exact."""
    from mocap_studio.kernels.dtw import dtw_path

    avg = initial.copy()
    best, best_cost, prev = avg.copy(), np.inf, np.inf
    for it in range(max_iter + 1):
        sums = np.zeros(avg.shape[0])
        counts = np.zeros(avg.shape[0])
        cost = 0.0
        for s in series:
            d, path = dtw_path(avg, s, window=window)
            cost += d
            for i, j in path[::-1]:
                sums[i] += s[j]
                counts[i] += 1.0
        if cost < best_cost:
            best, best_cost = avg.copy(), cost
        if it == max_iter or (prev < np.inf and prev - cost <= tol * prev):
            break
        prev = cost
        avg = sums / counts
    return best, best_cost


@pytest.mark.parametrize("window", [None, 6])
def test_dba_equals_the_literal_algorithm_exactly(window):
    """The optimised kernel (batched lanes, step codes, pruning beyond bounds, early end on an
    unchanged average) returns exactly what the plain algorithm returns."""
    for seed in range(14, 20):
        x = _random_group(seed, k=7, length=35)
        init = x[medoid_index(x, window=window)]
        avg, cost, _ = dba(x, init, max_iter=50, tol=1e-5, window=window, refine=False)
        ref_avg, ref_cost = _literal_dba(x, init, 50, 1e-5, window)
        np.testing.assert_array_equal(avg, ref_avg)
        assert cost == ref_cost


@pytest.mark.real_data
def test_dba_equals_the_literal_algorithm_real():
    stack = _real_group(joints=("LeftLeg",))
    for x in stack:
        init = x[medoid_index(x)]
        avg, cost, _ = dba(x, init, max_iter=50, tol=1e-5, refine=False)
        ref_avg, ref_cost = _literal_dba(x, init, 50, 1e-5, None)
        np.testing.assert_array_equal(avg, ref_avg)
        assert cost == ref_cost


def test_dba_many_nested_in_pool_tasks_does_not_deadlock():
    """Kernels asked for parallel work from a pool thread run it serially: same results."""
    from mocap_studio.kernels.parallel import parallel_map, submit

    stack = np.array([_random_group(s, k=4, length=20) for s in range(30, 34)])
    serial = dba_many(stack, n_jobs=1)[0]
    nested = parallel_map(lambda _: dba_many(stack)[0], range(4))
    for averages in nested:
        np.testing.assert_array_equal(averages, serial)
    inner = submit(lambda: submit(lambda: dba_many(stack)[0]).result()).result(timeout=60)
    np.testing.assert_array_equal(inner, serial)

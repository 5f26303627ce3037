"""Kernel benchmark: ours vs the reference libraries, side by side in one run, on real recordings.

(a) DBA over the 48 paper16 rotation channels of every group of shorin_ryu/session1 (576
    channels, preprocessed as the engine does): ours (``dba_many``: the method's abs-cost DBA plus
    the replay of tslearn's DBA that guarantees the oracle) vs tslearn's
    ``dtw_barycenter_averaging``; both from the same medoid start (precomputed, not timed),
    max_iter=50, tol=1e-5. tslearn is timed on a subset of groups and scaled per channel.
(b) LA fit + smooth per channel: ours (``la_average_many``) vs a statsmodels ``MLEModel`` of the
    same model (BFGS on the log-variances from the same start values) + its smoother.
(c) DTW distance of two real channels: ours vs dtaidistance's C kernel (``distance_fast``;
    symmetric1 steps and squared cost, the usual fast peer) and dtw-python (same step pattern).
(d) DTWn of each channel's NA template to its 10 recordings (``dtw_distances_to``, angle cost:
    what the metrics compute): ours vs dtw-python on the same cost matrices.
(e) DTW path of two real channels (``dtw_path``, as LCAC aligns): ours vs dtw-python.

"ours, 1 thread" is the like-for-like speed-up; "ours, all cores" is what the engine gets. The
machine may be shared: "CPU" is the process time of the 1-thread run, which other jobs disturb
far less than the wall-clock times, so compare builds by it.
Run:  python benchmarks/bench_kernels.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
SESSION = REPO.parent / "shared" / "data" / "shorin_ryu" / "session1"


def group_stack(folder) -> np.ndarray:
    """(C=48, K, L): the paper16 rotation channels after resampling, Alg. 2 and Alg. 3."""
    from mocap_studio.core.channels import select_channels
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.preprocessing import preprocess_channel, resample_motion

    group = load_group(folder)
    recordings = group.recordings
    skeleton = recordings[0].skeleton
    length = max(r.frames for r in recordings)
    motion = np.stack([resample_motion(r.motion, length) for r in recordings])
    return np.stack(
        [
            preprocess_channel(motion[:, :, skeleton.channel_index(c)].copy()).rescaled
            for c in select_channels(skeleton, "paper16")
        ]
    )


def median_time(fn, repeat, clock=time.perf_counter):
    times = []
    for _ in range(repeat):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return statistics.median(times)


def load_average():
    try:
        return "load %.1f" % os.getloadavg()[0]
    except OSError:
        return "load ?"


def bench_dba(stacks, quick, repeat):
    from mocap_studio.kernels.dba import dba_many, medoid_index
    from mocap_studio.kernels.dtw import dtw_distance

    starts = [np.array([medoid_index(s[c]) for c in range(s.shape[0])]) for s in stacks]
    n_ch = sum(s.shape[0] for s in stacks)

    def ours(n_jobs):
        return [dba_many(s, i, max_iter=50, tol=1e-5, n_jobs=n_jobs) for s, i in zip(stacks, starts)]

    ours(None)  # warm
    t_one = median_time(lambda: ours(1), repeat)
    cpu_one = median_time(lambda: ours(1), repeat, time.process_time)
    t_all = median_time(lambda: ours(None), repeat)
    results = ours(None)
    try:
        from tslearn.barycenters import dtw_barycenter_averaging
    except ImportError:
        return ("(a) DBA, %d paper16 channels" % n_ch, t_one, cpu_one, t_all, float("nan"), "tslearn missing")
    subset = list(range(len(stacks))) if quick else [0, len(stacks) // 2]
    sub_ch = sum(stacks[g].shape[0] for g in subset)

    def peer():
        out = []
        for g in subset:
            s = stacks[g]
            for c in range(s.shape[0]):
                out.append(
                    dtw_barycenter_averaging(
                        s[c][:, :, None],
                        barycenter_size=s.shape[2],
                        init_barycenter=s[c][starts[g][c]][:, None],
                        max_iter=50,
                        tol=1e-5,
                    )[:, 0]
                )
        return out

    peer_averages = peer()  # also warms tslearn's numba
    t_peer = median_time(peer, 1) * n_ch / sub_ch
    worse = 0
    i = 0
    for g in subset:
        for c in range(stacks[g].shape[0]):
            theirs = sum(dtw_distance(peer_averages[i], x) for x in stacks[g][c])
            worse += results[g][1][c] > theirs * (1 + 1e-9)
            i += 1
    note = (
        f"{len(stacks)} groups; same medoid start; tslearn timed on {sub_ch} channels and scaled; "
        f"ours worse than tslearn under our cost on {worse}/{sub_ch}"
    )
    return (f"(a) DBA, {n_ch} paper16 channels", t_one, cpu_one, t_all, t_peer, note)


def bench_la(stacks, repeat):
    from mocap_studio.core.la import _start_values, la_average_many

    la_stacks = [s.transpose(0, 2, 1).copy() for s in stacks]  # (C, L, K)
    n_ch = sum(s.shape[0] for s in la_stacks)
    la_average_many(la_stacks[0][:2])
    t_one = median_time(lambda: [la_average_many(s, n_jobs=1) for s in la_stacks], repeat)
    cpu_one = median_time(lambda: [la_average_many(s, n_jobs=1) for s in la_stacks], repeat, time.process_time)
    t_all = median_time(lambda: [la_average_many(s) for s in la_stacks], repeat)
    ours = la_average_many(la_stacks[0])
    sub = la_stacks[0]
    starts = []
    for c in range(sub.shape[0]):
        start = _start_values(sub[c], True)
        starts.append(np.exp(start[0]) if start is not None else None)
    t0 = time.perf_counter()
    theirs = statsmodels_fits(sub, starts)
    if theirs is None:
        return ("(b) LA fit + smooth", t_one, cpu_one, t_all, float("nan"), "statsmodels missing")
    t_peer = (time.perf_counter() - t0) * n_ch / sub.shape[0]
    diffs = [ours[c].loglik - theirs[c][0] for c in range(sub.shape[0]) if theirs[c] is not None]
    note = (
        f"{n_ch} channels, shared h; statsmodels timed on {sub.shape[0]} and scaled; "
        f"loglik ours - statsmodels: min {min(diffs):+.1e}, max {max(diffs):+.1e}"
    )
    return ("(b) LA fit + smooth", t_one, cpu_one, t_all, t_peer, note)


def statsmodels_fits(channels, starts):
    """statsmodels' fit (BFGS from the same start) and smoother of each channel (L, K): a list of
    (loglik, smoothed state) or None where the start is None; None without statsmodels."""
    try:
        from statsmodels.tsa.statespace.mlemodel import MLEModel
    except ImportError:
        return None

    class LocalLevel(MLEModel):
        def __init__(self, endog):
            super().__init__(endog, k_states=1, initialization="diffuse")
            self.k = endog.shape[1]
            self["design"] = np.ones((self.k, 1))
            self["transition"] = [[1.0]]
            self["selection"] = [[1.0]]

        start_params = np.ones(2)

        def transform_params(self, unconstrained):
            return np.exp(unconstrained)

        def untransform_params(self, constrained):
            return np.log(constrained)

        def update(self, params, **kw):
            params = super().update(params, **kw)
            self["state_cov", 0, 0] = params[0]
            self["obs_cov"] = np.eye(self.k) * params[1]

    out = []
    for z, start in zip(channels, starts):
        if start is None:
            out.append(None)
            continue
        model = LocalLevel(z)
        fit = model.fit(start_params=start, method="bfgs", disp=False, maxiter=500)
        out.append((fit.llf, model.smooth(fit.params).smoothed_state[0]))
    return out


def bench_dtw(stacks, quick):
    from mocap_studio.kernels.dtw import dtw_distance, dtw_path

    a = np.ascontiguousarray(stacks[0][8, 0])
    b = np.ascontiguousarray(stacks[0][8, 1])
    reps = 300 if quick else 2000

    def per_call(fn, calls=reps, clock=time.perf_counter):
        def run():
            for _ in range(calls):
                fn(a, b)

        run()
        return median_time(run, 5, clock) / calls

    t_ours, cpu_ours = per_call(dtw_distance), per_call(dtw_distance, clock=time.process_time)
    t_path, cpu_path = per_call(dtw_path, reps // 4), per_call(dtw_path, reps // 4, time.process_time)
    size = f"{len(a)}x{len(b)}"
    rows = []
    try:
        from dtaidistance import dtw as dtai

        rows.append(
            (
                f"(c) DTW distance {size} vs dtaidistance",
                t_ours,
                cpu_ours,
                t_ours,
                per_call(dtai.distance_fast),
                "dtaidistance.distance_fast (C; symmetric1, squared cost)",
            )
        )
    except ImportError:
        rows.append(("(c) DTW distance", t_ours, cpu_ours, t_ours, float("nan"), "dtaidistance missing"))
    try:
        import dtw as dtw_python
    except ImportError:
        return rows
    calls = max(20, reps // 20)  # dtw-python is slow: fewer calls
    t_python = per_call(lambda x, y: dtw_python.dtw(x, y, step_pattern="symmetric2", distance_only=True), calls)
    rows.append(
        (
            f"(c') DTW distance {size} vs dtw-python",
            t_ours,
            cpu_ours,
            t_ours,
            t_python,
            "dtw-python, symmetric2 (the oracle; identical distance)",
        )
    )
    rows.append(bench_template_distances(stacks, dtw_python))
    t_python = per_call(lambda x, y: dtw_python.dtw(x, y, step_pattern="symmetric2"), calls)
    rows.append(
        (
            f"(e) DTW path {size} vs dtw-python",
            t_path,
            cpu_path,
            t_path,
            t_python,
            "dtw-python with its path (the oracle; identical path)",
        )
    )
    return rows


def bench_template_distances(stacks, dtw_python):
    """(d): each channel's template (here the per-frame mean) against its K recordings."""
    from mocap_studio.kernels.dtw import dtw_distances_to

    channels = [(s[c].mean(axis=0), s[c]) for s in stacks for c in range(s.shape[0])]

    def ours():
        return [dtw_distances_to(template, recordings, metric="angle") for template, recordings in channels]

    ours()
    t_ours = median_time(ours, 3)
    cpu_ours = median_time(ours, 3, time.process_time)
    subset = channels[:: max(1, len(channels) // 24)]

    def peer():
        for template, recordings in subset:
            for recording in recordings:
                d = np.abs(template[:, None] - recording[None, :]) % 360.0
                cost = np.where(d > 180.0, 360.0 - d, d)
                dtw_python.dtw(cost, step_pattern="symmetric2", distance_only=True)

    t_peer = median_time(peer, 1) * len(channels) / len(subset)
    note = (
        f"{len(channels)} channels x {stacks[0].shape[1]} recordings, eq. 6 cost; dtw-python on "
        f"{len(subset)} channels (cost matrix by numpy) and scaled"
    )
    return ("(d) DTWn template to recordings", t_ours, cpu_ours, t_ours, t_peer, note)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one group, one repeat")
    args = parser.parse_args(argv)
    if not SESSION.is_dir():
        print(f"SKIP: real recordings not found at {SESSION} (the shared/ folder beside the repo).")
        return 0
    warnings.simplefilter("ignore")
    groups = sorted(p for p in SESSION.iterdir() if p.is_dir())
    if args.quick:
        groups = groups[:1]
    stacks = [group_stack(g) for g in groups]
    repeat = 1 if args.quick else 3
    rows = [bench_dba(stacks, args.quick, repeat), bench_la(stacks, repeat), *bench_dtw(stacks, args.quick)]
    print()
    print(f"({os.cpu_count()} cores, {load_average()} at the end; medians of {repeat})")
    print(
        "| benchmark | ours, 1 thread [s] | CPU, 1 thread [s] | ours, all cores [s] | peer [s] | "
        "speed-up 1 thread | speed-up all cores | notes |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name, t_one, cpu_one, t_all, t_peer, note in rows:
        print(
            f"| {name} | {t_one:.4g} | {cpu_one:.4g} | {t_all:.4g} | {t_peer:.4g} | {t_peer / t_one:.1f}x | "
            f"{t_peer / t_all:.1f}x | {note} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Kernel benchmark: ours vs the reference libraries, side by side on real recordings.

(a) DBA over the 48 paper16 rotation channels of every group (or a few with --quick) of
    shorin_ryu/session1: ours (dba_many, both cores) vs tslearn's dtw_barycenter_averaging,
    same medoid start, max_iter=50, tol=1e-5.
(b) LA fit + smooth per channel: ours (la_average_many) vs statsmodels MLEModel (BFGS on the
    log-variances, same start values) + smoother.
(c) DTW distance of two real channels: ours vs dtaidistance's C kernel (distance_fast; it uses
    a different step pattern and squared cost, timed as the peer).

Run:  python benchmarks/bench_kernels.py [--quick]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
DATA = REPO / ".." / "shared" / "data"
SESSION = DATA / "shorin_ryu" / "session1"
PAPER16 = ["Hips", "LeftThigh", "LeftLeg", "RightThigh", "RightLeg", "SpineLow", "SpineMid",
           "Chest", "LeftShoulder", "LeftArm", "LeftForearm", "RightShoulder", "RightArm",
           "RightForearm", "Neck", "Head"]


def _read(path):
    try:
        from mocap_studio.core.bvh import read_bvh

        rec = read_bvh(path)
        return list(rec.channel_names), np.asarray(rec.motion, dtype=float)
    except ImportError:  # tiny fallback parser
        names, rows, joint, motion, started = [], [], None, False, False
        for line in Path(path).read_text().splitlines():
            t = line.split()
            if not t:
                continue
            if not motion:
                if t[0] in ("ROOT", "JOINT"):
                    joint = t[1]
                elif t[0] == "CHANNELS":
                    names += [f"{joint}.{'R' if c.endswith('rotation') else 'D'}{c[0].lower()}"
                              for c in t[2:]]
                elif t[0] == "MOTION":
                    motion = True
            elif started:
                rows.append([float(v) for v in t])
            elif t[0] == "Frame":
                started = True
        return names, np.array(rows)


def group_stack(folder):
    """(C=48, K, L): paper16 rotations, nearest-neighbour resampled to the longest recording."""
    recs = [_read(p) for p in sorted(Path(folder).glob("*.bvh"))]
    names = recs[0][0]
    length = max(m.shape[0] for _, m in recs)
    cols = [names.index(f"{j}.{a}") for j in PAPER16 for a in ("Rx", "Ry", "Rz")]
    out = []
    for _, m in recs:
        n = m.shape[0]
        idx = np.rint(np.arange(length) * (n - 1) / max(length - 1, 1)).astype(int)
        out.append(m[idx][:, cols])
    return np.stack(out).transpose(2, 0, 1).copy()


def timeit(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer groups and repeats")
    args = ap.parse_args(argv)
    if not SESSION.is_dir():
        print(f"SKIP: real recordings not found at {SESSION.resolve()} "
              "(the shared/ folder beside the repo); nothing to benchmark.")
        return 0
    warnings.simplefilter("ignore")
    from mocap_studio.core.la import la_average_many
    from mocap_studio.kernels.dba import dba_many, medoid_index
    from mocap_studio.kernels.dtw import dtw_distance
    from mocap_studio.kernels.kalman import local_level_smooth  # noqa: F401

    groups = sorted(p for p in SESSION.iterdir() if p.is_dir())
    if args.quick:
        groups = groups[:1]
    stacks = [group_stack(g) for g in groups]
    repeat = 1 if args.quick else 3
    rows = []

    # ---- warm the JIT (cache=True makes this cheap after the first run)
    dba_many(stacks[0][:2])
    la_average_many(stacks[0][:2].transpose(0, 2, 1))
    dtw_distance(stacks[0][0, 0], stacks[0][0, 1])

    # ---- (a) DBA
    try:
        from tslearn.barycenters import dtw_barycenter_averaging
    except ImportError:
        dtw_barycenter_averaging = None
    n_ch = sum(s.shape[0] for s in stacks)
    t_ours = timeit(lambda: [dba_many(s, max_iter=50, tol=1e-5) for s in stacks], repeat)
    ours_res = [dba_many(s, max_iter=50, tol=1e-5) for s in stacks]
    if dtw_barycenter_averaging is not None:
        ts_stacks = stacks if not args.quick else stacks
        sub = ts_stacks if args.quick else [s for s in ts_stacks[:2]]
        sub_ch = sum(s.shape[0] for s in sub)
        inits = [[s[c][medoid_index(s[c])] for c in range(s.shape[0])] for s in sub]

        def run_ts():
            out = []
            for s, ini in zip(sub, inits):
                for c in range(s.shape[0]):
                    out.append(dtw_barycenter_averaging(
                        s[c][:, :, None], barycenter_size=s.shape[2],
                        init_barycenter=ini[c][:, None], max_iter=50, tol=1e-5)[:, 0])
            return out

        run_ts()  # warm tslearn's numba
        t0 = time.perf_counter()
        ts_avgs = run_ts()
        t_ts_sub = time.perf_counter() - t0
        t_ts = t_ts_sub * n_ch / sub_ch  # tslearn timed on a subset, scaled per channel
        # quality under OUR cost (symmetric2 abs DTW total) on the subset
        worse = 0
        i = 0
        for gi, s in enumerate(sub):
            for c in range(s.shape[0]):
                tc = sum(dtw_distance(ts_avgs[i], x) for x in s[c])
                if ours_res[gi][1][c] > tc * (1 + 1e-9):
                    worse += 1
                i += 1
        note = (f"{n_ch} channels ({len(stacks)} groups); tslearn timed on {sub_ch} channels "
                f"and scaled; ours worse than tslearn under our cost on {worse}/{sub_ch}")
        rows.append(("(a) DBA, paper16 channels", t_ours, t_ts, note))
    else:
        rows.append(("(a) DBA, paper16 channels", t_ours, float("nan"), "tslearn missing"))

    # ---- (b) LA fit + smooth
    try:
        from statsmodels.tsa.statespace.mlemodel import MLEModel
    except ImportError:
        MLEModel = None
    la_stacks = [s.transpose(0, 2, 1).copy() for s in stacks]  # (C, L, K)
    t_la = timeit(lambda: [la_average_many(s) for s in la_stacks], repeat)
    ours_fits = [la_average_many(s) for s in la_stacks]
    if MLEModel is not None:
        class LocalLevelSM(MLEModel):
            def __init__(self, endog):
                super().__init__(endog, k_states=1, initialization="diffuse")
                self.k = endog.shape[1]
                self["design"] = np.ones((self.k, 1))
                self["transition"] = [[1.0]]
                self["selection"] = [[1.0]]

            start_params = np.ones(2)

            def transform_params(self, u):
                return np.exp(u)

            def untransform_params(self, c):
                return np.log(c)

            def update(self, params, **kw):
                params = super().update(params, **kw)
                self["state_cov", 0, 0] = params[0]
                self["obs_cov"] = np.eye(self.k) * params[1]

        from mocap_studio.core.la import _start_values

        sub = la_stacks[:1]
        sub_ch = sum(s.shape[0] for s in sub)
        starts = []
        for s in sub:
            for c in range(s.shape[0]):
                st = _start_values(s[c], True)
                starts.append(np.exp(st[0]) if st is not None else None)

        def run_sm():
            out = []
            i = 0
            for s in sub:
                for c in range(s.shape[0]):
                    if starts[i] is None:
                        out.append(None)
                    else:
                        m = LocalLevelSM(s[c])
                        r = m.fit(start_params=starts[i], method="bfgs", disp=False, maxiter=500)
                        sm = m.smooth(r.params)
                        out.append((r.llf, sm.smoothed_state[0]))
                    i += 1
            return out

        t0 = time.perf_counter()
        sm_out = run_sm()
        t_sm = (time.perf_counter() - t0) * n_ch / sub_ch
        diffs = [ours_fits[0][c].loglik - sm_out[c][0] for c in range(sub_ch) if sm_out[c]]
        note = (f"{n_ch} channels, shared h; statsmodels timed on {sub_ch} and scaled; "
                f"loglik ours - statsmodels: min {min(diffs):+.2e}, max {max(diffs):+.2e}")
        rows.append(("(b) LA fit + smooth", t_la, t_sm, note))
    else:
        rows.append(("(b) LA fit + smooth", t_la, float("nan"), "statsmodels missing"))

    # ---- (c) DTW distance, two real channels
    a = np.ascontiguousarray(stacks[0][8, 0])
    b = np.ascontiguousarray(stacks[0][8, 1])
    reps = 200 if args.quick else 1000

    def ours_dtw():
        for _ in range(reps):
            dtw_distance(a, b)

    try:
        from dtaidistance import dtw as dtai

        dtai.distance_fast(a, b)

        def peer_dtw():
            for _ in range(reps):
                dtai.distance_fast(a, b)

        t_peer = timeit(peer_dtw, 5) / reps
        peer_note = "dtaidistance.distance_fast (C, symmetric1 squared cost)"
    except Exception as exc:  # pragma: no cover
        t_peer = float("nan")
        peer_note = f"dtaidistance unavailable: {exc}"
    t_d = timeit(ours_dtw, 5) / reps
    rows.append((f"(c) DTW distance, {len(a)}x{len(b)}", t_d, t_peer, peer_note))

    print()
    print("| benchmark | ours [s] | peer [s] | speed-up | notes |")
    print("|---|---|---|---|---|")
    for name, t1, t2, note in rows:
        ratio = t2 / t1 if t1 > 0 else float("nan")
        print(f"| {name} | {t1:.4g} | {t2:.4g} | {ratio:.1f}x | {note} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

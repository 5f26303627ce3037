"""NA-rot (docs/method.md §12) and the 3D measures (docs/method.md §13) on the real data: speed, memory, quality.

(a) Speed, warm (medians of repeats after a compiling run, ours and the peer in turn), a
    10-recording suit group, every joint: NA-rot (medoid + DBA) on 1 thread and on the pool,
    beside tslearn's ``dtw_barycenter_averaging`` on the same flattened pose vectors
    (root-relative positions, K × L × 3J) from the same start (our medoid, given to tslearn for
    free; ours finds it in the timed run) and the same cap of 10 updates, tol = 0 for both, both
    under one BLAS thread (``kernels.blas_threads``; without it both suffer on a loaded
    machine). Also the default run (max_iter 50, tol 1e-5), the 3D measures of one template, and
    LA-rot + NA-rot from the recordings (the aim for both: under 0.3 s).
(b) Size: NA-rot of 100 suit recordings (both sessions, ten techniques, time-normalised
    together: a size test, not a technique; the medoid among a seeded 30).
(c) Memory: 100 recordings of 500 frames (the suit's resampled by slerp): NA-rot, then aligned
    and plain measures of its template. Peak of numpy's allocations (tracemalloc) and growth of
    the process's peak RSS over the same step (kernel work arrays are not seen by tracemalloc).
(d) Quality, every group of both datasets with at least two recordings: aligned MPJPE (cm, docs/method.md
    §13, mean over joints, template frames and recordings, each recording at its own length)
    of the NA-rot template, of the medoid recording taken as the template, and of the paper
    NA template (``engine.average_group(..., methods=("na",)).template("na")``).

Inputs: the product's joint quaternions and slerp time normalisation (``la_rot.la_rot_inputs``,
shared by LA-rot and NA-rot; not timed except where said). Run:  python benchmarks/bench_na_rot.py [--quick] [--only a,b,c,d]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
DATA = REPO.parent / "shared" / "data"
DATASETS = ("shorin_ryu", "bandai_namco_1")
SPEED_GROUP = DATA / "shorin_ryu" / "session1" / "mae_geri_left"

from bench_kernels import load_average, median_time  # noqa: E402 -- the benchmarks' shared timing helpers


def interleaved_medians(functions, repeat: int) -> list[float]:
    """Median seconds of each function, run in turn round after round (after one warm round),
    so that a machine whose load changes during the run weighs on all of them alike."""
    times = [[] for _ in functions]
    for round_ in range(repeat + 1):
        for f, out in zip(functions, times):
            t0 = time.perf_counter()
            f()
            if round_:
                out.append(time.perf_counter() - t0)
    return [statistics.median(t) for t in times]


def tracks(recordings, length=None):
    """(Q (K, L, J, 4), T (K, L, P)) time-normalised to L (default: the longest), as LA-rot's."""
    from mocap_studio.core.la_rot import la_rot_inputs

    return la_rot_inputs(recordings, length)


def load(folder):
    from mocap_studio.core.dataset import load_group

    return load_group(folder).recordings


# --------------------------------------------------------------------------------------------
# (a) speed beside tslearn, (b) a 100-recording group, (c) memory
# --------------------------------------------------------------------------------------------


def bench_speed(repeat: int):
    from tslearn.barycenters import dtw_barycenter_averaging

    from mocap_studio.core.la_rot import la_rot_average
    from mocap_studio.core.metrics3d import aligned_errors, plain_errors
    from mocap_studio.core.na_rot import na_rot_average, pose_medoid
    from mocap_studio.core.pose_positions import root_relative_positions, skeleton_arrays
    from mocap_studio.kernels.blas_threads import single_threaded_blas

    recordings = load(SPEED_GROUP)
    parents, offsets = skeleton_arrays(recordings[0].skeleton)
    q, t = tracks(recordings)
    k, length, joints = q.shape[:3]
    print(f"\n(a) {SPEED_GROUP.relative_to(DATA)}: K = {k}, L = {length}, J = {joints} (poses of {3 * joints} numbers)")
    capped = dict(max_iter=10, tol=0.0)
    ours = na_rot_average(q, t, parents, offsets, **capped)
    flat = root_relative_positions(q, parents, offsets).reshape(k, length, -1)

    def peer():  # under the same one-thread BLAS as ours: on a loaded machine tslearn suffered 10× without
        with single_threaded_blas():
            return dtw_barycenter_averaging(flat, init_barycenter=flat[ours.medoid], max_iter=10, tol=0.0)

    positions = flat.reshape(k, length, joints, 3)
    t_peer, t_one, t_all, t_medoid = interleaved_medians(
        [
            peer,
            lambda: na_rot_average(q, t, parents, offsets, n_jobs=1, **capped),
            lambda: na_rot_average(q, t, parents, offsets, **capped),
            lambda: pose_medoid(positions),
        ],
        repeat,
    )
    print(
        f"10 updates, same start: tslearn {t_peer * 1e3:7.1f} ms | NA-rot (with its medoid search) "
        f"1 thread {t_one * 1e3:6.1f} ms ({t_peer / t_one:4.1f}×), all cores {t_all * 1e3:6.1f} ms "
        f"({t_peer / t_all:4.1f}×); NA-rot made {ours.iterations} updates; its medoid search alone "
        f"{t_medoid * 1e3:.1f} ms (all cores), so the updates from the same start {t_peer / (t_all - t_medoid):4.1f}×"
    )
    full = na_rot_average(q, t, parents, offsets)
    t_full = median_time(lambda: na_rot_average(q, t, parents, offsets), repeat)
    tq = full.quaternions
    tpos = root_relative_positions(tq, parents, offsets)
    pos = root_relative_positions(q, parents, offsets)
    t_aligned = median_time(lambda: aligned_errors(tpos, tq, list(pos), list(q)), repeat)
    t_plain = median_time(lambda: plain_errors(tpos, tq, pos, q), repeat)
    print(
        f"default run (max_iter 50, tol 1e-5): {t_full * 1e3:.1f} ms, {full.iterations} updates, medoid X{full.medoid + 1}; "
        f"3D measures of one template: aligned {t_aligned * 1e3:.1f} ms, plain {t_plain * 1e3:.1f} ms"
    )

    def both_methods():  # what the engine will run per group: one time normalisation, two templates
        q, t = tracks(recordings)
        la_rot_average(q, t)
        na_rot_average(q, t, parents, offsets)

    t_both = median_time(both_methods, repeat)
    print(
        f"LA-rot + NA-rot from the recordings (Euler → quaternions and slerp included): {t_both * 1e3:.1f} ms "
        f"(the aim: under 300 ms)"
    )


def hundred_recordings():
    files = sorted((DATA / "shorin_ryu").glob("session*/*/*.bvh"))[:100]
    from mocap_studio.core.bvh import read_bvh

    return [read_bvh(f) for f in files]


def bench_size(recordings, repeat: int):
    from mocap_studio.core.na_rot import na_rot_average
    from mocap_studio.core.pose_positions import skeleton_arrays

    parents, offsets = skeleton_arrays(recordings[0].skeleton)
    q, t = tracks(recordings)
    result = na_rot_average(q, t, parents, offsets)
    seconds = median_time(lambda: na_rot_average(q, t, parents, offsets), repeat)
    print(
        f"\n(b) {len(recordings)} suit recordings, L = {q.shape[1]}: NA-rot {seconds:.2f} s warm "
        f"({result.iterations} updates, medoid X{result.medoid + 1} among a sample of 30: {result.medoid_sampled})"
    )


def bench_memory(recordings):
    from mocap_studio.core.metrics3d import aligned_errors, plain_errors
    from mocap_studio.core.na_rot import na_rot_average
    from mocap_studio.core.pose_positions import root_relative_positions, skeleton_arrays

    parents, offsets = skeleton_arrays(recordings[0].skeleton)
    q, t = tracks(recordings, 500)
    small = na_rot_average(q[:3, :50], t[:3, :50], parents, offsets, max_iter=1)  # compile outside the count
    del small
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    tracemalloc.start()
    result = na_rot_average(q, t, parents, offsets)
    pos = root_relative_positions(q, parents, offsets)
    tpos = root_relative_positions(result.quaternions, parents, offsets)
    aligned = aligned_errors(tpos, result.quaternions, list(pos), list(q))
    plain = plain_errors(tpos, result.quaternions, pos, q)
    current, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss_after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    inputs = (q.nbytes + t.nbytes) / 2**20
    print(
        f"\n(c) {q.shape[0]} recordings × {q.shape[1]} frames × {q.shape[2]} joints: inputs {inputs:.0f} MB; "
        f"during NA-rot + aligned + plain measures: numpy peak {peak / 2**20:.0f} MB (tracemalloc), "
        f"process peak RSS +{rss_after - rss_before:.0f} MB; aligned MPJPE {aligned.mpjpe:.2f}, plain {plain.mpjpe:.2f}"
    )


# --------------------------------------------------------------------------------------------
# (d) quality
# --------------------------------------------------------------------------------------------


def group_folders():
    from mocap_studio.core.dataset import find_group_directories

    for name in DATASETS:
        if (DATA / name).is_dir():
            for folder in find_group_directories(DATA / name):
                yield name, folder


def aligned_mpjpe(template_q, recordings_q, parents, offsets, recordings_pos):
    from mocap_studio.core.metrics3d import aligned_errors
    from mocap_studio.core.pose_positions import root_relative_positions

    tpos = root_relative_positions(template_q, parents, offsets)
    return aligned_errors(tpos, template_q, recordings_pos, recordings_q)


def quality_row(recordings):
    """(K, aligned MPJPE of NA-rot, of the medoid recording, of the paper NA; NA-rot's result)."""
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.na_rot import na_rot_average
    from mocap_studio.core.pose_positions import root_relative_positions, skeleton_arrays
    from mocap_studio.core.results import AveragingParameters
    from mocap_studio.core.rotations import joint_quaternions

    recording_quaternions = lambda r: joint_quaternions(r.skeleton, r.motion)  # noqa: E731

    parents, offsets = skeleton_arrays(recordings[0].skeleton)
    q, t = tracks(recordings)
    result = na_rot_average(q, t, parents, offsets)
    own_q = [recording_quaternions(r) for r in recordings]  # each recording at its own length
    own_pos = [root_relative_positions(x, parents, offsets) for x in own_q]
    na_template = average_group(recordings, AveragingParameters(methods=("na",))).template("na")
    templates = {
        "na-rot": result.quaternions,
        "medoid": own_q[result.medoid],
        "na": recording_quaternions(na_template),
    }
    errors = {k: aligned_mpjpe(v, own_q, parents, offsets, own_pos) for k, v in templates.items()}
    return errors, result


def bench_quality(quick: bool):
    print("\n(d) aligned MPJPE (cm) per group: NA-rot vs the medoid recording vs the paper NA template")
    print(f"{'group':44s} {'K':>3s} {'NA-rot':>7s} {'medoid':>7s} {'NA':>7s} {'vs NA':>6s} {'iter':>4s} {'rises':>5s}")
    rows = []
    for dataset, folder in group_folders():
        recordings = load(folder)
        if len(recordings) < 2:
            print(f"{dataset + '/' + folder.name:44s} {len(recordings):3d}  (one recording: nothing to average)")
            continue
        errors, result = quality_row(recordings)
        e = {k: v.mpjpe for k, v in errors.items()}
        rises = int(np.sum(np.diff(result.costs) > 0))
        label = f"{dataset}/{folder.relative_to(DATA / dataset)}"
        print(
            f"{label:44s} {len(recordings):3d} {e['na-rot']:7.2f} {e['medoid']:7.2f} {e['na']:7.2f} "
            f"{1 - e['na-rot'] / e['na']:6.0%} {result.iterations:4d} {rises:5d}"
        )
        rows.append((dataset, e, errors))
        if quick and len(rows) >= 3:
            break
    for dataset in DATASETS:
        sub = [e for d, e, _ in rows if d == dataset]
        if not sub:
            continue
        mean = {k: float(np.mean([e[k] for e in sub])) for k in sub[0]}
        below = sum(e["na-rot"] < e["medoid"] for e in sub)
        gain = float(np.mean([1 - e["na-rot"] / e["na"] for e in sub]))
        print(
            f"{dataset}: {len(sub)} groups, mean NA-rot {mean['na-rot']:.2f} / medoid {mean['medoid']:.2f} / NA "
            f"{mean['na']:.2f} cm; NA-rot below the medoid on {below}/{len(sub)} groups; "
            f"{gain:.0%} below NA on average (per group), {1 - mean['na-rot'] / mean['na']:.0%} of the means"
        )
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and groups")
    parser.add_argument("--only", default="a,b,c,d", help="sections to run, e.g. a,d")
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    sections = set(args.only.split(","))
    print(f"bench_na_rot: {os.cpu_count()} cores, {load_average()}")
    repeat = 3 if args.quick else 9
    if "a" in sections:
        bench_speed(repeat)
    if sections & {"b", "c"}:
        recordings = hundred_recordings()
        if "b" in sections:
            bench_size(recordings, 1 if args.quick else 3)
        if "c" in sections:
            bench_memory(recordings)
    if "d" in sections:
        bench_quality(args.quick)


if __name__ == "__main__":
    main()

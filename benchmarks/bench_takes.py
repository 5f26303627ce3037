"""Cutting takes (core/takes): accuracy against the lab's cuts, the template search, speed and
memory, beside a plain baseline and stumpy's matrix profile.

(a) Shorin-Ryu sessions 1 and 2, one take per group rebuilt from the lab's files
    (tests/support/real_takes.py: consecutive cuts each shared frame once; the blocks with a hold
    and a slerp return). Per group: the repetitions found without a count; the share of the lab's
    boundaries (every repetition's first and last frame) within 0.1 s, and of the inner ones (the
    take's own first and last frame left out); the same with the count given; and the baseline
    of a plain baseline (the count given, the deepest minima of the smoothed whole-body angular speed).
    The settings were chosen on session 1; session 2 is data they did not see.
(b) The NA-rot template (the engine's, core/engine.py average_group) of the found repetitions
    beside the one of the lab's files: the aligned MPJPE between the two (core/metrics3d.py).
(c) --like on mixed takes (a kick group's files, then a block group's): kicks found, blocks taken.
(d) Bandai Namco: its files are separate takes, not cuts; one style's take repeated (the format,
    exact repetitions) and six styles of one action (repetitions that differ much) joined.
(e) A 60,000-frame take (a rebuilt take repeated): time and peak traced memory at 15,000, 30,000
    and 60,000 frames, beside stumpy's matrix profile (``stump``) of the first principal
    component of the same features at the same rate, window one period.

Run:  python benchmarks/bench_takes.py [--skip-templates] [--only a,b,c,d,e]
"""

from __future__ import annotations

import argparse
import sys
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))

from bench_kernels import load_average  # noqa: E402 -- the benchmarks' shared helpers

from support import real_takes as rt  # noqa: E402 -- the takes rebuilt from ../shared/data

TOLERANCE = 0.1  # s
BASELINE_SMOOTHING = 0.05  # s, the Gaussian over the angular speed
BASELINE_SEPARATION = 0.3  # s between two chosen minima
KICKS = ("mae_geri_left", "mae_geri_right", "hiza_geri_left", "hiza_geri_right", "yoko_geri_left", "yoko_geri_right")


def baseline_cuts(recording, count):
    """A plain baseline: with the count given, the count − 1 deepest local minima of the
    smoothed whole-body angular speed (at least 0.3 s apart) cut the take back to back."""
    from scipy.ndimage import gaussian_filter1d

    from mocap_studio.core.quaternions import geodesic_angle
    from mocap_studio.core.rotations import joint_quaternions

    q = joint_quaternions(recording.skeleton, recording.motion)
    speed = geodesic_angle(q[1:], q[:-1]).sum(axis=1) / recording.frame_time
    speed = gaussian_filter1d(np.concatenate([speed[:1], speed]), BASELINE_SMOOTHING / recording.frame_time)
    minima = [i for i in range(1, len(speed) - 1) if speed[i] <= speed[i - 1] and speed[i] < speed[i + 1]]
    chosen = []
    for i in sorted(minima, key=lambda i: speed[i]):
        if len(chosen) == count - 1:
            break
        if all(abs(i - c) * recording.frame_time >= BASELINE_SEPARATION for c in chosen):
            chosen.append(i)
    edges = [0, *sorted(chosen), len(speed) - 1]
    return list(zip(edges, edges[1:]))


def settling_ceiling(take) -> np.ndarray:
    """Seconds from each inner lab boundary to the slowest frame (the cutter's speed) within
    0.3 s of it: what settling at the slowest frame could reach if the search were perfect."""
    from mocap_studio.core.takes.cutter import DEFAULTS
    from mocap_studio.core.takes.features import take_signals

    speed = take_signals(take.recording, DEFAULTS.speed_smoothing).speed
    reach = int(round(0.3 / take.recording.frame_time))
    inner = take.boundaries[1:-1]
    out = []
    for frame in inner:
        low, high = max(0, frame - reach), min(len(speed) - 1, frame + reach)
        out.append(abs(low + int(np.argmin(speed[low : high + 1])) - frame))
    return np.array(out) * take.recording.frame_time


def shares(found, truth, frame_time):
    errors = rt.boundary_errors(found, truth, frame_time)
    inner = errors[1:-1]
    return float(np.mean(errors <= TOLERANCE)), float(np.mean(inner <= TOLERANCE)), float(np.median(errors)), errors


def bench_accuracy(sessions):
    from mocap_studio.core.takes.cutter import cut_take

    print(f"\n(a) Shorin-Ryu takes, boundaries within {TOLERANCE} s of the lab's cuts ({load_average()})")
    print(
        "| session | group | found | within 0.1 s | inner | median error | --count 10: within | baseline: within | inner | ceiling: inner |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    found_cuts, totals = {}, {}
    for session in sessions:
        for group in rt.GROUPS:
            take = rt.shorin_take(session, group)
            cuts = cut_take(take.recording)
            found = [(r.first, r.last) for r in cuts.repetitions]
            counted = [(r.first, r.last) for r in cut_take(take.recording, count=len(take.cuts)).repetitions]
            base = baseline_cuts(take.recording, len(take.cuts))
            ours, with_count, plain = (shares(f, take.cuts, 0.01) for f in (found, counted, base))
            ceiling = settling_ceiling(take)
            found_cuts[session, group] = (take, found)
            for key, value in (
                ("ours", ours[3]),
                ("count", with_count[3]),
                ("baseline", plain[3]),
                ("ceiling", ceiling),
            ):
                totals.setdefault((session, key), []).extend(value)
                if group not in rt.BLOCKS:
                    totals.setdefault((session, key + " (no blocks)"), []).extend(value)
            totals.setdefault((session, "counts"), []).append(len(found) == len(take.cuts))
            print(
                f"| {session} | {group} | {len(found)}/{len(take.cuts)} | {ours[0]:.0%} | {ours[1]:.0%} | "
                f"{ours[2]:.3f} s | {with_count[0]:.0%} | {plain[0]:.0%} | {plain[1]:.0%} | {np.mean(ceiling <= TOLERANCE):.0%} |"
            )
    for session in sessions:
        seen = "settings chosen here" if session == "session1" else "not seen by the settings"
        parts = [
            f"{k}: {np.mean(np.array(totals[session, k]) <= TOLERANCE):.1%}"
            for k in (
                "ours",
                "ours (no blocks)",
                "count",
                "count (no blocks)",
                "baseline",
                "baseline (no blocks)",
                "ceiling",
                "ceiling (no blocks)",
            )
        ]
        print(f"{session} ({seen}): counts right {sum(totals[session, 'counts'])}/12; " + ", ".join(parts))
    return found_cuts


def na_rot(recordings):
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.parameters import AveragingParameters

    parameters = AveragingParameters(methods=("na-rot",), geodesic_threshold=None)
    return average_group(recordings, parameters, templates_only=True).template("na-rot")


def template_distance(a, b) -> float:
    """Aligned MPJPE (docs/method.md §13) of template b against template a, a's skeleton placing both."""
    from mocap_studio.core.metrics3d import aligned_errors
    from mocap_studio.core.pose_positions import root_relative_positions, skeleton_arrays
    from mocap_studio.core.rotations import joint_quaternions

    parents, offsets = skeleton_arrays(a.skeleton)
    qa, qb = joint_quaternions(a.skeleton, a.motion), joint_quaternions(b.skeleton, b.motion)
    pa, pb = root_relative_positions(qa, parents, offsets), root_relative_positions(qb, parents, offsets)
    return aligned_errors(pa, qa, [pb], [qb]).mpjpe


def bench_templates(found_cuts):
    print(f"\n(b) NA-rot of the found repetitions beside NA-rot of the lab's files, aligned MPJPE ({load_average()})")
    print("| session | group | aligned MPJPE (cm) |")
    print("|---|---|---|")
    for (session, group), (take, found) in found_cuts.items():
        lab = rt.read_group(rt.SHORIN / session / group)
        ours = [take.recording.with_motion(take.recording.motion[a : b + 1]) for a, b in found]
        print(f"| {session} | {group} | {template_distance(na_rot(lab), na_rot(ours)):.2f} |")


def bench_mixed(sessions):
    from mocap_studio.core.takes.cutter import cut_take, group_template

    print(f"\n(c) --like a kick group on takes of its files then a block group's, the four blocks ({load_average()})")
    print("| session | kick | kicks found (each block take) | blocks taken (all four) | kick boundaries within 0.1 s |")
    print("|---|---|---|---|---|")
    for session in sessions:
        for kick in KICKS:
            template = group_template(rt.read_group(rt.SHORIN / session / kick), kick)
            found, taken, within = [], 0, []
            for block in rt.BLOCKS:
                take, kicks = rt.mixed_take(session, kick, block)
                end = take.cuts[kicks - 1][1]
                reps = [(r.first, r.last) for r in cut_take(take.recording, template=template).repetitions]
                on_kicks = [r for r in reps if r[1] <= end + 30]
                found.append(f"{len(on_kicks)}/{kicks}")
                taken += len(reps) - len(on_kicks)
                within.append(np.mean(rt.boundary_errors(on_kicks, take.cuts[:kicks], 0.01) <= TOLERANCE))
            print(f"| {session} | {kick} | {', '.join(found)} | {taken} | {np.mean(within):.0%} |")


def in_rests(found, take) -> float:
    """The share of the take's inner joins (one source's end, the next one's start) where a found
    boundary lies in the rest between the two sources' movements (±0.1 s): frames where the
    smoothed whole-body speed stays under 10% of the source's own peak are its rest."""
    from mocap_studio.core.takes.features import take_signals

    speed = take_signals(take.recording, 0.04).speed
    moving = []
    for a, b in take.cuts:
        fast = np.flatnonzero(speed[a : b + 1] > 0.1 * speed[a : b + 1].max())
        moving.append((a + int(fast[0]), a + int(fast[-1])))
    slack = int(round(TOLERANCE / take.recording.frame_time))
    boundaries = [b for _, b in found[:-1]]
    hits = [
        any(moving[k][1] - slack <= x <= moving[k + 1][0] + slack for x in boundaries) for k in range(len(moving) - 1)
    ]
    return float(np.mean(hits))


def bench_bandai():
    from mocap_studio.core.bvh import read_bvh
    from mocap_studio.core.takes.cuts import TakeError
    from mocap_studio.core.takes.cutter import cut_take, group_template
    from mocap_studio.core.takes.joining import join_with_blends

    print(f"\n(d) Bandai Namco (30 fps, six channels a joint), rebuilt takes ({load_average()})")
    print(
        "| take | sources | found | within 0.1 s of the files' edges | joins cut in the rest between movements | --count: in the rest | --like the action's 15 styles: found |"
    )
    print("|---|---|---|---|---|---|---|")
    for action in rt.BANDAI_TAKES:
        one = read_bvh(rt.BANDAI / action / f"dataset-1_{action}_normal_001.bvh")
        cases = [(f"{action}, normal ×5", join_with_blends([one] * 5)), (f"{action}, 6 styles", rt.bandai_take(action))]
        template = group_template(rt.read_group(rt.BANDAI / action), action)
        for name, take in cases:
            row = [name, str(len(take.cuts))]
            for kwargs in ({}, {"count": len(take.cuts)}, {"template": template}):
                try:
                    reps = [(r.first, r.last) for r in cut_take(take.recording, **kwargs).repetitions]
                except TakeError as exc:  # what the cutter says, shortly, in the table
                    said = "nothing repeats" if "no repeated movement" in str(exc) else "no occurrence"
                    row += [f"refused: {said}"] + (["", ""] if not kwargs else [])
                    continue
                edges = np.mean(rt.boundary_errors(reps, take.cuts, take.recording.frame_time) <= TOLERANCE)
                if not kwargs:
                    row += [str(len(reps)), f"{edges:.0%}", f"{in_rests(reps, take):.0%}"]
                elif "count" in kwargs:
                    row.append(f"{in_rests(reps, take):.0%}")
                else:
                    row.append(str(len(reps)))
            print("| " + " | ".join(row) + " |")


def bench_long(frames_list):
    import stumpy

    from mocap_studio.core.takes.cutter import cut_take
    from mocap_studio.core.takes.features import reduce_rate, take_signals

    base = rt.shorin_take("session1", "mae_geri_right")
    stumpy.stump(np.random.default_rng(0).normal(size=200), 20)  # compile stumpy's kernels first
    cut_take(base.recording)  # and ours
    print(f"\n(e) a long take (session 1 mae_geri_right repeated): time and peak traced memory ({load_average()})")
    print(
        "| frames | cut: seconds | peak MB | repetitions (truth) | within 0.1 s | stumpy.stump of PC1: seconds | ratio |"
    )
    print("|---|---|---|---|---|---|---|")
    for frames in frames_list:
        take = rt.long_take(base, frames)
        tracemalloc.start()
        t0 = time.perf_counter()
        cuts = cut_take(take.recording)
        seconds = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1] / 1e6
        tracemalloc.stop()
        reps = [(r.first, r.last) for r in cuts.repetitions]
        within = np.mean(rt.boundary_errors(reps, take.cuts, 0.01) <= TOLERANCE)
        x = reduce_rate(take_signals(take.recording, 0.04).features, cuts.parameters["search_factor"])
        x = x - x.mean(axis=0)
        pc1 = x @ np.linalg.svd(x[:: max(1, len(x) // 2000)], full_matrices=False)[2][0]
        window = max(4, cuts.template_frames // cuts.parameters["search_factor"])
        t0 = time.perf_counter()
        with warnings.catch_warnings():  # the repeated take's copies are exact: zero distances, which stumpy remarks on
            warnings.simplefilter("ignore")
            stumpy.stump(pc1, window)
        peer = time.perf_counter() - t0
        print(
            f"| {frames} | {seconds:.2f} | {peak:.0f} | {len(reps)} ({len(take.cuts)}) | {within:.0%} | {peer:.2f} | {peer / seconds:.2f} |"
        )


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--only", default="a,b,c,d,e", help="the parts to run (default all)")
    parser.add_argument("--sessions", default="session1,session2")
    args = parser.parse_args()
    if not rt.available():
        sys.exit(f"the real recordings are not at {rt.SHORIN}")
    parts, sessions = set(args.only.split(",")), args.sessions.split(",")
    found = bench_accuracy(sessions) if parts & {"a", "b"} else {}
    if "b" in parts:
        bench_templates(found)
    if "c" in parts:
        bench_mixed(sessions)
    if "d" in parts:
        bench_bandai()
    if "e" in parts:
        bench_long([15000, 30000, 60000])


if __name__ == "__main__":
    main()

"""Feedback per repetition (coaching/feedback.py): its cost beside the averaging it follows, and its
departures beside the naive loop reference of the tests (tests/support/naive_feedback.py).

(a) Per group of the real data: the averaging (``engine.average_group`` with the default
    parameters: LA and NA, and their rotation-space twins for the 3D flag), then the feedback
    against NA-rot (warm: median of three), and their ratio.
(b) One repetition of one group: every reported joint's departure at every template frame and its
    aligned frame, by ``departures.departures`` (one call over all pairs) and by the naive
    reference (the template's pose with the one joint swapped in, forward kinematics by scipy's
    rotations, one pair and joint at a time), their ratio, and the largest difference.

Run:  python benchmarks/bench_feedback.py [--quick]      (prints the machine's load beside the figures)
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))
DATA = REPO.parent / "shared" / "data"
GROUPS = [f"shorin_ryu/session1/{g}" for g in ("age_uke_left", "empi_right", "mae_geri_left", "yoko_geri_right")] + [
    "bandai_namco_1/bow",
    "bandai_namco_1/walk",
]


def load() -> str:
    return " ".join(f"{v:.1f}" for v in os.getloadavg())


def timed(function, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def against_the_averaging(groups) -> None:
    from mocap_studio.coaching.feedback import group_feedback
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.engine import average_group

    print(f"(a) feedback beside averaging, load {load()}")
    print(f"{'group':38s} {'K':>3s} {'L':>4s} {'average s':>10s} {'feedback s':>11s} {'ratio':>6s}")
    for path in groups:
        group = load_group(DATA / path, DATA)
        started = time.perf_counter()
        result = average_group(group)
        averaging = time.perf_counter() - started
        group_feedback(result)  # warm
        feedback = timed(lambda r=result: group_feedback(r))
        print(
            f"{path:38s} {len(result.recording_names):3d} {result.frames:4d} {averaging:10.3f} {feedback:11.3f} "
            f"{feedback / averaging:6.2f}"
        )
    print(f"load at the end {load()}")


def against_the_naive_loop(path: str) -> None:
    from mocap_studio.coaching.anatomy import body_of
    from mocap_studio.coaching.departures import departures, posture
    from mocap_studio.coaching.moments import matched_frames
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.parameters import AveragingParameters
    from mocap_studio.core.rotations import joint_quaternions
    from support.naive_feedback import naive_departure

    result = average_group(load_group(DATA / path, DATA), AveragingParameters(methods=("na-rot",)))
    skeleton = result.skeleton_template.skeleton
    body = body_of(skeleton)
    q_t = joint_quaternions(skeleton, result.template("na-rot").motion)
    q_r = result.poses.own_quaternions[1]
    p_t, p_r = result.poses.positions(q_t), result.poses.positions(q_r)
    matched = matched_frames(result.pose_errors["na-rot"].aligned.paths[1], len(q_t))
    frames = np.arange(len(q_t))
    shape = posture(q_t, p_t, body)
    up = shape.heading[0, 2]

    def ours():
        return departures(shape, posture(q_r, p_r, body, up), frames, matched, body).degrees

    children = {j: [c for c in range(len(body.parents)) if body.parents[c] == j] for j in range(len(body.parents))}

    def child(j):  # the principal child the segment points to (anatomy's choice, read off its segment)
        return next(
            (
                c
                for c in children[j]
                if np.allclose(body.offsets[c] / np.linalg.norm(body.offsets[c]), body.joints[j].segment)
            ),
            None,
        )

    def naive():
        out = np.full((len(frames), len(body.joints)), np.nan)
        for i in frames:
            for j in body.reported:
                end = skeleton.joints[j].end_sites[0] if skeleton.joints[j].end_sites else None
                out[i, j] = naive_departure(
                    q_t[i],
                    q_r[matched[i]],
                    j,
                    body.joints[j].kind,
                    parents=body.parents,
                    offsets=body.offsets,
                    child=child(j),
                    end_site=end,
                    roles=body.heading,
                    up=up,
                )[0]
        return out

    ours_seconds, ours_result = timed(ours), ours()
    started = time.perf_counter()
    naive_result = naive()
    naive_seconds = time.perf_counter() - started
    pairs = len(frames) * len(body.reported)
    print(
        f"\n(b) departures of one repetition of {path} ({len(frames)} frames × {len(body.reported)} joints = {pairs}), "
        f"load {load()}"
    )
    print(
        f"ours {ours_seconds * 1e3:.1f} ms, naive loop {naive_seconds:.2f} s, ratio {naive_seconds / ours_seconds:.0f}x; "
        f"largest difference {np.nanmax(np.abs(ours_result - naive_result)):.2e}°"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two groups only")
    args = parser.parse_args()
    if not DATA.is_dir():
        print(f"the real recordings are not at {DATA}", file=sys.stderr)
        return 2
    against_the_averaging(GROUPS[:1] + GROUPS[-2:-1] if args.quick else GROUPS)
    against_the_naive_loop(GROUPS[0])
    return 0


if __name__ == "__main__":
    sys.exit(main())

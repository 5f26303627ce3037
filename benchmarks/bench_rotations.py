"""LA-rot (docs/method.md §12) on the real data: speed beside the paper's LA, and plain MPJPE (docs/method.md §13).

(a) Speed, warm (median of repeats, after a run that compiles): LA-rot of a 10-recording suit
    group (every joint: J × 4 component fits) serially and on the shared pool, beside the paper's
    LA through the engine on the same group (every rotation channel, with its preprocessing,
    metrics and flags); and a 100-recording group (the suit's recordings of both sessions, ten
    techniques, time-normalised together: a size test, not a technique).
(b) Quality, every group of both datasets: plain MPJPE in file units (cm) of LA-rot's template
    and of the paper LA template (``engine.average_group(..., methods=("la",)).template("la")``)
    against the group's recordings — identity path after slerp time normalisation, mean over
    joints, frames and recordings — and the worst joint (mean over frames and recordings).
    "floor": the worst joint of the per-frame mean of the sources' positions (not a pose), about
    the least any linear-time template can reach under this measure: where repetitions differ in
    timing it is far from zero, and only a time-warping method (NA-rot) can do better.
    Poses: ``kinematics.forward_kinematics`` with the reference (first) recording's skeleton,
    root translation removed. Bandai Namco's joints carry position channels that FK uses in
    place of offsets and its ``Hips`` carries the body's translation, so every position channel
    is set to the reference's offset of its joint (the root's is zero): the pose then depends on
    rotations only, for both producers.

Run:  python benchmarks/bench_rotations.py [--quick]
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
DATA = REPO.parent / "shared" / "data"
DATASETS = ("shorin_ryu", "bandai_namco_1")
MPJPE_LIMIT = 18.0  # the aim's bound on any joint of any group (cm)


def median_time(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        function()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def rotation_only_motion(skeleton, motion: np.ndarray) -> np.ndarray:
    """Position channels replaced by the joint's offset (zero for the root): translation removed."""
    from mocap_studio.core.skeleton import POSITION_SUFFIXES

    out = np.array(motion, dtype=np.float64, copy=True)
    for index, (joint, cols) in enumerate(zip(skeleton.joints, skeleton.joint_channel_slices())):
        for k, channel in enumerate(joint.channels):
            if channel in POSITION_SUFFIXES:
                out[:, cols.start + k] = 0.0 if index == 0 else joint.offset[POSITION_SUFFIXES.index(channel)]
    return out


def joint_positions(skeleton, motion: np.ndarray) -> np.ndarray:
    from mocap_studio.core.kinematics import forward_kinematics

    pose = forward_kinematics(skeleton, rotation_only_motion(skeleton, motion))
    return pose.positions[:, : pose.joint_count]  # (L, J, 3), joints only


def quaternion_motion(skeleton, quaternions: np.ndarray) -> np.ndarray:
    from mocap_studio.core.rotations import template_motion, translation_columns

    translations = np.zeros((quaternions.shape[0], len(translation_columns(skeleton))))
    return template_motion(skeleton, quaternions, translations)


def plain_mpjpe(template: np.ndarray, sources: list[np.ndarray]) -> tuple[float, np.ndarray]:
    """Group figure and per-joint figures of template positions (L, J, 3) vs sources (L, J, 3)."""
    errors = np.stack([np.linalg.norm(template - s, axis=-1) for s in sources])  # (K, L, J)
    return float(errors.mean()), errors.mean(axis=(0, 1))


def evaluate_group(recordings, repeat: int) -> dict:
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.la_rot import la_rot_average, la_rot_inputs
    from mocap_studio.core.results import AveragingParameters

    skeleton = recordings[0].skeleton
    quaternions, translations = la_rot_inputs(recordings)
    result = la_rot_average(quaternions, translations)
    seconds = median_time(lambda: la_rot_average(*la_rot_inputs(recordings)), repeat)
    sources = [joint_positions(skeleton, quaternion_motion(skeleton, q)) for q in quaternions]
    rot = plain_mpjpe(joint_positions(skeleton, quaternion_motion(skeleton, result.quaternions)), sources)
    la_template = average_group(recordings, AveragingParameters(methods=("la",))).template("la")
    la = plain_mpjpe(joint_positions(skeleton, la_template.motion), sources)
    floor = plain_mpjpe(np.mean(sources, axis=0), sources)
    names = skeleton.joint_names
    return {
        "seconds": seconds,
        "la_rot": rot[0],
        "la": la[0],
        "floor_worst": float(floor[1].max()),
        "la_rot_worst": (float(rot[1].max()), names[int(rot[1].argmax())]),
        "la_worst": (float(la[1].max()), names[int(la[1].argmax())]),
    }


def groups_of(dataset: str):
    from mocap_studio.core.dataset import find_group_directories, load_group

    root = DATA / dataset
    for folder in find_group_directories(root):
        group = load_group(folder, root)
        if len(group.recordings) >= 2 and not group.errors:
            yield group.path, group.recordings


def speed(repeat: int) -> None:
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.la_rot import la_rot_average, la_rot_inputs
    from mocap_studio.core.results import AveragingParameters
    from mocap_studio.kernels.parallel import core_count

    suit = DATA / "shorin_ryu"
    ten = load_group(suit / "session1" / "mae_geri_left").recordings
    hundred = [
        r for s in ("session1", "session2") for f in sorted((suit / s).iterdir())[:5] for r in load_group(f).recordings
    ][:100]
    print(f"(a) speed, warm, median of {repeat} ({core_count()} cores; machine shared with other sessions)")
    print("| group | K × L × J | LA-rot, 1 thread (s) | LA-rot, pool (s) | paper LA via engine (s) | LA-rot / LA |")
    print("|---|---|---|---|---|---|")
    for label, recordings in (("shorin_ryu/session1/mae_geri_left", ten), ("100 suit recordings", hundred)):
        q, t = la_rot_inputs(recordings)
        la_rot_average(q, t)  # compile, warm the pool
        serial = median_time(lambda: la_rot_average(*la_rot_inputs(recordings), n_jobs=1), repeat)
        pooled = median_time(lambda: la_rot_average(*la_rot_inputs(recordings)), repeat)
        parameters = AveragingParameters(methods=("la",))
        average_group(recordings, parameters)  # compile
        paper = median_time(lambda: average_group(recordings, parameters), max(1, repeat // 2))
        print(
            f"| {label} | {q.shape[0]} × {q.shape[1]} × {q.shape[2]} | {serial:.3f} | {pooled:.3f} "
            f"| {paper:.3f} | {pooled / paper:.2f} |"
        )


def quality(repeat: int, quick: bool) -> None:
    print("\n(b) plain MPJPE (cm) of the template vs its recordings; worst joint = mean over frames and recordings")
    print("| group | K | LA-rot (s) | LA | LA-rot | LA-rot / LA | LA worst joint | LA-rot worst joint | floor |")
    print("|---|---|---|---|---|---|---|---|---|")
    for dataset in DATASETS:
        if not (DATA / dataset).is_dir():
            print(f"| {dataset}: skipped, {DATA / dataset} not found | | | | | | | | |")
            continue
        rows = []
        for path, recordings in groups_of(dataset):
            if quick and len(rows) >= 3:
                break
            row = evaluate_group(recordings, repeat)
            rows.append(row)
            print(
                f"| {dataset}/{path} | {len(recordings)} | {row['seconds']:.3f} | {row['la']:.2f} | {row['la_rot']:.2f} "
                f"| {row['la_rot'] / row['la']:.3f} | {row['la_worst'][0]:.1f} {row['la_worst'][1]} "
                f"| {row['la_rot_worst'][0]:.1f} {row['la_rot_worst'][1]} | {row['floor_worst']:.1f} |"
            )
        summarise(dataset, rows)


def summarise(dataset: str, rows: list[dict]) -> None:
    if not rows:
        return
    la, rot = np.array([r["la"] for r in rows]), np.array([r["la_rot"] for r in rows])
    worst = max(r["la_rot_worst"][0] for r in rows)
    print(
        f"| **{dataset}: mean of {len(rows)} groups** | | {np.mean([r['seconds'] for r in rows]):.3f} "
        f"| {la.mean():.2f} | {rot.mean():.2f} | {rot.mean() / la.mean():.3f} "
        f"| {max(r['la_worst'][0] for r in rows):.1f} (max) | {worst:.1f} (max) "
        f"| {max(r['floor_worst'] for r in rows):.1f} (max) |"
    )
    print(
        f"  {dataset}: LA-rot below LA on {int(np.sum(rot < la))} of {len(rows)} groups; "
        f"worst LA-rot joint {worst:.1f} cm ({'within' if worst <= MPJPE_LIMIT else 'ABOVE'} {MPJPE_LIMIT:.0f} cm)"
    )


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="three groups per dataset, fewer repeats")
    args = parser.parse_args()
    if not (DATA / "shorin_ryu").is_dir():
        print(f"skipped: {DATA / 'shorin_ryu'} not found (the shared/ data folder is absent)")
        return 0
    repeat = 3 if args.quick else 7
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, {os.cpu_count()} CPUs visible")
    speed(repeat)
    quality(repeat, args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())

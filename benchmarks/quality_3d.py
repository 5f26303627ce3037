"""The README's 3D figures, from reports of `mocap-studio average --methods all` (docs/method.md §13).

    mocap-studio average ../shared/data/shorin_ryu --methods all --report suit.json
    python benchmarks/quality_3d.py suit.json [bandai.json …]

Per dataset (a report): the mean over groups of each template's group figures (plain and aligned
MPJPE, in the files' units), on how many groups LA-rot's plain MPJPE is below LA's and NA-rot's
aligned MPJPE below the medoid recording's and below NA's (with the mean reduction per group),
and the worst joint of each template (its per-joint plain MPJPE, the mean over frames and
recordings). For a worst joint above the aim's 18 cm, the floor any template without time warp
has there: the plain error of the per-frame mean of the sources' positions (no valid pose, but
no template that keeps one time axis for all recordings gets closer), read from the data.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

LIMIT = 18.0
TEMPLATES = ("la", "na", "la-rot", "na-rot", "medoid")


def worst_joint(groups, template):
    best = (-1.0, "", "")
    for g in groups:
        for joint in g["joints"]:
            value = joint.get(template, {}).get("mpjpe_plain")
            if value is not None and value > best[0]:
                best = (value, g["path"], joint["name"])
    return best


def floor_of(root: str, group: str, joint: str) -> float:
    """Plain MPJPE of one joint of the per-frame mean of the sources' positions."""
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.pose_inputs import pose_inputs

    recordings = load_group(Path(root) / group, Path(root)).recordings
    poses = pose_inputs(recordings, max(r.frames for r in recordings))
    positions = poses.resampled_positions()  # (K, L, J, 3)
    j = poses.joint_names.index(joint)
    mean = positions[:, :, j].mean(axis=0)
    return float(np.linalg.norm(positions[:, :, j] - mean[None], axis=-1).mean())


def summarise(path: str) -> None:
    report = json.loads(Path(path).read_text())
    groups = [g for g in report["groups"] if g["channels"] and "errors_3d" in g]
    figure = {t: np.array([g["errors_3d"][t]["mpjpe_plain"] for g in groups]) for t in TEMPLATES}
    aligned = {t: np.array([g["errors_3d"][t]["mpjpe_aligned"] for g in groups]) for t in TEMPLATES}
    print(f"\n{report['root']}: {len(groups)} groups (channel set {report['channels']}, methods {report['method']})")
    print("| | " + " | ".join(TEMPLATES) + " |")
    print("|---|" + "---|" * len(TEMPLATES))
    print("| plain MPJPE, mean of groups | " + " | ".join(f"{figure[t].mean():.2f}" for t in TEMPLATES) + " |")
    print("| aligned MPJPE, mean of groups | " + " | ".join(f"{aligned[t].mean():.2f}" for t in TEMPLATES) + " |")
    worst = {t: worst_joint(groups, t) for t in TEMPLATES}
    print(
        "| worst joint, plain MPJPE | "
        + " | ".join(f"{worst[t][0]:.1f} ({worst[t][1]} {worst[t][2]})" for t in TEMPLATES)
        + " |"
    )
    n = len(groups)
    print(
        f"LA-rot plain below LA on {int(np.sum(figure['la-rot'] < figure['la']))}/{n} groups "
        f"({1 - figure['la-rot'].mean() / figure['la'].mean():.1%} of the mean); "
        f"NA-rot aligned below the medoid on {int(np.sum(aligned['na-rot'] < aligned['medoid']))}/{n}, "
        f"below NA on {int(np.sum(aligned['na-rot'] < aligned['na']))}/{n}, "
        f"{np.mean(1 - aligned['na-rot'] / aligned['na']):.0%} below NA on average per group"
    )
    for template in ("la-rot",):
        over = [
            (g["path"], j["name"], j[template]["mpjpe_plain"])
            for g in groups
            for j in g["joints"]
            if j[template]["mpjpe_plain"] > LIMIT
        ]
        for group, joint, value in over:
            print(
                f"  {template}: {group} {joint} {value:.1f} > {LIMIT:g}; the per-frame mean of the sources: "
                f"{floor_of(report['root'], group, joint):.1f}"
            )


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    for path in sys.argv[1:]:
        summarise(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""`mocap-studio demo-data OUT [--seed N]`: write the synthetic demo dataset and its ground truth."""

from __future__ import annotations

import json
from pathlib import Path

from ..core.demo_data import MANIFEST_NAME, write_demo_dataset


def add_arguments(parser):
    parser.add_argument("out", help="folder to write (new, empty, or a previous demo dataset, which is replaced)")
    parser.add_argument(
        "--seed", type=int, default=0, help="random seed; the same seed writes the same bytes (default 0)"
    )


def run(args) -> int:
    out = write_demo_dataset(Path(args.out), seed=args.seed)
    manifest = json.loads((out / MANIFEST_NAME).read_text(encoding="utf-8"))
    groups = manifest["groups"]
    recordings = sum(len(g["recordings"]) for g in groups)
    print(f"wrote {len(groups)} technique groups × {recordings // len(groups)} recordings to {out} (seed {args.seed})")
    for group in groups:
        frames = [r["frames"] for r in group["recordings"]]
        print(
            f"  {group['path']:<26} {len(frames):>3} recordings  {min(frames)}–{max(frames)} frames  {group['technique']}"
        )
    for failure in manifest["correction_failures"]:
        print(
            f"  angle correction made to fail: {failure['group']} {failure['channel']} in {', '.join(failure['recordings'])}"
        )
    takes = manifest.get("takes", [])
    if takes:
        print(f"  {len(takes)} continuous takes (one per technique, the cuts in the manifest): {out / 'takes'}")
    print(f"ground truth: {out / MANIFEST_NAME}")
    return 0

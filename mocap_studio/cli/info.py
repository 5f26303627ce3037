"""`mocap-studio info PATH [--json]`."""

from __future__ import annotations

import json
from pathlib import Path

from ..core.bvh import read_bvh
from ..core.dataset import dataset_summary, file_summary, scan_dataset
from ..core.errors import MocapInputError


def add_arguments(parser):
    parser.add_argument("path", help="a BVH file or a dataset folder")
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")


def run(args) -> int:
    path = Path(args.path)
    if path.is_file():
        summary = file_summary(read_bvh(path), str(path))
        print(json.dumps(summary, indent=2) if args.json else _file_text(summary))
        return 0
    if not path.exists():
        raise MocapInputError("no such file or folder", path)
    summary = dataset_summary(scan_dataset(path))
    print(json.dumps(summary, indent=2) if args.json else _folder_text(summary))
    return 0


def _file_text(s: dict) -> str:
    lines = [
        s["file"],
        f"  frames      {s['frames']}",
        f"  frame time  {s['frame_time']:g} s ({1 / s['frame_time']:g} Hz)",
        f"  joints      {len(s['joints'])}: {' '.join(s['joints'])}",
        f"  channels    {len(s['channels'])}",
    ]
    lines += [f"  warning: {w}" for w in s["warnings"]]
    return "\n".join(lines)


def _folder_text(s: dict) -> str:
    lines = [f"{s['root']}: {len(s['groups'])} technique groups"]
    for g in s["groups"]:
        frames = [r["frames"] for r in g["recordings"]]
        span = f"{min(frames)}–{max(frames)} frames" if frames else "no readable recording"
        lines.append(f"  {g['path']:<28} {len(g['recordings']):>3} recordings  {span}")
        lines += [f"    warning: {w}" for w in g["warnings"]]
        lines += [
            f"    error: {e['file']}{'' if e['line'] is None else ':' + str(e['line'])}: {e['message']}"
            for e in g["errors"]
        ]
    lines += [f"  not scanned: {k['file']}: {k['message']}" for k in s["skipped"]]
    return "\n".join(lines)

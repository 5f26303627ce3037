"""Compare two `mocap-studio average` outputs: the built application's against the installed package's.

    python packaging/compare_average_outputs.py OUT_A OUT_B

Each OUT holds ``report.json`` and ``templates/`` (as written by ``mocap-studio average PATH
--out OUT/templates --report OUT/report.json``). Every number in the reports except timings must
agree, and every template BVH must have the same skeleton and motion. Prints the largest
differences and exits 1 when anything differs by more than 1e-9 (relative to the value's size).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from mocap_studio.core.bvh import read_bvh

TOLERANCE = 1e-9
IGNORED_KEYS = {"timing", "timings"}  # wall-clock seconds differ from run to run


def compare_json(a, b, where: str, differences: list[str]) -> float:
    """The largest relative difference between numbers at the same place; structure must match."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) - IGNORED_KEYS != set(b) - IGNORED_KEYS:
            differences.append(f"{where}: keys differ: {sorted(set(a) ^ set(b))}")
            return math.inf
        return max([compare_json(a[k], b[k], f"{where}.{k}", differences) for k in a if k not in IGNORED_KEYS] or [0.0])
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            differences.append(f"{where}: {len(a)} items against {len(b)}")
            return math.inf
        return max([compare_json(x, y, f"{where}[{i}]", differences) for i, (x, y) in enumerate(zip(a, b))] or [0.0])
    if isinstance(a, bool) or isinstance(b, bool) or not isinstance(a, (int, float)) or not isinstance(b, (int, float)):
        if a != b:
            differences.append(f"{where}: {a!r} against {b!r}")
            return math.inf
        return 0.0
    if math.isnan(a) and math.isnan(b):
        return 0.0
    difference = abs(a - b) / max(1.0, abs(a), abs(b))
    if difference > TOLERANCE:
        differences.append(f"{where}: {a!r} against {b!r}")
    return difference


def compare_templates(folder_a: Path, folder_b: Path, differences: list[str]) -> tuple[int, float]:
    names_a = sorted(p.relative_to(folder_a) for p in folder_a.rglob("*.bvh"))
    names_b = sorted(p.relative_to(folder_b) for p in folder_b.rglob("*.bvh"))
    if names_a != names_b:
        differences.append(f"template files differ: {sorted(set(map(str, names_a)) ^ set(map(str, names_b)))}")
    largest = 0.0
    for name in sorted(set(names_a) & set(names_b)):
        a, b = read_bvh(folder_a / name), read_bvh(folder_b / name)
        if a.skeleton.channel_names != b.skeleton.channel_names or a.motion.shape != b.motion.shape:
            differences.append(f"{name}: skeleton or frame count differs")
            largest = math.inf
            continue
        difference = float(np.max(np.abs(a.motion - b.motion))) if a.motion.size else 0.0
        if difference > TOLERANCE * max(1.0, float(np.max(np.abs(a.motion)))):
            differences.append(f"{name}: motion differs by up to {difference:g}")
        largest = max(largest, difference)
    return len(names_a), largest


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    out_a, out_b = (Path(p) for p in argv)
    differences: list[str] = []
    report_a = json.loads((out_a / "report.json").read_text(encoding="utf-8"))
    report_b = json.loads((out_b / "report.json").read_text(encoding="utf-8"))
    report_a.pop("root", None), report_b.pop("root", None)  # where each run read from may differ
    report_difference = compare_json(report_a, report_b, "report", differences)
    channels = sum(len(group.get("channels", [])) for group in report_a.get("groups", []))
    count, template_difference = compare_templates(out_a / "templates", out_b / "templates", differences)
    print(f"report: {channels} channels' metrics, largest relative difference {report_difference:.3g}")
    print(f"templates: {count} BVH files, largest difference {template_difference:.3g} degrees")
    for line in differences[:20]:
        print(f"  differs: {line}")
    if differences:
        print(f"{len(differences)} differences")
        return 1
    print("same numbers")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

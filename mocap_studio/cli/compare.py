"""`mocap-studio compare TEMPLATE.bvh RECORDING.bvh [--json]`: where a recording departs from a template."""

from __future__ import annotations

import json
from pathlib import Path

from ..core.bvh import read_bvh
from ..core.errors import MocapInputError, printable
from ..recognition.compare import DEFAULT_MOMENTS, JOINT_SETS, Comparison, compare_recordings


def add_arguments(parser):
    parser.add_argument("template", help="the reference (a master's template or recording), BVH")
    parser.add_argument("recording", help="the recording to compare with it (a student's), BVH")
    parser.add_argument(
        "--joints",
        choices=JOINT_SETS,
        default="paper16",
        help="paper16: the paper's 16 joints, hands and feet left out (default); all: every joint",
    )
    parser.add_argument("--moments", type=int, default=DEFAULT_MOMENTS, help="how many moments of largest deviation")
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")


def run(args) -> int:
    for path in (args.template, args.recording):
        if not Path(path).is_file():
            raise MocapInputError("no such file", path)
    if args.moments < 0:
        raise MocapInputError(f"--moments must be ≥ 0, got {args.moments}")
    template = read_bvh(args.template)
    recording = read_bvh(args.recording)
    comparison = compare_recordings(template, recording, moments=args.moments, joints=args.joints)
    comparison.template_name = printable(args.template)
    comparison.recording_name = printable(args.recording)
    print(json.dumps(comparison.to_json(), indent=2) if args.json else text_report(comparison))
    return 0


def text_report(c: Comparison) -> str:
    lines = [
        f"{c.recording_name} against {c.template_name}",
        f"  aligned by DTW over the joint rotations (mean posture distance {c.alignment_distance:.4f}); "
        f"{c.frames} frames at {1 / c.frame_time:g} Hz; joints: {c.joint_set}",
        "",
        "Joints by mean angular deviation after alignment (degrees):",
        f"  {'joint':<16}{'mean':>8}{'max':>8}",
    ]
    for name, mean in c.ranking():
        lines.append(f"  {name:<16}{mean:>8.1f}{c.joint_max[c.joints.index(name)]:>8.1f}")
    if c.root is not None:
        lines += [
            "",
            f"Body orientation ({c.root}, facing fixed on the opening frames): "
            f"mean {c.root_deviation.mean():.1f}°, max {c.root_deviation.max():.1f}°",
        ]
    if c.moments:
        lines += ["", "Moments of largest deviation:"]
        for m in c.moments:
            lines.append(
                f"  {m.time:6.2f} s  frame {m.frame:>4} (template frame {m.template_frame:>4})  "
                f"mean {m.deviation:5.1f}°  most: {m.joint} {m.joint_deviation:.1f}°"
            )
    return "\n".join(lines)

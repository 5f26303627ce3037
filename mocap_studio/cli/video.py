"""`mocap-studio video GROUP_PATH --out FILE.mp4 [--speed 0.25] [--fps 30] [--methods la|na|both] [--size 800x600]`.

Averages one technique group and renders its sources and templates off screen, without a window:
the reviewed result when the dataset has a review session (its parameters, edits and exclusions,
as the window's Export video shows it), unless ``--ignore-session``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..core.errors import MocapInputError
from ..review.camera import FRAMED_PRESETS, CameraPreset
from ..review.playback import DEFAULT_SPEED
from ..review.scene import Arrangement, ColourMode
from ..review.view_state import TemplateLayout
from .parameter_options import add_parameter_options, parameters_from_args, parameters_over
from .session_option import add_session_option, session_to_follow


def add_arguments(parser):
    parser.add_argument("group", metavar="GROUP_PATH", help="a folder of BVH recordings of one technique")
    parser.add_argument("--out", required=True, metavar="FILE", help="output video, .mp4 or .gif")
    parser.add_argument(
        "--speed", type=float, default=DEFAULT_SPEED, help="playback speed, 0.05–2 (default %(default)s)"
    )
    parser.add_argument("--fps", type=float, default=30, help="video frames per second (default %(default)s)")
    add_parameter_options(parser, names=("methods",))  # the templates averaged and shown
    parser.add_argument("--size", default="800x600", help="WIDTHxHEIGHT in pixels (default %(default)s)")
    parser.add_argument(
        "--camera", choices=FRAMED_PRESETS, default=CameraPreset.FRONT, help="camera preset (default front)"
    )
    parser.add_argument(
        "--arrangement",
        choices=(Arrangement.ROW, Arrangement.ARC),
        default=Arrangement.ROW,
        help="how the sources stand behind",
    )
    parser.add_argument(
        "--compare",
        choices=tuple(TemplateLayout),
        default=TemplateLayout.SIDE,
        help="with both templates: side by side, overlaid on one spot, or split into two views (LA | NA)",
    )
    parser.add_argument(
        "--deviation",
        choices=tuple(ColourMode),
        default=ColourMode.OFF,
        help="colour template joints by their deviation from the sources",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    add_session_option(parser)


def run(args) -> int:
    from ..core.dataset import load_group
    from ..core.engine import average_group
    from ..render.video import check_size, parse_size, video_format
    from ..review.scene import ReviewScene

    group_dir = Path(args.group)
    if not group_dir.is_dir():
        raise MocapInputError("not a folder of recordings", group_dir)
    out = Path(args.out)
    suffix = video_format(out)
    size = parse_size(args.size)
    check_size(size, suffix)
    parameters = parameters_from_args(args, names=("methods",))
    reviewed = session_to_follow(args, group_dir, quiet=args.quiet)
    edits = []
    if reviewed is not None:
        parameters = parameters_over(reviewed.parameters, args, names=("methods",))
        edits = reviewed.edits(group_dir)

    group = load_group(group_dir, root=reviewed.dataset if reviewed is not None else None)
    if not group.recordings:
        raise MocapInputError("no readable BVH recording in this folder", group_dir)
    for warning in group.warnings:
        _say(args, f"warning: {warning}")
    _say(args, f"averaging {len(group.recordings)} recordings ({', '.join(m.upper() for m in parameters.methods)}) …")
    # refused when a file is unreadable, as `average` does
    result = average_group(group, parameters, edits=edits)
    for warning in result.warnings:
        _say(args, f"warning: {warning}")
    scene = ReviewScene.from_result(
        result,
        methods=parameters.methods,
        arrangement=args.arrangement,
        overlay_templates=args.compare != TemplateLayout.SIDE,
    )

    from ..render.video import render_video

    interactive = sys.stderr.isatty()

    def progress(done: int, total: int) -> None:
        if interactive and (done == total or done % 10 == 0):
            _say(args, f"\rrendering frame {done}/{total}", end="")

    count = render_video(
        scene,
        out,
        speed=args.speed,
        fps=args.fps,
        size=size,
        camera=args.camera,
        deviation=args.deviation,
        split=args.compare == TemplateLayout.SPLIT,
        progress=None if args.quiet else progress,
    )
    if interactive:
        _say(args, "")
    print(f"{out}: {count} frames, {size[0]}x{size[1]}, {args.fps:g} fps, {args.speed:g}× speed")
    return 0


def _say(args, text: str, end: str = "\n") -> None:
    if not args.quiet:
        print(text, file=sys.stderr, end=end, flush=True)

"""`mocap-studio split TAKE.bvh [--count N] [--template T.bvh | --like GROUP] [--out FOLDER] [--force]`:
cut a continuous take into its repetitions (docs/user-guide.md, Takes)."""

from __future__ import annotations

from pathlib import Path

from ..core.bvh import read_bvh
from ..core.dataset import load_group
from ..core.errors import printable
from ..core.takes.cuts import TakeError
from ..core.takes.cutter import TakeTemplate, cut_take, group_template
from ..core.takes.split import CUTS_NAME, default_folder, write_split


def add_arguments(parser):
    parser.add_argument("take", help="the continuous take to cut (BVH)")
    parser.add_argument("--count", type=int, metavar="N", help="the number of repetitions, when known")
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--template", metavar="T.bvh", help="find the occurrences of this recording's technique")
    which.add_argument("--like", metavar="GROUP", help="find the occurrences of this group's technique (its medoid)")
    parser.add_argument(
        "--out", metavar="FOLDER", help="where to write the repetitions (default: beside the take, named after it)"
    )
    parser.add_argument("--force", action="store_true", help="replace the cuts a previous split wrote into FOLDER")


def _template(args) -> tuple[TakeTemplate | None, dict | None]:
    if args.template:
        path = Path(args.template)
        return TakeTemplate(read_bvh(path), printable(path.name)), {"file": printable(path), "kind": "recording"}
    if args.like:
        group = load_group(Path(args.like))
        if not group.recordings:
            reason = f": {group.errors[0].describe()}" if group.errors else ""
            raise TakeError(f"the group holds no readable recording{reason}", args.like)
        template = group_template(group.recordings, printable(Path(args.like).name))
        return template, {
            "file": printable(template.recording.source),
            "kind": "group medoid",
            "group": printable(args.like),
        }
    return None, None


def run(args) -> int:
    path = Path(args.take)
    take = read_bvh(path)
    template, described = _template(args)
    cuts = cut_take(take, count=args.count, template=template)
    folder = Path(args.out) if args.out else default_folder(path)
    files = write_split(path, cuts, folder, force=args.force, template=described)
    how = {"repetitions": "found", "count": "asked for", "template": f"of {template.name if template else ''}"}[
        cuts.method
    ]
    print(f"{printable(path)}: {len(files)} repetitions ({how}), typical {cuts.period:.2f} s")
    for file, r in zip(files, cuts.repetitions):
        distance = f"  distance {r.distance:.2f}" if cuts.method == "template" else ""
        span = f"{r.first * take.frame_time:.2f}–{r.last * take.frame_time:.2f} s"
        print(f"  {file.name:<28} frames {r.first:>6}–{r.last:<6} {span:>17}  confidence {r.confidence:.2f}{distance}")
    print(f"cuts: {printable(folder / CUTS_NAME)}")
    return 0

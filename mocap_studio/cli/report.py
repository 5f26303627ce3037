"""`mocap-studio report DATASET --out FILE.html|FILE.pdf`: the printable review report.

It opens the dataset as the window does (its session: review status, notes, flags, edits; its
cached results), averages the groups that have no result for the session's parameters (unless
``--no-average``), and writes one self-contained file: HTML, or PDF printed by Qt.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..core.atomic import atomic_write_text
from ..core.errors import MocapInputError

FORMATS = (".html", ".htm", ".pdf")


def add_arguments(parser) -> None:
    parser.add_argument("dataset", help="the dataset folder (its review session is read from beside it)")
    parser.add_argument("--out", required=True, metavar="FILE.html|FILE.pdf", help="the report to write")
    parser.add_argument("--no-average", action="store_true", help="report only the groups averaged before (cached)")
    parser.add_argument("--no-stills", action="store_true", help="leave out the 3D stills (no OpenGL needed)")


def run(args) -> int:
    from ..review.workspace import Workspace

    out = Path(args.out)
    if out.suffix.lower() not in FORMATS:
        raise MocapInputError(f"the report is .html or .pdf, not {out.suffix or '(none)'!r}", out)
    workspace = Workspace()
    workspace.autosave = False  # a report changes nothing of the review
    workspace.open_dataset(args.dataset)
    if workspace.dataset is None or not workspace.dataset.groups:
        raise MocapInputError("no technique group (no folder holding .bvh files)", args.dataset)
    if not args.no_average:
        for group in workspace.groups_to_average():
            print(f"averaging {group}", file=sys.stderr, flush=True)
            try:
                workspace.average_now(group)
            except MocapInputError as exc:
                print(f"mocap-studio report: {exc.describe()}", file=sys.stderr)
    from ..render.report_still import review_report_text

    text = review_report_text(
        workspace, stills=not args.no_stills, on_problem=lambda m: print(f"mocap-studio report: {m}", file=sys.stderr)
    )
    if out.suffix.lower() == ".pdf":
        from ..gui.report_pdf import html_to_pdf  # Qt prints it; only this loads Qt

        html_to_pdf(text, out)
    else:
        atomic_write_text(out, text)
    print(f"wrote {out}")
    return 0

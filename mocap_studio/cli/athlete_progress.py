"""`mocap-studio progress SESSION_A SESSION_B [...] --out FILE.html`: one athlete's progress across
sessions (``coaching.progress``), as a printable HTML report (``render.progress_report``).

The module is not ``progress.py``: that is the command line's progress bar."""

from __future__ import annotations

import sys
from pathlib import Path

from ..core.atomic import atomic_write_text
from ..core.errors import MocapInputError
from ..core.methods import method_keys

FORMATS = (".html", ".htm")


def add_arguments(parser) -> None:
    parser.add_argument(
        "sessions",
        nargs="+",
        metavar="SESSION",
        help="session folders in time order, each holding the same technique folders",
    )
    parser.add_argument("--out", required=True, metavar="FILE.html", help="the report to write")
    parser.add_argument(
        "--template",
        default="na-rot",
        choices=method_keys(),
        help="the method of every session's templates (default: na-rot)",
    )
    parser.add_argument("--no-stills", action="store_true", help="leave out the 3D stills (no OpenGL needed)")


def run(args) -> int:
    from ..coaching.progress import aligned_templates, session_progress
    from ..render.progress_report import progress_report_html

    out = Path(args.out)
    if out.suffix.lower() not in FORMATS:
        raise MocapInputError(f"the progress report is .html, not {out.suffix or '(none)'!r}", out)

    def say(done, total, what):
        if what:
            print(f"averaging {what} ({done + 1} of {total})", file=sys.stderr, flush=True)

    progress = session_progress(args.sessions, template=args.template, progress=say)
    stills = {} if args.no_stills else _stills(progress, aligned_templates)
    atomic_write_text(out, progress_report_html(progress, stills))
    missing = sum(bool(t.missing) for t in progress.techniques)
    print(
        f"wrote {out}: {len(progress.techniques)} techniques in {len(progress.sessions)} sessions"
        + (f", {missing} of them missing from some session" if missing else "")
    )
    return 0


def _stills(progress, aligned_templates) -> dict[str, bytes]:
    from ..render.progress_still import moment_frames, sessions_still_png

    stills = {}
    for technique in progress.techniques:
        templates = aligned_templates(technique)
        if not templates:
            continue
        try:
            stills[technique.technique] = sessions_still_png(templates, moment_frames(templates[0][1].frames))
        except Exception as exc:  # noqa: BLE001 - a machine without OpenGL still gets its report
            print(
                f"mocap-studio progress: the 3D stills could not be rendered ({type(exc).__name__}: {exc}); "
                "the report has none",
                file=sys.stderr,
            )
            return {}
    return stills

"""``--ignore-session`` and the review session a job follows (``review/reviewed_session.py``)."""

from __future__ import annotations

import sys
from pathlib import Path

from ..review.reviewed_session import ReviewedSession, find_session


def add_session_option(parser) -> None:
    parser.add_argument(
        "--ignore-session",
        action="store_true",
        help="average the recordings as they are: without the review session's parameters, edits and "
        "exclusions (by default the session of the folder or one above it is followed, as the window shows it)",
    )


def session_to_follow(args, path: str | Path, quiet: bool = False) -> ReviewedSession | None:
    """The session covering ``path`` unless --ignore-session; its one line on stderr when followed."""
    if args.ignore_session:
        return None
    reviewed = find_session(path)
    if reviewed is not None and not quiet:
        print(f"following {reviewed.describe()}", file=sys.stderr, flush=True)
    return reviewed

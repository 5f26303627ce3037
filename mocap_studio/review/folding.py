"""Long free text shown folded. A note is the expert's and is kept whole, whatever its length; but
a text field lays a long unbroken line out in time that grows with its square (a 1 MB one-line
note, pasted by accident, would freeze the window for minutes), so a note over
``NOTE_FOLD_CHARACTERS`` is shown by its start only, and says so."""

from __future__ import annotations

NOTE_FOLD_CHARACTERS = 10_000  # longer notes are shown folded (and read-only) in the review pane
SHOWN_WHEN_FOLDED = 2_000  # the start of a folded note that is shown
TOOLTIP_CHARACTERS = 500  # a note in a tooltip


def is_folded(text: str) -> bool:
    return len(text) > NOTE_FOLD_CHARACTERS


def shown_start(text: str, limit: int) -> str:
    """The text, or its first ``limit`` characters and an ellipsis."""
    return text if len(text) <= limit else text[:limit] + "…"


def fold_explanation(text: str) -> str:
    return (
        f"This note has {len(text):,} characters, more than the {NOTE_FOLD_CHARACTERS:,} this pane shows: "
        f"its first {SHOWN_WHEN_FOLDED:,} are shown, read-only, and the session keeps the whole note."
    )

"""The progress report of one athlete across sessions: one self-contained, printable HTML file
(stills embedded as ``data:`` URIs) from ``coaching.progress.Progress``.

First a summary table, technique × session: each session's repetitions and their consistency,
and from the second session on how far the template moved since the session before and whether
the repetitions got more consistent; a technique a session lacks is said there. Then per
technique: its templates side by side (``progress_still``), and per change the joints from the
one that moved most, with where in the technique it moved most.
"""

from __future__ import annotations

import base64
import datetime
import html

from ..coaching.progress import Progress, SessionTechnique, TechniqueProgress, TemplateChange
from ..core.methods import short_label
from .palette import DARK_TEXT, HINT_TEXT, REPORT_LINES, REPORT_SHADE

STYLE = f"""
body {{ font-family: 'DejaVu Sans', Arial, sans-serif; font-size: 10pt; color: {DARK_TEXT}; margin: 24px; }}
h1 {{ font-size: 17pt; margin-bottom: 2px; }} h2 {{ font-size: 13pt; margin-top: 28px; border-bottom: 1px solid {REPORT_LINES}; }}
table {{ border-collapse: collapse; margin: 6px 0; }} td, th {{ border: 1px solid {REPORT_LINES}; padding: 3px 6px; vertical-align: top; }}
th {{ background: {REPORT_SHADE}; text-align: left; }} .hint {{ color: {HINT_TEXT}; }}
img {{ max-width: 100%; }} .technique {{ page-break-inside: avoid; }}
"""
JOINT_ROWS = 8  # the joints that moved most, per change; the JSON has them all


def _e(text) -> str:
    return html.escape(str(text))


def _image(png: bytes, alt: str) -> str:
    return f"<img alt='{_e(alt)}' src='data:image/png;base64,{base64.b64encode(png).decode('ascii')}'>"


def _change_into(technique: TechniqueProgress, session: str) -> TemplateChange | None:
    return next((c for c in technique.changes if c.later == session), None)


def summary_cell(entry: SessionTechnique | None, change: TemplateChange | None) -> str:
    if entry is None:
        return "<td class='hint'>not recorded</td>"
    if not entry.averaged:
        return f"<td class='hint'>not averaged: {_e(entry.error)}</td>"
    consistency = entry.consistency
    text = f"{entry.recordings} rep., {consistency.mean:.2f} ± {consistency.sd:.2f}"
    if change is not None and change.error is None:
        text += f"<br>moved {change.degrees:.1f}° since {_e(change.earlier)}; {_e(change.verdict)}"
    elif change is not None:
        text += f"<br><span class='hint'>not compared with {_e(change.earlier)}: {_e(change.error)}</span>"
    return f"<td>{text}</td>"


def summary_table(progress: Progress) -> str:
    head = "".join(f"<th>{_e(s)}</th>" for s in progress.sessions)
    rows = "".join(
        f"<tr><th>{_e(t.technique)}</th>"
        + "".join(summary_cell(e, _change_into(t, s)) for e, s in zip(t.entries, progress.sessions))
        + "</tr>"
        for t in progress.techniques
    )
    return f"<table><tr><th>Technique</th>{head}</tr>{rows}</table>"


def change_section(change: TemplateChange) -> str:
    title = f"<h3>{_e(change.earlier)} → {_e(change.later)}</h3>"
    if change.error is not None:
        return f"{title}<p class='hint'>Not compared: {_e(change.error)}.</p>"
    before, after = change.consistency
    joints = sorted(change.joints, key=lambda j: -j.degrees)[:JOINT_ROWS]
    rows = "".join(
        f"<tr><td>{_e(j.words)}</td><td>{_e(j.joint)}</td><td>{j.degrees:.1f}</td><td>{j.largest:.1f} at {j.at:.2f} s</td></tr>"
        for j in joints
    )
    return (
        f"{title}<p>The template moved {change.degrees:.1f}° on average over its joints (geodesic, along the "
        f"alignment of the two templates; {change.mpjpe:.2f} aligned MPJPE between them). The repetitions lie "
        f"{before:.2f} → {after:.2f} from their template: {_e(change.verdict)}.</p>"
        "<table><tr><th>Joint</th><th>In the file</th><th>Moved, mean (°)</th>"
        f"<th>Most (° at {_e(change.earlier)}'s time)</th></tr>{rows}</table>"
    )


def technique_section(progress: Progress, technique: TechniqueProgress, still: bytes | None) -> str:
    parts = [f"<div class='technique'><h2>{_e(technique.technique)}</h2>"]
    missing = [progress.sessions[i] for i in technique.missing]
    if missing:
        parts.append(f"<p class='hint'>Not recorded in {_e(', '.join(missing))}.</p>")
    failed = [e for e in technique.entries if e is not None and not e.averaged]
    parts += [f"<p class='hint'>{_e(e.session)}: not averaged: {_e(e.error)}</p>" for e in failed]
    if still is not None:
        parts.append(
            f"{_image(still, technique.technique)}<p class='hint'>The templates at a quarter, half and three "
            "quarters of the technique, each session at the moment the alignment pairs with the first's.</p>"
        )
    parts += [change_section(c) for c in technique.changes]
    if not technique.changes:
        parts.append("<p class='hint'>Averaged in fewer than two sessions: nothing to compare.</p>")
    parts.append("</div>")
    return "".join(parts)


def progress_report_html(progress: Progress, stills: dict[str, bytes] | None = None) -> str:
    stills = stills or {}
    when = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    folders = "".join(f"<li>{_e(s)}: {_e(f)}</li>" for s, f in zip(progress.sessions, progress.folders))
    return (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Progress — {_e(', '.join(progress.sessions))}"
        f"</title><style>{STYLE}</style></head><body><h1>Progress across sessions</h1>"
        f"<ul>{folders}</ul><p class='hint'>{when} · {len(progress.techniques)} techniques · templates "
        f"{_e(short_label(progress.template))} · consistency: the repetitions' aligned MPJPE to their own "
        "template, mean ± SD, in the files' units (cm on the suit); moved: the mean over joints of the geodesic "
        "angle between two sessions' templates along their alignment (docs/method.md §13)</p>"
        f"<h2>Summary</h2>{summary_table(progress)}"
        + "".join(technique_section(progress, t, stills.get(t.technique)) for t in progress.techniques)
        + "</body></html>"
    )

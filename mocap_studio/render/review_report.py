"""The printable review report of a dataset: one self-contained HTML file (images embedded as
``data:`` URIs), which Qt can also print to PDF (``gui/report_pdf.py``).

Per technique group: its review status and note, the recordings left out and why, every flagged
channel with its reasons and resolution, every edit with its metrics before → after, a still of
the templates beside their sources, and the feedback per repetition (ranking, moments,
consistency per joint: ``feedback_html``); for the dataset: Table 1 and the techniques × channels
heatmaps. The still and heatmap pictures are made by the caller (they need a renderer and
matplotlib) and handed in as PNG bytes, so this module stays plain text over the models.
"""

from __future__ import annotations

import base64
import datetime
import html
from dataclasses import dataclass, field

from ..coaching.feedback import feedback_report
from ..core.edits import excluded_recordings, resolution_of
from ..core.figures import HEATMAPS
from ..core.methods import label as method_label
from ..core.results import FlagChoice, GroupResult
from .feedback_html import feedback_section
from .palette import DARK_TEXT, HINT_TEXT, REPORT_LINES, REPORT_NOTE_BACKGROUND, REPORT_SHADE, REVIEW_STATUS_COLORS

STATUS_COLOURS = REVIEW_STATUS_COLORS
TABLE1_ROWS = (("max", "max"), ("min", "min"), ("mean ± SD", "mean"), ("median", "median"))
STYLE = f"""
body {{ font-family: 'DejaVu Sans', Arial, sans-serif; font-size: 10pt; color: {DARK_TEXT}; margin: 24px; }}
h1 {{ font-size: 17pt; margin-bottom: 2px; }} h2 {{ font-size: 13pt; margin-top: 28px; border-bottom: 1px solid {REPORT_LINES}; }}
table {{ border-collapse: collapse; margin: 6px 0; }} td, th {{ border: 1px solid {REPORT_LINES}; padding: 3px 6px; vertical-align: top; }}
th {{ background: {REPORT_SHADE}; text-align: left; }} .status {{ font-weight: bold; }} .hint {{ color: {HINT_TEXT}; }}
.note {{ white-space: pre-wrap; background: {REPORT_NOTE_BACKGROUND}; padding: 6px; border-left: 3px solid {REPORT_LINES}; }}
img {{ max-width: 100%; }} .group {{ page-break-inside: avoid; }}
"""
OTHER_STATUS = STATUS_COLOURS["to review"]


@dataclass
class GroupReview:
    """What the report says of one group (the workspace's state of it, gathered by ``from_workspace``)."""

    path: str
    state: str
    status: str
    note: str
    result: GroupResult | None
    edits: list = field(default_factory=list)  # the session's edits (kept even when not averaged)
    errors: list[str] = field(default_factory=list)
    still_png: bytes | None = None
    feedback: dict | None = None  # the feedback per repetition (``coaching.feedback.feedback_report``)


def gather(workspace, stills: dict[str, bytes] | None = None) -> list[GroupReview]:
    stills = stills or {}
    results = {g: workspace.result(g) for g in workspace.group_paths()}
    return [
        GroupReview(
            path=g,
            state=workspace.group_state_label(g),
            status=workspace.status(g),
            note=workspace.note(g),
            result=results[g],
            edits=list(workspace.history(g).edits),
            errors=[e.describe() for e in workspace.group(g).errors],
            still_png=stills.get(g),
            feedback=None if results[g] is None else feedback_report(results[g]),
        )
        for g in workspace.group_paths()
    ]


def _image(png: bytes, alt: str) -> str:
    # a block of its own, so that a printed heading can be kept on the page of its picture
    return (
        f"<div><img alt='{html.escape(alt)}' src='data:image/png;base64,{base64.b64encode(png).decode('ascii')}'></div>"
    )


def _e(text) -> str:
    return html.escape(str(text))


def flags_table(result: GroupResult) -> str:
    flagged = result.flagged_channels()
    if not flagged:
        return "<p class='hint'>No flagged channel.</p>"
    rows = []
    for channel in flagged:
        reasons = [f.reason for f in result.flags_of(channel)]
        if result.flag_choice(channel) is FlagChoice.FLAGGED:
            reasons.append("flagged by hand")
        resolved = resolution_of(result.edits, channel)
        resolution = ("resolved" + (f": {resolved.note}" if resolved.note else "")) if resolved else "open"
        rows.append(
            f"<tr><td>{_e(channel)}</td><td>{'<br>'.join(_e(r) for r in reasons)}</td><td>{_e(resolution)}</td></tr>"
        )
    return "<table><tr><th>Channel</th><th>Why</th><th>Resolution</th></tr>" + "".join(rows) + "</table>"


def edits_table(result: GroupResult) -> str:
    records = [r for r in result.applied if r.edit.kind != "resolve_flag"]
    if not records:
        return "<p class='hint'>No edit.</p>"
    rows = []
    for record in records:
        changes = [
            f"{m.upper()} {c}: RMSD {record.before[m][c].rmsd:.2f}° → {a.rmsd:.2f}°, DTWn {record.before[m][c].dtwn:.2f}° → {a.dtwn:.2f}°"
            for m, by_channel in record.after.items()
            for c, a in by_channel.items()
        ]
        who = "by the parameters (LCAC: flagged)" if record.automatic else "by the reviewer"
        rows.append(
            f"<tr><td>{_e(record.edit.describe())}</td><td>{'<br>'.join(map(_e, changes)) or '—'}</td><td>{who}</td></tr>"
        )
    return "<table><tr><th>Edit</th><th>Before → after</th><th>Made</th></tr>" + "".join(rows) + "</table>"


def group_section(group: GroupReview) -> str:
    colour = STATUS_COLOURS.get(group.status, OTHER_STATUS)
    parts = [
        f"<div class='group'><h2>{_e(group.path)}</h2>",
        f"<p><span class='status' style='color:{colour}'>{_e(group.status)}</span> · {_e(group.state)}</p>",
    ]
    if group.note:
        parts.append(f"<div class='note'>{_e(group.note)}</div>")
    excluded = excluded_recordings(group.edits)
    if excluded:
        items = "".join(f"<li>{_e(name)}: {_e(reason or 'no reason given')}</li>" for name, reason in excluded.items())
        parts.append(f"<p>Left out of the average:</p><ul>{items}</ul>")
    for error in group.errors:
        parts.append(f"<p class='hint'>Unreadable: {_e(error)}</p>")
    result = group.result
    if result is None:
        parts.append("<p class='hint'>Not averaged with the current parameters: no flags, metrics or still.</p></div>")
        return "".join(parts)
    parts.append(
        f"<p>{len(result.recording_names)} recordings, {result.frames} frames, {len(result.channels)} channels; "
        f"templates {', '.join(method_label(m) for m in result.methods)}.</p>"
    )
    parts += ["<h3>Flagged channels</h3>", flags_table(result), "<h3>Edits</h3>", edits_table(result)]
    if group.still_png:
        parts.append(f"<h3>Templates beside their sources</h3>{_image(group.still_png, group.path)}")
    parts.append("</div>")
    if group.feedback:  # beside the group's block, which is kept on one page: this part may run onto the next
        parts.append(f"<div class='feedback'>{feedback_section(group.feedback)}</div>")
    return "".join(parts)


def table1_section(table1: dict) -> str:
    keys = [k for k in table1 if table1[k]]
    if not keys:
        return "<p class='hint'>No averaged group: no Table 1.</p>"
    head = "".join(f"<th>{_e(k.replace('_', ' ').upper())}</th>" for k in keys)
    rows = []
    for label, stat in TABLE1_ROWS:
        cells = []
        for k in keys:
            values = table1[k]
            text = f"{values['mean']:.2f} ± {values['sd']:.2f}" if stat == "mean" else f"{values[stat]:.2f}"
            cells.append(f"<td>{text}</td>")
        rows.append(f"<tr><th>{label}</th>{''.join(cells)}</tr>")
    return f"<table><tr><th></th>{head}</tr>{''.join(rows)}</table>"


def review_report_html(
    root: str, parameters, groups: list[GroupReview], table1: dict, heatmaps: dict[str, list[bytes]]
) -> str:
    approved = sum(g.status == "approved" for g in groups)
    when = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    summary = "".join(
        f"<tr><td>{_e(g.path)}</td><td style='color:{STATUS_COLOURS.get(g.status, OTHER_STATUS)}'>{_e(g.status)}</td>"
        f"<td>{_e(g.state)}</td></tr>"
        for g in groups
    )
    pictures = "".join(
        f"<h3>{_e(HEATMAPS[k])}</h3>" + "".join(_image(png, HEATMAPS[k]) for png in pngs)
        for k, pngs in heatmaps.items()
        if pngs
    )
    methods = ", ".join(method_label(m) for m in parameters.methods)
    return (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Review report — {_e(root)}</title>"
        f"<style>{STYLE}</style></head><body>"
        f"<h1>Review report</h1><p>{_e(root)}<br><span class='hint'>{when} · {len(groups)} technique groups, "
        f"{approved} approved · methods {_e(methods)}, channel set {_e(parameters.channel_set)}, "
        f"LCAC {_e(parameters.lcac)}</span></p>"
        f"<table><tr><th>Group</th><th>Review</th><th>State</th></tr>{summary}</table>"
        f"<h2>Table 1 (degrees, every averaged group × channel)</h2>{table1_section(table1)}{pictures}"
        + "".join(group_section(g) for g in groups)
        + "</body></html>"
    )

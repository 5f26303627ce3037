"""The feedback of a group as a printable HTML section, from its JSON (``GroupFeedback.to_json``):
the ranking with every X-number's file, the sentences in rank order, and the consistency per joint."""

from __future__ import annotations

import html

from ..coaching.report_text import sentences
from ..core.methods import short_label


def _e(text) -> str:
    return html.escape(str(text))


def ranking_table(feedback: dict) -> str:
    by_label = {r["label"]: r for r in feedback["repetitions"]}
    rows = "".join(
        f"<tr><td>{r['rank']}</td><td>{_e(r['label'])}</td><td>{_e(r['recording'])}</td><td>{r['score']:.2f}</td>"
        f"<td>{len(by_label[r['label']]['moments'])}</td></tr>"
        for r in feedback["ranking"]
    )
    return f"<table><tr><th>Rank</th><th>Repetition</th><th>File</th><th>Score</th><th>Moments</th></tr>{rows}</table>"


def sentences_list(feedback: dict) -> str:
    return "<ul>" + "".join(f"<li>{_e(sentence)}</li>" for sentence in sentences(feedback)) + "</ul>"


def consistency_table(consistency: dict) -> str:
    rows = "".join(
        f"<tr><td>{_e(j['words'])}</td><td>{_e(j['joint'])}</td><td>{j['mean']:.2f}</td><td>{j['sd']:.2f}</td>"
        f"<td>{j['geodesic']:.1f}</td></tr>"
        for j in consistency["joints"]
    )
    return (
        f"<p>The repetitions lie {consistency['mean']:.2f} ± {consistency['sd']:.2f} from the template (mean ± SD of "
        "their scores).</p><table><tr><th>Joint</th><th>In the file</th><th>Position error, mean</th><th>SD</th>"
        f"<th>Geodesic, mean (°)</th></tr>{rows}</table>"
    )


def feedback_section(feedback: dict | None) -> str:
    """The group's feedback section (its heading included); a hint where there is none."""
    if not feedback:
        return ""
    if "error" in feedback:
        return f"<h3>Feedback per repetition</h3><p class='hint'>No feedback: {_e(feedback['error'])}</p>"
    template = short_label(feedback["template"])
    return (
        f"<h3>Feedback per repetition (against {_e(template)})</h3>"
        "<p class='hint'>Score: the repetition's aligned MPJPE to the template (docs/method.md §13), in the files' "
        f"units; rank 1 is the closest. Departures under {feedback['floor_degrees']:g}° are not said.</p>"
        f"{ranking_table(feedback)}{sentences_list(feedback)}"
        f"<h4>Consistency per joint</h4>{consistency_table(feedback['consistency'])}"
    )

"""The printable review report's feedback section per group: the ranking with X-number and file,
the sentences in rank order, the consistency per joint (the demo's punch, whose pulling elbow is
late in one repetition)."""

from __future__ import annotations

import html
import shutil

from mocap_studio.coaching.feedback import group_feedback
from mocap_studio.render.report_still import review_report_text
from mocap_studio.review.workspace import Workspace

GROUP = "punches/tsuki_right"


def test_the_review_report_says_each_groups_feedback(demo_dataset, tmp_path):
    root = tmp_path / "demo"
    shutil.copytree(demo_dataset / GROUP, root / GROUP)
    workspace = Workspace()
    workspace.autosave = False
    workspace.open_dataset(root)
    workspace.average_now(GROUP)
    text = review_report_text(workspace, stills=False)
    feedback = group_feedback(workspace.result(GROUP))
    assert "Feedback per repetition (against NA-rot)" in text
    section = text[text.index("Feedback per repetition (against NA-rot)") :]
    for repetition in feedback.ranking:  # the ranking table, best first, X-number beside its file
        row = f"<tr><td>{repetition.rank}</td><td>{repetition.label}</td><td>{html.escape(repetition.name)}</td>"
        assert row in section
    positions = [section.index(html.escape(m.sentence)) for r in feedback.ranking for m in r.moments]
    assert positions == sorted(positions)  # the sentences in rank order
    quiet = ", ".join(r.label for r in feedback.ranking if not r.moments)  # the others on one line
    assert f"<li>{quiet}: within 10° of the template throughout</li>" in section
    assert any("left elbow moves" in s for r in feedback.repetitions for s in r.sentences)
    for joint in feedback.consistency.joints:
        assert f"<td>{html.escape(joint.words)}</td><td>{joint.joint}</td><td>{joint.mean:.2f}</td>" in section

"""The feedback per repetition in `average`'s JSON report and in `evaluate`: on by default against
NA-rot, any computed template on request, a template not computed refused before averaging."""

from __future__ import annotations

import json

from support.cli_support import cli


def test_the_report_holds_every_groups_feedback_and_evaluate_prints_it(dataset, tmp_path):
    report = tmp_path / "r.json"
    proc = cli("average", dataset, "--out", tmp_path / "o", "--report", report, "--jobs", "1")
    assert proc.returncode == 0, proc.stderr
    groups = json.loads(report.read_text())["groups"]
    for group in groups:
        feedback = group["feedback"]
        assert feedback["template"] == "na-rot"  # computed beside NA for the 3D flag, the default
        assert sorted(r["rank"] for r in feedback["ranking"]) == list(range(1, len(group["recordings"]) + 1))
        assert [r["recording"] for r in feedback["repetitions"]] == group["recordings"]
        assert all(r["sentences"] for r in feedback["repetitions"])
        assert len(feedback["consistency"]["joints"]) == len(group["joints"])
    proc = cli("evaluate", report)
    assert proc.returncode == 0, proc.stderr
    for group in groups:
        assert f"{group['path']}: feedback against the NA-rot template" in proc.stdout
        best = group["feedback"]["ranking"][0]
        assert f"  {1:>3}  {best['label']:<4} {best['recording']}" in proc.stdout
    assert "consistency: the repetitions lie" in proc.stdout


def test_feedback_against_another_template_none_or_one_not_computed(dataset, tmp_path):
    report = tmp_path / "la.json"
    proc = cli("average", dataset, "--out", tmp_path / "a", "--report", report, "--feedback", "la", "--jobs", "1")
    assert proc.returncode == 0, proc.stderr
    assert {g["feedback"]["template"] for g in json.loads(report.read_text())["groups"]} == {"la"}
    proc = cli("average", dataset, "--out", tmp_path / "b", "--report", report, "--feedback", "none", "--jobs", "1")
    assert proc.returncode == 0 and not any("feedback" in g for g in json.loads(report.read_text())["groups"])
    assert "no feedback in this report" in cli("evaluate", report).stdout
    assert "Feedback per repetition" not in cli("evaluate", report, "--feedback", "none").stdout
    proc = cli(
        "average",
        dataset,
        "--out",
        tmp_path / "c",
        "--methods",
        "la",
        "--geodesic-threshold",
        "none",
        "--feedback",
        "na-rot",
    )
    assert proc.returncode == 2 and not (tmp_path / "c").exists()
    assert proc.stderr.strip().splitlines() == [
        "mocap-studio: error: --feedback na-rot: the NA-rot template is not computed (computed: LA); "
        "add it to --methods"
    ]

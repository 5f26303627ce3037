"""Every job shows the reviewed result: `average`, `evaluate` and `video` follow the dataset's review
session (its parameters, edits and exclusions) found at or above the folder they are given, and
`--ignore-session` averages the recordings as they are."""

from __future__ import annotations

import json

import pytest

from mocap_studio.cli import video as video_command
from mocap_studio.cli.main import main
from mocap_studio.core.bvh import write_bvh
from mocap_studio.core.edits import ExcludeRecordingEdit
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.review.reviewed_session import find_session
from mocap_studio.review.session import Session
from mocap_studio.review.session_places import config_session_path, dataset_session_path
from support.synthetic import synthetic_group

GROUP = "kicks/clean"
LEFT_OUT = "kicks/clean/sample1.bvh"


@pytest.fixture()
def reviewed_dataset(tmp_path):
    root = tmp_path / "data"
    for name in (GROUP, "kicks/other"):
        for i, recording in enumerate(synthetic_group(4, seed=len(name))):
            write_bvh(recording, root / name / f"sample{i}.bvh")
    session = Session(dataset=str(root), parameters=AveragingParameters(methods=("la",)), saves=3)
    session.review(GROUP).history.push(ExcludeRecordingEdit(LEFT_OUT, "a false start"))
    session.save(dataset_session_path(root))
    return root


def test_the_session_of_a_group_is_the_nearest_one_above_it_and_the_newer_copy_wins(reviewed_dataset):
    found = find_session(reviewed_dataset / GROUP)
    assert found is not None and found.dataset == reviewed_dataset.resolve()
    assert found.group_key(reviewed_dataset / GROUP) == GROUP
    assert [e.recording for e in found.edits(reviewed_dataset / GROUP)] == [LEFT_OUT]
    # named as a job started at the group's parent names its files
    assert [e.recording for e in found.edits(reviewed_dataset / GROUP, root=reviewed_dataset / "kicks")] == [
        "clean/sample1.bvh"
    ]
    assert found.edits(reviewed_dataset / "kicks/other") == []
    newer = Session(dataset=str(reviewed_dataset), saves=4)
    newer.save(config_session_path(reviewed_dataset.resolve()))
    assert find_session(reviewed_dataset).session.saves == 4
    assert find_session(reviewed_dataset.parent) is None


def report_of(tmp_path, *arguments):
    report = tmp_path / "report.json"
    assert main(["average", *map(str, arguments), "--out", str(tmp_path / "out"), "--report", str(report)]) == 0
    return {g["path"]: g for g in json.loads(report.read_text())["groups"]}


def test_average_follows_the_session_unless_told_to_ignore_it(reviewed_dataset, tmp_path, capsys):
    reviewed = report_of(tmp_path, reviewed_dataset / "kicks", "--jobs", "1")
    assert "following the review session of" in capsys.readouterr().err
    assert reviewed["clean"]["recordings"] == ["clean/sample0.bvh", "clean/sample2.bvh", "clean/sample3.bvh"]
    assert reviewed["clean"]["templates"] == ["la"]  # the session's parameters
    assert len(reviewed["other"]["recordings"]) == 4
    record = json.loads((tmp_path / "out" / "clean" / "group_record.json").read_text())
    assert record["settings"]["edits"][0]["recording"] == "clean/sample1.bvh"

    given = report_of(tmp_path, reviewed_dataset / "kicks", "--jobs", "1", "--methods", "na")
    assert given["clean"]["templates"] == ["na"] and len(given["clean"]["recordings"]) == 3
    capsys.readouterr()

    plain = report_of(tmp_path, reviewed_dataset / "kicks", "--jobs", "1", "--ignore-session")
    assert "following" not in capsys.readouterr().err
    assert len(plain["clean"]["recordings"]) == 4 and plain["clean"]["templates"] == ["la", "na"]


def test_average_resumes_a_group_only_while_its_edits_hold(reviewed_dataset, tmp_path, capsys):
    arguments = ["average", str(reviewed_dataset), "--out", str(tmp_path / "out"), "--jobs", "1", "--resume"]
    assert main(arguments) == 0
    capsys.readouterr()
    assert main(arguments) == 0
    assert f"{GROUP}: unchanged since its record, kept" in capsys.readouterr().out
    assert main([*arguments, "--ignore-session"]) == 0
    assert f"{GROUP}: unchanged" not in capsys.readouterr().out


def test_video_shows_the_reviewed_group(reviewed_dataset, tmp_path, monkeypatch, capsys):
    shown = []

    def render_video(scene, out, **_):
        shown.append(scene)
        return 1

    monkeypatch.setattr("mocap_studio.render.video.render_video", render_video)
    out = tmp_path / "clip.mp4"
    assert video_command.run(video_command_args(reviewed_dataset / GROUP, out)) == 0
    assert "following the review session" in capsys.readouterr().err
    assert main(["video", str(reviewed_dataset / GROUP), "--out", str(out), "--ignore-session", "--quiet"]) == 0
    reviewed, plain = shown
    assert len(reviewed.sources) == 3 and len(plain.sources) == 4


def video_command_args(group, out):
    from mocap_studio.cli.main import build_subcommand_parser

    parser, _ = build_subcommand_parser("video")
    return parser.parse_args([str(group), "--out", str(out)])

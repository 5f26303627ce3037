"""`mocap-studio average` and its outputs: an unwritable --out or --report or a full
disk is one line naming the path, exit 2, and what was finished is kept and listed; the scan's
warnings (a duplicate recording) are printed and reported; templates written inside a dataset
are never averaged again."""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from mocap_studio.archive import record as archive_record
from mocap_studio.archive.report_parts import ReportParts
from mocap_studio.cli.main import main
from mocap_studio.core.bvh import read_bvh
from support.mount_support import fill, tmpfs
from support.review_datasets import write_small_dataset

REPO = Path(__file__).resolve().parents[2]
GROUPS = ["session1/kick_left", "session1/kick_right", "session2/punch"]


def average(dataset, out, *more):
    return main(["average", str(dataset), "--methods", "la", "--out", str(out), "--quiet", *more])


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.fixture
def dataset(tmp_path):
    return write_small_dataset(tmp_path / "ds")


def test_an_out_folder_that_cannot_be_made_is_one_line_before_any_averaging(tmp_path, dataset, capsys):
    (tmp_path / "a file").write_text("not a folder")
    assert average(dataset, tmp_path / "a file" / "templates") == 2
    line = one_error_line(capsys)
    assert line.startswith("mocap-studio: error: ") and str(tmp_path / "a file") in line and "cannot write" in line


def sys_refuses_folders() -> bool:
    try:
        os.mkdir("/sys/mocap-studio-probe")
    except OSError:
        return True
    os.rmdir("/sys/mocap-studio-probe")
    return False


@pytest.mark.skipif(not sys_refuses_folders(), reason="/sys takes new folders here")
def test_an_out_folder_on_a_file_system_that_refuses_writes(tmp_path, dataset, capsys):
    assert average(dataset, "/sys/mocap-studio-templates") == 2
    assert "/sys/mocap-studio-templates" in one_error_line(capsys)


def test_an_unwritable_report_is_one_line_before_any_averaging(tmp_path, dataset, capsys):
    (tmp_path / "a file").write_text("not a folder")
    assert average(dataset, tmp_path / "out", "--report", str(tmp_path / "a file" / "r.json")) == 2
    assert str(tmp_path / "a file") in one_error_line(capsys)
    assert not (tmp_path / "out" / GROUPS[0]).exists()
    assert average(dataset, tmp_path / "out", "--report", str(tmp_path)) == 2
    assert "is a folder" in one_error_line(capsys)


def test_a_disk_full_after_the_first_group_keeps_it_and_lists_it(tmp_path, dataset, capsys, monkeypatch):
    real, writes = archive_record.atomic_write_bytes, []

    def write_template(path, data):  # the archive runner writes a group's files from their bytes
        if GROUPS[1] in str(path):
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        writes.append(path)
        return real(path, data)

    monkeypatch.setattr(archive_record, "atomic_write_bytes", write_template)
    out = tmp_path / "out"
    assert average(dataset, out, "--jobs", "1") == 2  # groups in order: the first is written before the full disk
    line = one_error_line(capsys)
    assert str(out / GROUPS[1] / "template_la.bvh") in line and "No space left on device" in line
    assert f"the templates of {GROUPS[0]} were written and are kept" in line
    assert writes == [out / GROUPS[0] / "template_la.bvh"] and read_bvh(writes[0]).frames > 0


def test_a_report_that_fails_at_the_end_keeps_and_lists_the_templates(tmp_path, dataset, capsys, monkeypatch):
    def full(parts, path, frame):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(ReportParts, "write_report", full)
    assert average(dataset, tmp_path / "out", "--report", str(tmp_path / "r.json")) == 2
    line = one_error_line(capsys)
    assert str(tmp_path / "r.json") in line and all(g in line for g in GROUPS)
    assert all((tmp_path / "out" / g / "template_la.bvh").is_file() for g in GROUPS)


def test_a_real_full_disk(tmp_path, dataset, capsys):
    out = tmp_path / "small disk"
    with tmpfs(out, size_kb=64):
        fill(out, leave=40_000)  # room for the marker and a template or two, not for all
        assert average(dataset, out, "--csv") == 2
        line = one_error_line(capsys)
        assert str(out) in line and "No space left on device" in line
        for written in out.rglob("template_*"):  # what was written is complete
            if written.suffix == ".bvh":
                assert read_bvh(written).frames > 0
        assert not [p for p in out.rglob("*.part")]


def test_a_real_read_only_file_system(tmp_path, dataset, capsys):
    out = tmp_path / "read-only"
    with tmpfs(out) as read_only:
        read_only()
        assert average(dataset, out) == 2
        line = one_error_line(capsys)
        assert str(out) in line and "Read-only file system" in line


def test_a_duplicate_recording_is_printed_and_reported(tmp_path, dataset, capsys):
    group = dataset / "session2" / "punch"
    shutil.copy(group / "sample0.bvh", group / "sample9.bvh")
    code = main(
        [
            "average",
            str(dataset),
            "--methods",
            "la",
            "--out",
            str(tmp_path / "out"),
            "--report",
            str(tmp_path / "r.json"),
        ]
    )
    assert code == 0
    err = capsys.readouterr().err
    assert (
        "mocap-studio average: warning: session2/punch: session2/punch/sample9.bvh has the same motion data as "
        "session2/punch/sample0.bvh (duplicate recording)"
    ) in err
    report = json.loads((tmp_path / "r.json").read_text())
    punch = next(g for g in report["groups"] if g["path"] == "session2/punch")
    assert any("sample9.bvh" in w and "duplicate" in w for w in punch["warnings"])


def test_average_dot_twice_inside_a_dataset_never_averages_its_own_templates(tmp_path, dataset):
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}

    def run(*args):
        return subprocess.run(
            [sys.executable, "-m", "mocap_studio", *args], cwd=dataset, env=env, capture_output=True, text=True
        )

    for _ in range(2):
        done = run("average", ".", "--methods", "la", "--report", "r.json", "--quiet")
        assert done.returncode == 0, done.stderr
        assert [g["path"] for g in json.loads((dataset / "r.json").read_text())["groups"]] == GROUPS
    assert (dataset / "templates" / GROUPS[0] / "template_la.bvh").is_file()
    info = run("info", ".")
    assert "not scanned: templates: templates written by mocap-studio average" in info.stdout


def test_out_may_not_be_the_dataset_itself(tmp_path, dataset, capsys):
    assert average(dataset, dataset) == 2
    assert "the templates would land among the recordings" in one_error_line(capsys)
    assert not list(dataset.rglob("template_*"))

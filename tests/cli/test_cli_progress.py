"""`mocap-studio progress A B --out FILE.html`: the report written whole, its summary table
technique × session with a technique one session lacks said, the stills rendered off screen on a
machine without a display and nothing of VTK's printed."""

from __future__ import annotations

import ctypes.util
import os
import shutil
import subprocess
import sys

import pytest

GROUPS = ("punches/tsuki_right", "stances/kiba_dachi")


@pytest.fixture()
def sessions(demo_dataset, demo_seed1, tmp_path):
    shutil.copytree(demo_dataset / GROUPS[0], tmp_path / "week1" / GROUPS[0])
    shutil.copytree(demo_dataset / GROUPS[1], tmp_path / "week1" / GROUPS[1])
    shutil.copytree(demo_seed1 / GROUPS[0], tmp_path / "week2" / GROUPS[0])
    return tmp_path / "week1", tmp_path / "week2"


def progress(*args):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    command = [sys.executable, "-m", "mocap_studio", "progress", *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, env=env)


@pytest.mark.slow
@pytest.mark.skipif(ctypes.util.find_library("EGL") is None, reason="no EGL: off-screen stills need a display")
def test_the_report_with_its_stills_on_a_machine_without_a_display(sessions, tmp_path):
    out = tmp_path / "report" / "progress.html"
    out.parent.mkdir()
    proc = progress(*sessions, "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"wrote {out}: 2 techniques in 2 sessions, 1 of them missing from some session"
    assert all(line.startswith("averaging ") for line in proc.stderr.splitlines()), proc.stderr  # no VTK warning
    assert [p.name for p in out.parent.iterdir()] == ["progress.html"]  # written whole, nothing left beside it
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and text.endswith("</body></html>")
    summary = text[text.index("<h2>Summary</h2>") : text.index("</table>")]
    assert "<th>week1</th><th>week2</th>" in summary
    for group in GROUPS:
        assert f"<tr><th>{group}</th>" in summary
    assert summary.count("not recorded") == 1 and "since week1" in summary
    assert text.count("data:image/png;base64,") == 2  # one still per technique


def test_a_report_that_is_not_html_or_one_session_is_refused(sessions, tmp_path):
    proc = progress(*sessions, "--out", tmp_path / "p.pdf", "--no-stills")
    assert proc.returncode == 2 and proc.stderr.strip().splitlines() == [
        f"mocap-studio: error: {tmp_path / 'p.pdf'}: the progress report is .html, not '.pdf'"
    ]
    proc = progress(sessions[0], "--out", tmp_path / "p.html", "--no-stills")
    assert proc.returncode == 2 and "give at least two session folders" in proc.stderr
    assert not (tmp_path / "p.html").exists()

"""`mocap-studio video` and the off-screen video export: frame count = duration × fps / speed."""

from __future__ import annotations

import stat

import imageio.v2 as imageio
import numpy as np
import pytest

from mocap_studio.cli.main import main
from mocap_studio.core.errors import MocapInputError
from mocap_studio.render.video import parse_size
from support.review_synthetic import synthetic_recordings, write_group

FRAMES, FRAME_TIME = 30, 0.01


@pytest.fixture(scope="module")
def group_dir(tmp_path_factory):
    return write_group(
        tmp_path_factory.mktemp("video") / "arm_swing", synthetic_recordings(4, FRAMES, frame_time=FRAME_TIME)
    )


def read_back(path):
    reader = imageio.get_reader(path)
    try:
        frames = [np.asarray(frame) for frame in reader]
    finally:
        reader.close()
    return frames


@pytest.mark.slow
@pytest.mark.parametrize(
    "suffix,speed,fps,size",
    [(".mp4", 0.25, 30, (320, 240)), (".gif", 1.0, 20, (200, 150))],
)
def test_video_has_the_expected_frame_count_and_size(group_dir, tmp_path, capsys, suffix, speed, fps, size):
    out = tmp_path / f"arm{suffix}"
    code = main(
        [
            "video",
            str(group_dir),
            "--out",
            str(out),
            "--speed",
            str(speed),
            "--fps",
            str(fps),
            "--size",
            f"{size[0]}x{size[1]}",
            "--quiet",
        ]
    )
    assert code == 0
    frames = read_back(out)
    assert len(frames) == round(FRAMES * FRAME_TIME * fps / speed)
    assert frames[0].shape[:2] == (size[1], size[0])
    # something is drawn: the image is not one flat colour, and the skeletons move between frames
    assert frames[0].std() > 5
    assert np.abs(frames[0].astype(float) - frames[-1].astype(float)).mean() > 0.2
    assert out.stat().st_mode & stat.S_IRGRP or out.stat().st_mode & stat.S_IRUSR
    assert [p.name for p in tmp_path.iterdir()] == [out.name]  # no temporary file left behind
    assert f"{len(frames)} frames" in capsys.readouterr().out


def test_split_view_video(group_dir, tmp_path):
    out = tmp_path / "split.gif"
    assert (
        main(
            [
                "video",
                str(group_dir),
                "--out",
                str(out),
                "--compare",
                "split",
                "--speed",
                "2",
                "--fps",
                "10",
                "--size",
                "240x120",
                "--quiet",
            ]
        )
        == 0
    )
    frames = read_back(out)
    assert len(frames) == max(1, round(FRAMES * FRAME_TIME * 10 / 2)) and frames[0].shape[:2] == (120, 240)


def test_one_template_only(group_dir, tmp_path):
    out = tmp_path / "la.gif"
    assert (
        main(
            [
                "video",
                str(group_dir),
                "--out",
                str(out),
                "--method",
                "la",
                "--speed",
                "2",
                "--fps",
                "10",
                "--size",
                "160x120",
                "--deviation",
                "overall",
                "--quiet",
            ]
        )
        == 0
    )
    assert len(read_back(out)) == max(1, round(FRAMES * FRAME_TIME * 10 / 2))


@pytest.mark.parametrize(
    "extra,message",
    [
        (["--out", "x.avi"], "use .mp4 or .gif"),
        (["--out", "x.mp4", "--size", "big"], "WIDTHxHEIGHT"),
        (["--out", "x.mp4", "--size", "321x240"], "even width and height"),
        (["--out", "x.gif", "--speed", "5"], "outside 0.05× … 2×"),
    ],
)
def test_bad_arguments_get_one_line_and_exit_2(group_dir, tmp_path, capsys, extra, message):
    extra = [str(tmp_path / e) if e.startswith("x.") else e for e in extra]
    assert main(["video", str(group_dir), *extra, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_missing_group_is_a_message(tmp_path, capsys):
    assert main(["video", str(tmp_path / "nowhere"), "--out", str(tmp_path / "a.mp4")]) == 2
    assert "not a folder" in capsys.readouterr().err


def test_parse_size():
    assert parse_size("800x600") == (800, 600)
    assert parse_size("1280×720") == (1280, 720)
    with pytest.raises(MocapInputError):
        parse_size("8x6")


def test_video_of_a_demo_group(demo_dataset, tmp_path):
    from mocap_studio.core.bvh import read_bvh
    from mocap_studio.core.dataset import find_group_directories

    group = find_group_directories(demo_dataset)[0]
    frames = max(read_bvh(p).frames for p in group.glob("*.bvh"))
    frame_time = read_bvh(next(group.glob("*.bvh"))).frame_time
    out = tmp_path / "demo.mp4"
    assert (
        main(["video", str(group), "--out", str(out), "--speed", "2", "--fps", "12", "--size", "320x240", "--quiet"])
        == 0
    )
    images = read_back(out)
    assert len(images) == max(1, round(frames * frame_time * 12 / 2))
    assert images[0].shape[:2] == (240, 320)


@pytest.mark.slow
def test_video_job_never_loads_qt(group_dir, tmp_path):
    import subprocess
    import sys

    code = (
        "import sys; from mocap_studio.cli.main import main;"
        f"code = main(['video', {str(group_dir)!r}, '--out', {str(tmp_path / 'a.gif')!r}, '--fps', '5', '--speed', '2',"
        " '--size', '64x48', '--quiet']);"
        "bad = [m for m in ('PySide6', 'pyqtgraph', 'pyvistaqt') if m in sys.modules];"
        "print(bad); sys.exit(code or (3 if bad else 0))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr[-1500:]
    assert (tmp_path / "a.gif").exists()

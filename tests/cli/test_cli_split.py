"""`mocap-studio split`: every repetition an exact slice of the take, the cuts file, the folder
rules (--out, --force), --template and --like, and every bad input one line with exit status 2."""

from __future__ import annotations

import hashlib
import json
import shutil

import numpy as np
import pytest

from mocap_studio.cli.main import main
from mocap_studio.core.bvh import format_bvh, read_bvh
from mocap_studio.core.dataset import scan_dataset
from mocap_studio.core.recording import Recording
from mocap_studio.core.takes.joining import join_with_blends

KICK_TAKE = "takes/kicks/mae_geri_right.take.bvh"


@pytest.fixture()
def kick_take(demo_dataset, tmp_path):
    take = tmp_path / "session" / "mae_geri_right.take.bvh"
    take.parent.mkdir()
    shutil.copy(demo_dataset / KICK_TAKE, take)
    return take


def split(capsys, *args):
    code = main(["split", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def frame_lines(path):
    lines = path.read_text().splitlines(keepends=True)
    first = next(i for i, line in enumerate(lines) if line.startswith("Frame Time")) + 1
    return lines[:first], lines[first:]


def test_every_repetition_is_an_exact_slice_of_the_take_and_the_cuts_file_says_so(kick_take, capsys):
    code, out, err = split(capsys, kick_take)
    assert code == 0 and err == "" and "10 repetitions (found)" in out
    folder = kick_take.parent / "mae_geri_right"
    document = json.loads((folder / "cuts.json").read_text())
    assert document["format"] == "mocap-studio cuts" and document["method"] == "repetitions"
    assert document["take"]["sha256"] == hashlib.sha256(kick_take.read_bytes()).hexdigest()
    assert document["take"]["size"] == kick_take.stat().st_size and document["take"]["frames"] == 1901
    assert document["parameters"]["search_rate"] == 25.0 and document["template"] is None
    header, rows = frame_lines(kick_take)
    take = read_bvh(kick_take)
    for entry in document["repetitions"]:
        written = folder / entry["file"]
        its_header, its_rows = frame_lines(written)
        first, last = entry["first_frame"], entry["last_frame"]
        assert its_rows == rows[first : last + 1]  # the take's own lines, byte for byte
        assert [h for h in its_header if not h.startswith("Frames")] == [
            h for h in header if not h.startswith("Frames")
        ]
        assert np.array_equal(read_bvh(written).motion, take.motion[first : last + 1])
        assert entry["frames"] == last - first + 1 and entry["start_s"] == pytest.approx(first * 0.01)
        assert entry["end_s"] == pytest.approx(last * 0.01) and 0 < entry["confidence"] <= 1 and "distance" not in entry
    assert [g.path for g in scan_dataset(kick_take.parent).groups] == ["mae_geri_right"]  # the cuts are a group


def test_windows_line_endings_are_kept(kick_take, tmp_path, capsys):
    crlf = tmp_path / "crlf.take.bvh"
    crlf.write_bytes(kick_take.read_bytes().replace(b"\n", b"\r\n"))
    assert split(capsys, crlf, "--count", "10")[0] == 0
    written = (tmp_path / "crlf" / "crlf_03.bvh").read_bytes()
    assert b"\n" not in written.replace(b"\r\n", b"") and written.startswith(b"HIERARCHY\r\n")
    rows = crlf.read_bytes().split(b"\r\n")
    assert all(line in rows for line in written.split(b"\r\n") if line and not line.startswith(b"Frames:"))


def test_a_folder_holding_cuts_is_replaced_only_with_force(kick_take, tmp_path, capsys):
    out = tmp_path / "cuts"
    assert split(capsys, kick_take, "--out", out)[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    code, stdout, err = split(capsys, kick_take, "--out", out, "--count", "8")
    assert code == 2 and stdout == "" and err.count("\n") == 1
    assert "already holds the cuts of mae_geri_right.take.bvh (10 repetitions" in err and "--force" in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert split(capsys, kick_take, "--out", out, "--count", "8", "--force")[0] == 0
    assert sorted(p.name for p in out.glob("*.bvh")) == [f"mae_geri_right_{k:02d}.bvh" for k in range(1, 9)]
    assert json.loads((out / "cuts.json").read_text())["method"] == "count"


def test_a_folder_of_other_recordings_is_never_written_into(kick_take, demo_dataset, capsys):
    group = demo_dataset / "kicks" / "mae_geri_right"
    code, _, err = split(capsys, kick_take, "--out", group, "--force")
    assert (
        code == 2
        and "holds recordings that are no cut of a take (sample0.bvh, sample1.bvh, sample2.bvh and 7 more)" in err
    )


def test_like_a_group_finds_its_technique_in_a_mixed_take_with_distances(demo_dataset, tmp_path, capsys):
    kick, punch = read_bvh(demo_dataset / KICK_TAKE), read_bvh(demo_dataset / "takes/punches/tsuki_right.take.bvh")
    mixed = tmp_path / "kata.take.bvh"
    mixed.write_text(format_bvh(join_with_blends([kick, punch]).recording))
    code, out, _ = split(capsys, mixed, "--like", demo_dataset / "kicks" / "mae_geri_right")
    assert code == 0 and "10 repetitions (of mae_geri_right (its medoid sample" in out
    document = json.loads((tmp_path / "kata" / "cuts.json").read_text())
    assert document["method"] == "template" and document["template"]["kind"] == "group medoid"
    assert all(r["last_frame"] <= kick.frames + 20 and r["distance"] > 0 for r in document["repetitions"])


# --- bad input: one line, exit 2, no traceback, nothing written -------------------------------


def _bvh(tmp_path, name, recording):
    path = tmp_path / name
    path.write_text(format_bvh(recording))
    return path


def bad_inputs(demo_dataset, tmp_path):
    sample = read_bvh(demo_dataset / "kicks" / "mae_geri_right" / "sample0.bvh")
    guard = np.tile(sample.motion[:1], (400, 1))
    other = demo_dataset / "kicks" / "mae_geri_right" / "sample1.bvh"
    renamed = other.read_text().replace("LeftLeg", "Knee_L")
    (tmp_path / "knee.bvh").write_text(renamed)
    return {
        "short": (
            [_bvh(tmp_path, "short.bvh", sample)],
            f"lasts {sample.duration:.2f} s ({sample.frames} frames): cutting needs at least 2 s",
        ),
        "one": (
            [_bvh(tmp_path, "one.bvh", join_with_blends([sample], lead_seconds=0.6).recording)],
            "holds one repetition only",
        ),
        "still": ([_bvh(tmp_path, "still.bvh", Recording(sample.skeleton, 0.01, guard))], "the body hardly moves"),
        "skeleton": (
            [demo_dataset / KICK_TAKE, "--template", tmp_path / "knee.bvh"],
            "has another skeleton than the take: joint 3 is 'Knee_L', expected 'LeftLeg'",
        ),
        "count": ([demo_dataset / KICK_TAKE, "--count", "500"], "--count 500 is more than the take holds"),
    }


@pytest.mark.parametrize("case", ["short", "one", "still", "skeleton", "count"])
def test_bad_input_is_one_line_and_exit_2(demo_dataset, tmp_path, capsys, case):
    args, message = bad_inputs(demo_dataset, tmp_path)[case]
    out = tmp_path / "out"
    code, stdout, err = split(capsys, *args, "--out", out)
    assert code == 2 and stdout == "" and err.startswith("mocap-studio: error: ") and err.count("\n") == 1
    assert message in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.real_data
def test_a_rebuilt_lab_take_gives_back_the_labs_own_files_where_the_cut_matches(tmp_path, capsys):
    from support import real_takes

    if not real_takes.available():
        pytest.skip(f"real recordings not found at {real_takes.SHORIN}")
    take = tmp_path / "mae_geri_right.take.bvh"
    take.write_text(real_takes.shorin_take_text("session1", "mae_geri_right"))
    assert split(capsys, take)[0] == 0
    lab = real_takes.group_files(real_takes.SHORIN / "session1" / "mae_geri_right")
    cuts = real_takes.join_with_blends([read_bvh(f) for f in lab]).cuts
    document = json.loads((tmp_path / "mae_geri_right" / "cuts.json").read_text())
    same = [
        (entry["file"], lab[cuts.index((entry["first_frame"], entry["last_frame"]))])
        for entry in document["repetitions"]
        if (entry["first_frame"], entry["last_frame"]) in cuts
    ]
    assert same  # the first repetition at least: the take starts where the lab's first file does
    for written, original in same:  # header, blank line and frame lines: the lab's file byte for byte
        assert (tmp_path / "mae_geri_right" / written).read_bytes() == original.read_bytes()

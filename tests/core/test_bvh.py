"""BVH reader and writer: structure, rotation orders, defaults, every malformed case, round trips."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mocap_studio.core.bvh import format_bvh, parse_bvh, read_bvh, write_bvh
from mocap_studio.core.errors import BvhError
from support.bvh_samples import MALFORMED, VALID, nested_chain


def test_valid_file_structure():
    rec = parse_bvh(VALID, "valid.bvh")
    assert rec.skeleton.joint_names == ["Hips", "Chest", "Leg"]
    assert rec.channel_names[:6] == ["Hips.Dx", "Hips.Dy", "Hips.Dz", "Hips.Rz", "Hips.Ry", "Hips.Rx"]
    assert rec.channel_names[6:9] == ["Chest.Rz", "Chest.Rx", "Chest.Ry"]
    assert rec.skeleton.joints[1].rotation_order == "ZXY"
    assert rec.skeleton.joints[2].parent == 0
    assert rec.skeleton.joints[2].end_sites == ((0.0, 0.0, -8.0),)
    assert rec.frames == 3 and rec.frame_time == pytest.approx(0.02)
    assert rec.motion[2, -1] == pytest.approx(-0.6)
    assert rec.warnings == []


def test_tabs_spaces_and_crlf_read_the_same():
    spaces = VALID.replace("\t", "    ")
    crlf = VALID.replace("\n", "\r\n")
    reference = parse_bvh(VALID)
    for text in (spaces, crlf):
        rec = parse_bvh(text)
        assert rec.skeleton == reference.skeleton
        np.testing.assert_array_equal(rec.motion, reference.motion)


@pytest.mark.parametrize("line", ["Frame Time: 0.0", "Frame Time: -0.5", None])
def test_bad_frame_time_defaults_to_100hz_with_warning(line):
    text = VALID.replace("Frame Time: 0.02", line) if line else VALID.replace("Frame Time: 0.02\n", "")
    rec = parse_bvh(text)
    assert rec.frame_time == 0.01
    assert len(rec.warnings) == 1 and "0.01" in rec.warnings[0]


def test_three_channel_root_and_six_channel_joint():
    text = VALID.replace(
        "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation",
        "CHANNELS 3 Zrotation Yrotation Xrotation",
    ).replace(
        "CHANNELS 3 Xrotation Yrotation Zrotation",
        "CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation",
    )
    rec = parse_bvh(text)
    assert rec.skeleton.joints[0].channels == ("Rz", "Ry", "Rx")
    assert rec.skeleton.joints[2].channels == ("Dx", "Dy", "Dz", "Rx", "Ry", "Rz")
    assert rec.motion.shape == (3, 12)


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_raises_one_error_type_naming_file_and_line(case, tmp_path):
    path = tmp_path / "bad.bvh"
    path.write_bytes(MALFORMED[case].encode("latin-1"))
    with pytest.raises(BvhError) as info:
        read_bvh(path)
    message = str(info.value)
    assert str(path) in message
    if case not in ("empty file", "blank lines only"):
        assert info.value.line is not None and info.value.line >= 1


def test_specific_messages():
    cases = {
        "unknown channel name": ("Wrotation", 9),
        "CHANNELS count mismatch": ("says 4 but lists 3", 9),
        "non-numeric value": ("'two'", 29),
        "wrong value count": ("11 values, expected 12", 29),
        "Frames disagrees": ("Frames: 4", 26),
        "NaN value": ("not finite", 29),
    }
    for case, (text, line) in cases.items():
        with pytest.raises(BvhError) as info:
            parse_bvh(MALFORMED[case], "x.bvh")
        assert text in info.value.message, (case, info.value.message)
        assert info.value.line == line, (case, info.value.line)


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_cli_info_exit_2_one_line_no_traceback(case, tmp_path):
    path = tmp_path / "bad.bvh"
    path.write_bytes(MALFORMED[case].encode("latin-1"))
    proc = subprocess.run([sys.executable, "-m", "mocap_studio", "info", str(path)], capture_output=True, text=True)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0]
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_utf8_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "bom.bvh"
    path.write_bytes(b"\xef\xbb\xbf" + VALID.encode())
    reference = parse_bvh(VALID)
    for rec in (read_bvh(path), parse_bvh("\ufeff" + VALID)):
        assert rec.skeleton == reference.skeleton
        np.testing.assert_array_equal(rec.motion, reference.motion)


def test_undecodable_bytes_after_a_byte_order_mark_name_their_line(tmp_path):
    path = tmp_path / "bom.bvh"
    path.write_bytes(b"\xef\xbb\xbf" + VALID.encode().replace(b"\tJOINT Leg", b"\xe9\tJOINT Leg"))
    with pytest.raises(BvhError) as info:
        read_bvh(path)
    assert info.value.line == 15


def test_a_byte_order_mark_elsewhere_is_still_an_error():
    with pytest.raises(BvhError) as info:
        parse_bvh(VALID.replace("ROOT Hips", "\ufeffROOT Hips"), "x.bvh")
    assert info.value.line == 2


def test_duplicate_joint_name_names_the_line_and_the_name():
    text = VALID.replace("JOINT Leg", "JOINT Chest")
    with pytest.raises(BvhError) as info:
        parse_bvh(text, "dup.bvh")
    assert info.value.line == 15 and info.value.file == "dup.bvh"
    assert "'Chest'" in info.value.message and "line 6" in info.value.message


def test_a_skeleton_nested_a_thousand_joints_deep_round_trips(tmp_path):
    rec = parse_bvh(nested_chain(1000), "deep.bvh")
    assert len(rec.skeleton.joints) == 1000 and rec.skeleton.joints[999].parent == 998
    write_bvh(rec, tmp_path / "deep.bvh")
    back = read_bvh(tmp_path / "deep.bvh")
    assert back.skeleton == rec.skeleton
    np.testing.assert_array_equal(back.motion, rec.motion)


@pytest.mark.parametrize(
    "old, new, line, name",
    [
        ("1.5 2 3 11", "1.5 2 3 1e100", 29, "Hips.Rz"),  # an angle
        ("1.5 2 3 11", "-1e7 2 3 11", 29, "Hips.Dx"),  # a translation
        ("2 2 3 12 22 32 1 2 3 4 5 -6e-1", "2 2 3 12 22 32 1 2 3 4 5 -1000000.5", 30, "Leg.Rz -1000000.5"),
    ],
)
def test_values_beyond_the_sane_range_are_an_error_naming_line_frame_and_channel(old, new, line, name):
    with pytest.raises(BvhError) as info:
        parse_bvh(VALID.replace(old, new), "big.bvh")
    assert info.value.line == line and info.value.file == "big.bvh"
    channel, *value = name.split()
    assert channel in info.value.message and f"frame {line - 28}" in info.value.message
    assert all(v in info.value.message for v in value)
    assert "1e+06" in info.value.message or "1e6" in info.value.message


def test_the_sane_range_is_inclusive_and_covers_offsets():
    rec = parse_bvh(VALID.replace("1.5 2 3 11", "1e6 2 3 -1e6"))
    assert rec.motion[1, 0] == 1e6 and rec.motion[1, 3] == -1e6
    with pytest.raises(BvhError) as info:
        parse_bvh(VALID.replace("OFFSET 3 0 -2", "OFFSET 3 0 -2e9"), "x.bvh")
    assert info.value.line == 17 and "OFFSET" in info.value.message


_valid_bytes = VALID.encode()


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(
            st.integers(0, len(_valid_bytes) - 1),
            st.sampled_from(["delete", "insert", "replace", "truncate"]),
            st.binary(min_size=1, max_size=4),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_mutated_files_raise_nothing_but_bvh_error(mutations):
    data = bytearray(_valid_bytes)
    for position, kind, payload in mutations:
        position %= max(len(data), 1)
        if kind == "delete":
            del data[position : position + len(payload)]
        elif kind == "insert":
            data[position:position] = payload
        elif kind == "replace":
            data[position : position + len(payload)] = payload
        else:
            del data[position:]
    try:
        text = bytes(data).decode("utf-8")
    except UnicodeDecodeError:
        text = None
    try:
        if text is None or "\x00" in text:
            from mocap_studio.core.textfile import decode_text

            text = decode_text(bytes(data), "mutated.bvh", BvhError, "BVH")
        parse_bvh(text, "mutated.bvh")
    except BvhError:
        pass


def test_write_read_round_trip(tmp_path):
    rec = parse_bvh(VALID)
    path = tmp_path / "out.bvh"
    write_bvh(rec, path)
    back = read_bvh(path)
    assert back.skeleton == rec.skeleton
    np.testing.assert_allclose(back.motion, rec.motion, atol=1e-6)
    assert back.frame_time == rec.frame_time
    assert not list(tmp_path.glob("*.part"))


def test_write_refuses_nan_and_leaves_no_file(tmp_path):
    rec = parse_bvh(VALID)
    rec.motion[1, 3] = np.nan
    with pytest.raises(ValueError):
        write_bvh(rec, tmp_path / "out.bvh")
    assert list(tmp_path.iterdir()) == []


def test_written_file_accepted_by_bvh_package(tmp_path):
    bvh = pytest.importorskip("bvh")
    rec = parse_bvh(VALID)
    text = format_bvh(rec)
    mocap = bvh.Bvh(text)
    assert mocap.nframes == 3
    assert mocap.frame_time == pytest.approx(0.02)
    assert mocap.get_joints_names() == ["Hips", "Chest", "Leg"]
    assert mocap.joint_channels("Chest") == ["Zrotation", "Xrotation", "Yrotation"]
    np.testing.assert_allclose(np.array(mocap.frames, dtype=float), rec.motion, atol=1e-6)


# Files per dataset under ../shared/data; a dataset that is not there is skipped, saying so.
REAL_DATASET_FILES = {"shorin_ryu": 240, "bandai_namco_1": 174}


@pytest.mark.real_data
@pytest.mark.parametrize("dataset", sorted(REAL_DATASET_FILES))
def test_round_trip_every_real_file(shared_data, tmp_path, dataset):
    root = shared_data / dataset
    if not root.is_dir():
        pytest.skip(f"{root} not found")
    files = sorted(root.rglob("*.bvh"))
    assert len(files) == REAL_DATASET_FILES[dataset]
    bvh = pytest.importorskip("bvh")
    for i, file in enumerate(files):
        rec = read_bvh(file)
        out = tmp_path / "rt.bvh"
        write_bvh(rec, out)
        back = read_bvh(out)
        assert back.skeleton == rec.skeleton, file
        np.testing.assert_allclose(back.motion, rec.motion, atol=1e-6, err_msg=str(file))
        if i % 40 == 0:  # another reader accepts what we write
            other = bvh.Bvh(out.read_text())
            assert other.nframes == rec.frames
            np.testing.assert_allclose(np.array(other.frames, dtype=float), rec.motion, atol=1e-6)


@pytest.mark.real_data
def test_real_file_facts(real_session1):
    rec = read_bvh(real_session1 / "mae_geri_left" / "sample0.bvh")
    assert rec.frames == 127 and rec.frame_time == 0.01 and rec.warnings
    assert len(rec.skeleton.joints) == 20 and rec.skeleton.channel_count == 63
    assert rec.skeleton.joints[-1].end_sites == ((0.0, 0.0, 14.157303),)


@pytest.mark.parametrize("frame_time", [1 / 120, 1e-5, 0.01, 1 / 30, 10.0])
def test_frame_time_round_trips_exactly(frame_time):
    rec = parse_bvh(VALID.replace("Frame Time: 0.02", f"Frame Time: {frame_time!r}"))
    assert rec.frame_time == frame_time
    assert parse_bvh(format_bvh(rec)).frame_time == frame_time


def test_a_skeleton_listed_breadth_first_round_trips(tmp_path):
    # Root, A, B, A1: A1 (child of A) comes after A's sibling B, so the file, written depth first
    # (Root, A, A1, B), must write the motion columns in that order too
    from mocap_studio.core.recording import Recording
    from mocap_studio.core.skeleton import Joint, Skeleton

    joints = (
        Joint("Root", -1, (0.0, 0.0, 0.0), ("Dx", "Dy", "Dz", "Rz", "Ry", "Rx")),
        Joint("A", 0, (1.0, 0.0, 0.0), ("Rz", "Ry", "Rx")),
        Joint("B", 0, (-1.0, 0.0, 0.0), ("Rz", "Ry", "Rx")),
        Joint("A1", 1, (1.0, 0.0, 0.0), ("Rz", "Ry", "Rx"), ((0.5, 0.0, 0.0),)),
    )
    motion = np.arange(2 * 15, dtype=float).reshape(2, 15)
    recording = Recording(Skeleton(joints), 0.01, motion)
    write_bvh(recording, tmp_path / "bf.bvh")
    back = read_bvh(tmp_path / "bf.bvh")
    assert back.skeleton.joint_names == ["Root", "A", "A1", "B"]
    for name in recording.channel_names:
        np.testing.assert_array_equal(back.channel(name), recording.channel(name), err_msg=name)

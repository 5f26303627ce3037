"""CSV motion files: Time and <Joint>.<channel> columns, round trip, clear errors."""

import numpy as np
import pytest

from mocap_studio.core.bvh import parse_bvh
from mocap_studio.core.csvio import format_csv, read_csv, write_csv
from mocap_studio.core.errors import CsvError
from support.bvh_samples import VALID


def test_round_trip(tmp_path):
    rec = parse_bvh(VALID)
    write_csv(rec, tmp_path / "a.csv")
    header = (tmp_path / "a.csv").read_text().splitlines()[0]
    assert header == "Time," + ",".join(rec.channel_names)
    back = read_csv(tmp_path / "a.csv", rec.skeleton)
    np.testing.assert_allclose(back.motion, rec.motion, atol=1e-6)
    assert back.frame_time == pytest.approx(rec.frame_time)


@pytest.mark.parametrize(
    "mutate, line, text",
    [
        (lambda t: t.replace("Time,", "Tame,", 1), 1, "Time"),
        (lambda t: t.replace("0.020000,", "0.020000,x", 1), 3, "not a number"),
        (lambda t: t.rsplit(",", 1)[0] + "\n", 4, "values, expected"),
        (lambda t: "", 1, "empty"),
    ],
)
def test_errors_name_file_and_line(tmp_path, mutate, line, text):
    rec = parse_bvh(VALID)
    path = tmp_path / "bad.csv"
    path.write_text(mutate(format_csv(rec)))
    with pytest.raises(CsvError) as info:
        read_csv(path, rec.skeleton)
    assert info.value.line == line and text in info.value.message and str(path) in str(info.value)


def test_atomic_write_gives_the_usual_file_mode_and_leaves_nothing_on_error(tmp_path):
    import os

    from mocap_studio.core.atomic import atomic_open, atomic_write_text

    mask = os.umask(0)
    os.umask(mask)
    atomic_write_text(tmp_path / "a.txt", "x")
    assert os.stat(tmp_path / "a.txt").st_mode & 0o777 == 0o666 & ~mask
    with pytest.raises(RuntimeError):
        with atomic_open(tmp_path / "a.txt") as fh:
            fh.write("half")
            raise RuntimeError
    assert (tmp_path / "a.txt").read_text() == "x" and sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]


def test_utf8_byte_order_mark_is_read(tmp_path):
    rec = parse_bvh(VALID)
    path = tmp_path / "bom.csv"
    path.write_bytes(b"\xef\xbb\xbf" + format_csv(rec).encode())
    np.testing.assert_allclose(read_csv(path, rec.skeleton).motion, rec.motion, atol=1e-6)


def test_values_beyond_the_sane_range_name_line_and_column(tmp_path):
    rec = parse_bvh(VALID)
    rec.motion[2, 7] = 1e100
    path = tmp_path / "big.csv"
    path.write_text(format_csv(rec, precision=1))
    with pytest.raises(CsvError) as info:
        read_csv(path, rec.skeleton)
    assert info.value.line == 4 and rec.channel_names[7] in info.value.message
    assert "1e+06" in info.value.message


def test_undecodable_bytes_name_the_line(tmp_path):
    rec = parse_bvh(VALID)
    path = tmp_path / "latin.csv"
    path.write_bytes(format_csv(rec).encode().replace(b"0.020000", b"0.02\xe9", 1))
    with pytest.raises(CsvError) as info:
        read_csv(path, rec.skeleton)
    assert info.value.line == 3 and "UTF-8" in info.value.message

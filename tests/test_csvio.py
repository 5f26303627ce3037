"""CSV motion files: Time and <Joint>.<channel> columns, round trip, clear errors."""

import numpy as np
import pytest

from mocap_studio.core.bvh import parse_bvh
from mocap_studio.core.csvio import format_csv, read_csv, write_csv
from mocap_studio.core.errors import CsvError

from bvh_samples import VALID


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

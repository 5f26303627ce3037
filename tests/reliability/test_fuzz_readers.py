"""Fuzz the BVH and CSV readers: any bytes, and mutated real files, either parse or raise
our one error type naming the file and the line; what parses is in range and round-trips."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mocap_studio.core.bvh import format_bvh, parse_bvh, read_bvh
from mocap_studio.core.csvio import format_csv, read_csv
from mocap_studio.core.errors import BvhError, CsvError, printable
from mocap_studio.core.recording import VALUE_LIMIT
from support.bvh_samples import VALID
from support.fuzz_support import apply_mutations, count, fuzz_counts, fuzz_examples, mutation_lists, real_bases  # noqa: F401

pytestmark = pytest.mark.usefixtures("fuzz_counts")
FUZZ = settings(
    max_examples=fuzz_examples(150),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
NO_LINE = ("empty file",)  # the only errors that cannot name a line


def _expect_clear_error(exc, path):
    assert exc.file == printable(path)
    assert exc.message in NO_LINE or (exc.line is not None and exc.line >= 1), exc.describe()
    assert "\n" not in exc.describe() and exc.message


def check_bvh_bytes(data: bytes, suite: str) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fuzzed.bvh"
        path.write_bytes(data)
        try:
            recording = read_bvh(path)
        except BvhError as exc:
            _expect_clear_error(exc, path)
            count(suite, "clear errors")
            return
    motion = recording.motion
    assert motion.shape == (recording.frames, recording.skeleton.channel_count)
    assert np.all(np.isfinite(motion)) and np.all(np.abs(motion) <= VALUE_LIMIT)
    assert recording.frame_time > 0
    back = parse_bvh(format_bvh(recording))  # whatever we accept, we write back readably
    assert back.skeleton == recording.skeleton and back.frame_time == recording.frame_time
    np.testing.assert_allclose(back.motion, motion, rtol=0, atol=5.1e-7)
    count(suite, "parsed")


@FUZZ
@given(st.binary(max_size=400))
def test_bvh_reader_on_arbitrary_bytes(data):
    count("bvh: arbitrary bytes", "cases")
    check_bvh_bytes(data, "bvh: arbitrary bytes")


@FUZZ
@given(st.integers(0, 3), mutation_lists())
def test_bvh_reader_on_mutated_real_files(which, mutations):
    bases = real_bases()
    count("bvh: mutated real files", "cases")
    check_bvh_bytes(apply_mutations(bases[which % len(bases)], mutations), "bvh: mutated real files")


@FUZZ
@given(mutation_lists())
def test_bvh_reader_on_mutated_small_file(mutations):
    count("bvh: mutated small file", "cases")
    check_bvh_bytes(apply_mutations(VALID.encode(), mutations), "bvh: mutated small file")


def check_csv_bytes(data: bytes, skeleton, suite: str) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "fuzzed.csv"
        path.write_bytes(data)
        try:
            recording = read_csv(path, skeleton)
        except CsvError as exc:
            _expect_clear_error(exc, path)
            count(suite, "clear errors")
            return
    assert recording.motion.shape[1] == skeleton.channel_count
    assert np.all(np.isfinite(recording.motion)) and np.all(np.abs(recording.motion) <= VALUE_LIMIT)
    assert recording.frame_time > 0
    count(suite, "parsed")


@FUZZ
@given(st.binary(max_size=300))
def test_csv_reader_on_arbitrary_bytes(data):
    count("csv: arbitrary bytes", "cases")
    check_csv_bytes(data, parse_bvh(VALID).skeleton, "csv: arbitrary bytes")


@FUZZ
@given(st.integers(0, 3), mutation_lists())
def test_csv_reader_on_mutated_real_files(which, mutations):
    bases = real_bases(frames=12)
    recording = parse_bvh(bases[which % len(bases)].decode())
    count("csv: mutated real files", "cases")
    data = apply_mutations(format_csv(recording).encode(), mutations)
    check_csv_bytes(data, recording.skeleton, "csv: mutated real files")

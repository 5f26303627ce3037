"""Kill `mocap-studio average` with SIGKILL at random moments: every output it leaves is
absent or complete (identical to an uninterrupted run's), and the next run cleans the temporaries
the killed ones left and finishes."""

from __future__ import annotations

import filecmp
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mocap_studio.core.atomic import STALE_AFTER_SECONDS
from mocap_studio.core.bvh import read_bvh
from mocap_studio.core.csvio import read_csv
from mocap_studio.core.dataset import OUTPUT_MARKER
from support.archive_support import RECORD, record_without_timing
from support.fuzz_support import count, fuzz_counts, fuzz_examples  # noqa: F401
from support.paths import REAL_SESSION1

pytestmark = pytest.mark.usefixtures("fuzz_counts")
SUITE = "kill -9 of average"
REPO = Path(__file__).resolve().parents[2]


def small_dataset(tmp_path, request) -> Path:
    """Four real groups linked into a folder (the demo dataset where the real one is absent)."""
    if not REAL_SESSION1.is_dir():
        return request.getfixturevalue("demo_dataset")
    root = tmp_path / "dataset"
    root.mkdir()
    for group in sorted(p for p in REAL_SESSION1.iterdir() if p.is_dir())[:4]:
        (root / group.name).symlink_to(group, target_is_directory=True)
    return root


def average_command(dataset: Path, out: Path) -> list[str]:
    return [
        sys.executable,
        "-m",
        "mocap_studio",
        "average",
        str(dataset),
        "--method",
        "la",
        "--channels",
        "paper16",
        "--out",
        str(out),
        "--report",
        str(out / "report.json"),
        "--csv",
        "--quiet",
    ]


def run_env() -> dict:
    return {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def outputs(out: Path) -> tuple[list[Path], list[Path]]:
    files = sorted(p for p in out.rglob("*") if p.is_file())
    return [p for p in files if not p.name.endswith(".part")], [p for p in files if p.name.endswith(".part")]


def check_complete(out: Path, reference: Path) -> int:
    """Every output is complete: parseable, and the same bytes as the uninterrupted run's."""
    done, _ = outputs(out)
    for path in done:
        twin = reference / path.relative_to(out)
        assert twin.exists(), f"unexpected output {path}"
        if path.name == OUTPUT_MARKER:  # the mark of a folder of templates, the same in every run
            assert filecmp.cmp(path, twin, shallow=False)
            continue
        if path.name == "report.json":
            assert [g["path"] for g in json.loads(path.read_text())["groups"]] == [
                g["path"] for g in json.loads(twin.read_text())["groups"]
            ]
            continue
        if path.name == RECORD:  # the group's record: the same but for the group's timings
            assert record_without_timing(path) == record_without_timing(twin)
            continue
        if path.suffix == ".bvh":
            read_bvh(path)
        else:
            read_csv(
                path,
                read_bvh(path.with_suffix(".bvh")).skeleton
                if path.with_suffix(".bvh").exists()
                else read_bvh(twin.with_suffix(".bvh")).skeleton,
            )
        assert filecmp.cmp(path, twin, shallow=False), f"{path} differs from the uninterrupted run's"
    return len(done)


def timed_reference_run(dataset: Path, reference: Path) -> tuple[float, float]:
    """An uninterrupted run: (seconds until its first output appeared, seconds it took)."""
    started = time.perf_counter()
    proc = subprocess.Popen(
        average_command(dataset, reference), env=run_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    first = None
    while proc.poll() is None:
        if first is None and reference.is_dir() and any(reference.rglob("*.bvh")):
            first = time.perf_counter() - started
        time.sleep(0.005)
    duration = time.perf_counter() - started
    assert proc.returncode == 0, proc.stderr.read()
    return (first if first is not None else 0.0), duration


def test_average_killed_at_random_moments_leaves_no_half_written_output(tmp_path, request):
    dataset = small_dataset(tmp_path, request)
    reference = tmp_path / "reference"
    writing_from, duration = timed_reference_run(dataset, reference)
    out = tmp_path / "out"
    rng = random.Random(int(os.environ.get("MOCAP_FUZZ_SEED", "14")))
    kills = max(3, fuzz_examples(300) // 100)
    for kill in range(kills):
        proc = subprocess.Popen(
            average_command(dataset, out), env=run_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        # most kills while outputs are being written, one in four at any moment (start-up too)
        moment = rng.uniform(0.0 if kill % 4 == 3 else 0.8 * writing_from, 1.1 * duration)
        try:
            proc.wait(timeout=moment)
            count(SUITE, "finished before the kill")
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            count(SUITE, "killed")
        count(SUITE, "cases")
        files = check_complete(out, reference)
        temporaries = len(outputs(out)[1])
        count(SUITE, "complete files seen", files)
        count(SUITE, "temporaries seen", temporaries)
    # later: the killed writers are long dead; the next run removes what they left and finishes
    for temporary in outputs(out)[1]:
        then = time.time() - STALE_AFTER_SECONDS - 1
        os.utime(temporary, (then, then))
    subprocess.run(average_command(dataset, out), env=run_env(), check=True, capture_output=True)
    check_complete(out, reference)
    assert outputs(out)[1] == [] and len(outputs(out)[0]) == len(outputs(reference)[0])
    count(SUITE, "recovered")

"""The memory guard before NA: a group whose DTW would not fit the budget is one clear
error of that group at once, never an out-of-memory crash; the estimate is the kernel's real
allocation (checked against an address-space limit, not by allocating gigabytes)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from mocap_studio.core.dtw_memory import GB, dba_lanes_bytes, pose_dtw_bytes, require_dtw_memory
from mocap_studio.core.engine import average_group
from mocap_studio.core.errors import GroupError
from mocap_studio.core.parameters import AveragingParameters
from mocap_studio.kernels.parallel import core_count
from support.review_datasets import write_group

REPO = Path(__file__).resolve().parents[2]


def test_the_issue_s_cases_are_refused_and_ordinary_groups_fit_the_default():
    two_long = dba_lanes_bytes(200_000, 200_000, 2)
    assert two_long > 500 * GB  # "NA on two 200k-frame recordings ran out of memory"
    assert dba_lanes_bytes(20_000, 20_000, 2) > 5 * GB  # "20k frames: 8 GB": one channel alone needs 6
    with pytest.raises(
        GroupError, match=r"NA would need about 5\d\d\.\d GB .* more than the DTW memory budget of 2 GB"
    ):
        require_dtw_memory("NA", two_long, 2.0, frames="2 recordings of 200000 frames", group="g")
    require_dtw_memory("NA", dba_lanes_bytes(300, 300, 10), 2.0, frames="", at_once=core_count())  # the suit's longest
    assert pose_dtw_bytes(300, 300) == 8 * 300 * 300 + 599 * 300


def long_groups(root: Path, groups: int = 1) -> Path:
    """Groups of three recordings of about 400 frames: a DTW of some MB, above the smallest budget."""
    for index in range(groups):
        write_group(root / f"long{index}", count=3, seed=index, base_frames=400)
    return root


@pytest.mark.slow
def test_a_group_over_a_small_budget_fails_with_a_clear_message_and_la_still_averages(tmp_path):
    from mocap_studio.core.dataset import scan_dataset
    from mocap_studio.core.group_input import GroupInput

    group = scan_dataset(long_groups(tmp_path / "ds")).group("long0")
    frames = max(r.frames for r in group.recordings)
    budget = dba_lanes_bytes(frames, frames, len(group.recordings)) / GB  # one channel's DTW fits exactly
    with pytest.raises(GroupError) as info:
        average_group(
            GroupInput.from_group(group), AveragingParameters(methods=("la", "na"), dtw_memory_budget=budget * 0.99)
        )
    message = info.value.describe()
    assert message.startswith("long0: NA would need about") and f"3 recordings of {frames} frames" in message
    assert "--dtw-memory-budget" in message and "\n" not in message
    at_once = min(core_count(), 15)
    fits = AveragingParameters(methods=("la", "na"), dtw_memory_budget=budget * at_once * 1.01)
    assert average_group(GroupInput.from_group(group), fits).methods == ("la", "na")
    assert average_group(
        GroupInput.from_group(group), AveragingParameters(methods=("la",), dtw_memory_budget=0.001)
    ).methods


@pytest.mark.slow
def test_average_over_the_budget_is_one_line_per_group_exit_1_and_a_report(tmp_path, capsys):
    from mocap_studio.cli.main import main

    dataset = long_groups(tmp_path / "ds", groups=3)
    code = main(
        [
            "average",
            str(dataset),
            "--methods",
            "both",
            "--dtw-memory-budget",
            "0.001",
            "--out",
            str(tmp_path / "out"),
            "--report",
            str(tmp_path / "r.json"),
            "--quiet",
        ]
    )
    assert code == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 3 and all("NA would need about" in line and "Traceback" not in line for line in lines)
    report = json.loads((tmp_path / "r.json").read_text())
    assert all("NA would need" in g["errors"][-1]["message"] for g in report["groups"])


LIMITED = textwrap.dedent("""
    import resource, sys
    import numpy as np
    from mocap_studio.core.dtw_memory import dba_lanes_bytes
    from mocap_studio.core.na import na_average
    frames, factor = int(sys.argv[1]), float(sys.argv[2])
    rng = np.random.default_rng(0)
    na_average(np.cumsum(rng.normal(size=(2, 40)), axis=1), max_iter=2)  # compiled, threads and arenas made
    series = np.cumsum(rng.normal(size=(2, frames)), axis=1)
    size = next(int(line.split()[1]) * 1024 for line in open("/proc/self/status") if line.startswith("VmSize"))
    resource.setrlimit(resource.RLIMIT_AS, (size + int(dba_lanes_bytes(frames, frames, 2) * factor), resource.RLIM_INFINITY))
    try:
        na_average(series, max_iter=1)
    except MemoryError:
        print("out of memory")
    else:
        print("fits")
""")


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux's /proc for the process size")
def test_the_estimate_is_what_the_dba_kernel_allocates():
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}

    def run(factor):
        proc = subprocess.run(
            [sys.executable, "-c", LIMITED, "5000", str(factor)], capture_output=True, text=True, env=env
        )
        assert proc.returncode == 0, proc.stderr
        return proc.stdout.strip()

    assert run(0.9) == "out of memory"  # 10% less than the estimate is not enough ...
    assert run(1.1) == "fits"  # ... and 10% more is (5000 frames: 400 MB)

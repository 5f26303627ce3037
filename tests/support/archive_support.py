"""Running `average` over archives in tests, and what "the same result" means between runs."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
RECORD = "group_record.json"
FAST = ("--channel-set", "paper16")  # both methods, the paper's channels: a few seconds on the demo
ALL = ("--channel-set", "all")  # for synthetic groups: their skeleton has none of the paper's channels


def run_env() -> dict:
    return {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def average_command(dataset: Path, out: Path, *args: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "mocap_studio",
        "average",
        str(dataset),
        "--out",
        str(out),
        "--report",
        str(out / "report.json"),
        "--csv",
        *FAST,
        *args,
    ]


def average(dataset: Path, out: Path, *args: str, expect: int = 0) -> subprocess.CompletedProcess:
    proc = subprocess.run(average_command(dataset, out, *args), env=run_env(), capture_output=True, text=True)
    assert proc.returncode == expect, proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


def without_timings(report: dict) -> dict:
    """A report as two runs must agree on it: everything but the timings (the run's, each group's)."""
    report = dict(report)
    report.pop("timing", None)
    report["groups"] = [{k: v for k, v in g.items() if k != "timing"} for g in report["groups"]]
    return report


def read_report(out: Path) -> dict:
    return without_timings(json.loads((out / "report.json").read_text(encoding="utf-8")))


def record_without_timing(path: Path) -> dict:
    record = json.loads(path.read_text(encoding="utf-8"))
    record["report"].pop("timing", None)
    return record


def output_files(out: Path) -> dict[str, Path]:
    """Every file a run left, but the report and temporaries, by path relative to OUT."""
    return {
        p.relative_to(out).as_posix(): p
        for p in sorted(out.rglob("*"))
        if p.is_file() and p.name != "report.json" and not p.name.endswith(".part")
    }


def assert_same_outputs(out: Path, reference: Path) -> None:
    """Templates byte for byte, records and the report but for timings."""
    files, expected = output_files(out), output_files(reference)
    assert sorted(files) == sorted(expected)
    for name, path in files.items():
        if path.name == RECORD:
            assert record_without_timing(path) == record_without_timing(expected[name]), name
        else:
            assert path.read_bytes() == expected[name].read_bytes(), f"{name} differs"
    assert read_report(out) == read_report(reference)


def copy_dataset(source: Path, target: Path) -> Path:
    shutil.copytree(source, target, ignore=shutil.ignore_patterns("manifest.json"))
    return target


def kept_groups(stdout: str) -> list[str]:
    return [line.split(":")[0] for line in stdout.splitlines() if line.endswith("unchanged since its record, kept")]


def averaged_groups(stdout: str) -> list[str]:
    return [line.split(":")[0] for line in stdout.splitlines() if " recordings, " in line and "flagged (" in line]


def write_broken_dataset(root: Path) -> Path:
    """Three synthetic groups: one fine, one with an unreadable file, one with a single recording."""
    from mocap_studio.core.bvh import write_bvh
    from support.synthetic import synthetic_group

    for name in ("kicks/clean", "kicks/broken"):
        for i, rec in enumerate(synthetic_group(5, seed=len(name))):
            write_bvh(rec, root / name / f"sample{i}.bvh")
    (root / "kicks" / "broken" / "sample2.bvh").write_text("HIERARCHY\nROOT Hips\n{\n")
    write_bvh(synthetic_group(1)[0], root / "stances" / "alone" / "sample0.bvh")
    return root


def threads_here() -> tuple[int, list[int], list[int]]:
    """(kernel threads, BLAS threads seen from the main thread, from another thread) of this process."""
    import threading

    import scipy.linalg.cython_blas  # noqa: F401 -- the BLAS numba calls
    from threadpoolctl import threadpool_info

    from mocap_studio.kernels import parallel

    def blas():
        return sorted({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})

    seen = []
    other = threading.Thread(target=lambda: seen.append(blas()))
    other.start()
    other.join()
    return parallel.thread_count(), blas(), seen[0]

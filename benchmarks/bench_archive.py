"""`average` over whole archives: wall time and peak memory with --jobs 1, --jobs 2 and
--scheduler local (two workers), side by side, on an archive of 1,000+ recordings and on one ten
times smaller.

    python benchmarks/bench_archive.py [--copies 10] [--repeats 2] [--before /work/main] [--short]

The archives are built in a temporary folder from ../shared/data: each copy is six Shorin-Ryu
technique groups (sessions 1 and 2 in turn, 10 takes each) and five groups of the other producer
(bow, dash, guide: 15 takes; call: 2; kick: 1, a group that fails), every file a symbolic link:
108 recordings in 11 groups. The small archive is one copy, the large one ``--copies``.

Each run is a fresh `python -m mocap_studio average ARCHIVE --quiet` (default parameters: both
methods, every channel), after one warm-up run per mode (numba's cache is warm, as on a user's
second run); ``--short`` warms up once (``--scheduler local``: the pool's and dask's imports) and
leaves out the oversubscribed run. While it runs, every process of its tree is sampled each 0.1 s: a process's peak
is its own high-water mark (VmHWM, exact), "all processes" the largest sum of their resident
sizes seen at once. The load average is printed with every run: the machine is shared, and
a busy machine changes wall times far more than memory.

Also measured: the same --jobs 2 with two kernel threads per worker (what the workers would use
without their share of the cores; BLAS has one thread per process either way), and what a fresh
worker process compiles (nothing when numba's cache is warm: every kernel is loaded from it).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"
SHORIN = ("age_uke_left", "empi_left", "gedan_barai_left", "hiza_geri_left", "mae_geri_left", "yoko_geri_left")
BANDAI = ("bow", "dash", "guide", "call", "kick")
MODES = {
    "--jobs 1": ["--jobs", "1"],
    "--jobs 2": ["--jobs", "2"],
    "--scheduler local": ["--scheduler", "local", "--jobs", "2"],
}
OVERSUBSCRIBED = "--jobs 2, 2 threads per worker"


def build_archive(root: Path, copies: int) -> tuple[int, int]:
    """``copies`` copies of the unit (module docstring) under root; (recordings, groups)."""
    recordings = groups = 0
    for copy in range(copies):
        session = DATA / "shorin_ryu" / f"session{1 + copy % 2}"
        sources = [(session / g, f"shorin_ryu/{g}") for g in SHORIN]
        sources += [(DATA / "bandai_namco_1" / g, f"bandai_namco_1/{g}") for g in BANDAI]
        for source, name in sources:
            folder = root / f"copy{copy:02d}" / name
            folder.mkdir(parents=True)
            for file in sorted(source.glob("*.bvh")):
                (folder / file.name).symlink_to(file.resolve())
                recordings += 1
            groups += 1
    return recordings, groups


class PeakSampler(threading.Thread):
    """Peak memory of a process and all its descendants, sampled until it ends."""

    def __init__(self, pid: int, every: float = 0.1):
        super().__init__(daemon=True)
        self.pid, self.every = pid, every
        self.peaks: dict[int, int] = {}  # pid -> VmHWM in kB
        self.total = 0  # largest sum of VmRSS seen at once, kB
        self.running = True

    def run(self):
        import psutil

        root = psutil.Process(self.pid)
        while self.running:
            try:
                pids = [self.pid] + [c.pid for c in root.children(recursive=True)]
            except psutil.NoSuchProcess:
                return
            rss = 0
            for pid in pids:
                status = _status(pid)
                if "VmHWM" in status:
                    self.peaks[pid] = max(self.peaks.get(pid, 0), status["VmHWM"])
                    rss += status.get("VmRSS", 0)
            self.total = max(self.total, rss)
            time.sleep(self.every)

    def parent_mb(self) -> float:
        return self.peaks.get(self.pid, 0) / 1024

    def worker_mb(self) -> float:
        return max((kb for pid, kb in self.peaks.items() if pid != self.pid), default=0) / 1024


def _status(pid: int) -> dict[str, int]:
    try:
        lines = Path(f"/proc/{pid}/status").read_text().splitlines()
    except OSError:
        return {}
    return {k: int(v.split()[0]) for k, v in (line.split(":", 1) for line in lines) if k in ("VmHWM", "VmRSS")}


def timed(command: list[str], env: dict) -> dict:
    load = os.getloadavg()[0]
    started = time.perf_counter()
    # run from / : `python -m` puts the current folder first on sys.path, which would shadow PYTHONPATH
    proc = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd="/")
    sampler = PeakSampler(proc.pid)
    sampler.start()
    _, stderr = proc.communicate()
    wall = time.perf_counter() - started
    sampler.running = False
    sampler.join()
    if proc.returncode not in (0, 1):  # 1: a group failed (the kick group has one take)
        raise SystemExit(f"{' '.join(command)} failed:\n{stderr}")
    return {
        "wall": wall,
        "parent": sampler.parent_mb(),
        "worker": sampler.worker_mb(),
        "total": sampler.total / 1024,
        "load": (load + os.getloadavg()[0]) / 2,
    }


def average_command(archive: Path, out: Path, mode: str) -> list[str]:
    if mode == OVERSUBSCRIBED:
        return [sys.executable, str(Path(__file__).resolve()), "--drive", str(archive), str(out)]
    return [sys.executable, "-m", "mocap_studio", "average", str(archive), "--out", str(out), "--quiet", *MODES[mode]]


def drive_oversubscribed(archive: str, out: str) -> int:
    """--jobs 2 through the same runner, each worker with two kernel threads."""
    from mocap_studio.archive.executors import ProcessExecutor
    from mocap_studio.archive.runner import ArchiveOptions, average_archive
    from mocap_studio.core.parameters import AveragingParameters

    run = average_archive(
        Path(archive), ArchiveOptions(AveragingParameters(), Path(out)), lambda tasks: ProcessExecutor(2, threads=2)
    )
    run.close()
    return 0


def compiled_in_a_fresh_worker(group: Path) -> tuple[float, int, int]:
    """(seconds to the first averaged group, kernels compiled, kernels loaded from the cache)."""
    from mocap_studio.archive.worker_setup import worker_pool

    started = time.perf_counter()
    with worker_pool(1, 1) as pool:
        compiled, loaded = pool.submit(_average_and_count, str(group)).result()
    return time.perf_counter() - started, compiled, loaded


def _average_and_count(group: str) -> tuple[int, int]:
    from mocap_studio.archive.engine_adapter import average_one
    from mocap_studio.archive.worker_setup import kernel_compiles
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.parameters import AveragingParameters

    average_one(load_group(group), AveragingParameters(), skip_bad_files=False)
    return kernel_compiles()


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--copies", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--before", metavar="CHECKOUT", help="also time this checkout's `average` (no --jobs)")
    parser.add_argument("--large-only", action="store_true", help="time the large archive alone")
    parser.add_argument("--short", action="store_true", help="one warm-up run, no oversubscribed run")
    parser.add_argument("--drive", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.drive:
        return drive_oversubscribed(*args.drive)
    if not (DATA / "shorin_ryu").is_dir():
        print(f"skipped: {DATA} not found (the shared/ data folder is absent)")
        return 0
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        archives = {}
        for name, copies in (("small", 1), ("large", args.copies)):
            archives[name] = (tmp / name, *build_archive(tmp / name, copies))
        timed_archives = {"large": archives["large"]} if args.large_only else archives
        modes = list(MODES) if args.short else [*MODES, OVERSUBSCRIBED]
        for mode in (["--scheduler local"] if args.short else modes) if args.repeats else []:
            # warm-up: imports, numba's cache into the page cache
            timed(average_command(archives["small"][0], tmp / "warm", mode), env)
        seconds, compiled, loaded = compiled_in_a_fresh_worker(DATA / "shorin_ryu" / "session1" / "empi_left")
        print(
            f"a fresh worker process: first group averaged after {seconds:.1f} s; "
            f"kernels compiled {compiled}, loaded from numba's cache {loaded}"
        )
        runs: dict[tuple[str, str], list[dict]] = {}
        for repeat in range(args.repeats):
            for name, (archive, _, _) in timed_archives.items():
                for mode in modes if name == "large" else list(MODES):
                    result = timed(average_command(archive, tmp / f"out{repeat}-{name}-{len(runs)}", mode), env)
                    runs.setdefault((name, mode), []).append(result)
                    print(
                        f"round {repeat + 1} {name:5} {mode:32} {result['wall']:7.1f} s  parent "
                        f"{result['parent']:4.0f} MB  worker {result['worker']:4.0f} MB  all {result['total']:4.0f} MB"
                        f"  load {result['load']:.1f}",
                        flush=True,
                    )
        if args.before:
            runs.update(time_before(args.before, archives, tmp))
        print_table(archives, runs)
    return 0


def time_before(checkout: str, archives: dict, tmp: Path) -> dict:
    """Another checkout's `average` (one warm-up run): its numba cache and byte code go to a
    temporary folder, so nothing is written into that checkout."""
    env = {
        **os.environ,
        "PYTHONPATH": checkout,
        "NUMBA_CACHE_DIR": str(tmp / "before-cache"),
        "PYTHONDONTWRITEBYTECODE": "1",
    }
    runs = {}
    for n, (name, (archive, _, _)) in enumerate([next(iter(archives.items())), *archives.items()]):
        command = [
            sys.executable,
            "-m",
            "mocap_studio",
            "average",
            str(archive),
            "--out",
            str(tmp / f"before-{n}"),
            "--quiet",
        ]
        result = timed(command, env)
        if n:
            runs[(name, f"before: {checkout}")] = [result]
    return runs


def print_table(archives: dict, runs: dict) -> None:
    print(f"\n{os.cpu_count()} cores; median of the rounds (each round's value in brackets)")
    print("| archive | mode | wall time (s) | peak MB: parent | largest worker | all processes | load |")
    print("|---|---|---|---|---|---|---|")
    for (name, mode), results in runs.items():
        _, recordings, groups = archives[name]
        walls = [r["wall"] for r in results]
        rounds = f" ({', '.join(f'{w:.0f}' for w in walls)})" if len(walls) > 1 else ""
        print(
            f"| {name}: {recordings} recordings, {groups} groups | {mode} | {statistics.median(walls):.1f}{rounds} | "
            f"{max(r['parent'] for r in results):.0f} | {max(r['worker'] for r in results):.0f} | "
            f"{max(r['total'] for r in results):.0f} | {statistics.mean(r['load'] for r in results):.1f} |"
        )
    for name in [n for n in archives if (n, "--jobs 1") in runs and (n, "--jobs 2") in runs]:
        one, two = runs.get((name, "--jobs 1")), runs.get((name, "--jobs 2"))
        local = runs.get((name, "--scheduler local"))
        ratios = [a["wall"] / b["wall"] for a, b in zip(one, two)]
        dask = [a["wall"] / b["wall"] for a, b in zip(one, local)]
        print(
            f"{name}: --jobs 1 / --jobs 2 = {', '.join(f'{r:.2f}×' for r in ratios)}; "
            f"--jobs 1 / --scheduler local = {', '.join(f'{r:.2f}×' for r in dask)}"
        )
    over = runs.get(("large", OVERSUBSCRIBED))
    if over:
        ratios = [a["wall"] / b["wall"] for a, b in zip(over, runs[("large", "--jobs 2")])]
        print(
            f"large: --jobs 2 with one thread per worker is {', '.join(f'{r:.2f}×' for r in ratios)} as fast as with two"
        )


if __name__ == "__main__":
    sys.exit(main())

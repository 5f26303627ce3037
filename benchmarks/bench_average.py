"""Wall time of `mocap-studio average SESSION --methods both`: one-off JIT compile, then warm.

    python benchmarks/bench_average.py [SESSION_DIR] [--channel-set paper16|all] [--methods both|all|…]
                                       [--baseline CHECKOUT]

The cold run uses an empty numba cache folder (NUMBA_CACHE_DIR), so it includes compiling every
kernel; the warm runs reuse that cache, as a user's second run does. Each run is a fresh process,
so interpreter start-up and imports are included: this is what a user waits for.

``--baseline CHECKOUT`` (another checkout of the repository, e.g. the main branch before a change)
times that product too, warm, run for run in turn with this one (so a machine whose load changes
weighs on both alike), and prints the ratio.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEFAULT = REPO.parent / "shared" / "data" / "shorin_ryu" / "session1"


def timed_run(session: Path, channels: str, methods: str, cache: str, out: str, checkout: Path = REPO) -> float:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(checkout))
    t0 = time.perf_counter()
    subprocess.run(
        [
            sys.executable,
            "-m",
            "mocap_studio",
            "average",
            str(session),
            "--methods",
            methods,
            "--channel-set",
            channels,
            "--out",
            out,
            "--quiet",
        ],
        check=True,
        env=env,
        cwd=str(checkout),
    )
    return time.perf_counter() - t0


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("session", nargs="?", default=str(DEFAULT))
    parser.add_argument("--channel-set", default="paper16", choices=("paper16", "all"))
    parser.add_argument("--methods", default="both")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline", metavar="CHECKOUT", help="another checkout to time in turn with this one")
    args = parser.parse_args()
    session = Path(args.session)
    if not session.is_dir():
        print(f"skipped: {session} not found (the shared/ data folder is absent)")
        return 0
    baseline = Path(args.baseline).resolve() if args.baseline else None
    with (
        tempfile.TemporaryDirectory() as cache,
        tempfile.TemporaryDirectory() as base_cache,
        tempfile.TemporaryDirectory() as out,
    ):
        cold = timed_run(session, args.channel_set, args.methods, cache, out)
        if baseline:
            timed_run(session, args.channel_set, args.methods, base_cache, out, baseline)  # its compile
        warm, base = [], []
        for _ in range(args.repeats):
            warm.append(timed_run(session, args.channel_set, args.methods, cache, out))
            if baseline:
                base.append(timed_run(session, args.channel_set, args.methods, base_cache, out, baseline))
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-c", "import mocap_studio.core.engine"],
            check=True,
            env=dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(REPO)),
        )
        imports = time.perf_counter() - t0
    print(
        f"mocap-studio average {session.name} --methods {args.methods} --channel-set {args.channel_set} "
        f"({os.cpu_count()} cores)"
    )
    print("| run | wall time (s) |")
    print("|---|---|")
    print(f"| first run (compiles the kernels) | {cold:.2f} |")
    print(f"| warm (median of {args.repeats}) | {statistics.median(warm):.2f} |")
    print(f"| of which start-up and imports | {imports:.2f} |")
    if baseline:
        print(f"| baseline {baseline}, warm (median of {args.repeats}, in turn) | {statistics.median(base):.2f} |")
        print(f"ratio this / baseline = {statistics.median(warm) / statistics.median(base):.2f}")
    print(f"one-off compile time ≈ {cold - statistics.median(warm):.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

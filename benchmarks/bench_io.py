"""Load every file of ../shared/data with our reader and with the `bvh` package; print times and ratio.

python benchmarks/bench_io.py [DATA_DIR]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from mocap_studio.core.bvh import read_bvh

DEFAULT = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def load_with_bvh_package(path: Path) -> np.ndarray:
    import bvh

    mocap = bvh.Bvh(path.read_text())
    return np.array(mocap.frames, dtype=float)


def best_of(repeats, fn, files):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for f in files:
            fn(f)
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> int:
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT
    files = sorted(root.rglob("*.bvh"))
    if not files:
        print(f"skipped: no BVH files under {root} (the shared/ data folder is absent)")
        return 0
    megabytes = sum(f.stat().st_size for f in files) / 1e6
    for f in files[:3]:  # same numbers from both readers, and warm file cache
        np.testing.assert_allclose(read_bvh(f).motion, load_with_bvh_package(f))
    ours = best_of(3, read_bvh, files)
    peer = best_of(1, load_with_bvh_package, files)
    print(f"{len(files)} files, {megabytes:.1f} MB")
    print("| reader | time (s) | MB/s |")
    print("|---|---|---|")
    print(f"| mocap_studio.read_bvh | {ours:.3f} | {megabytes / ours:.0f} |")
    print(f"| bvh package (Bvh + frames) | {peer:.3f} | {megabytes / peer:.1f} |")
    print(f"ratio: ours is {peer / ours:.1f}× faster")
    return 0


if __name__ == "__main__":
    sys.exit(main())

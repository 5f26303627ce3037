"""Would `classify --loo` gain from running its folds in worker processes? Measured side by side.

    python benchmarks/bench_classify_loo.py [TRAIN_DIR] [--method la|na] [--classes REGEX] [--repeats 2]

Three ways, in one run, on the same recordings:
- today's ``leave_one_out`` in this process (its templates average on the kernels' thread pool);
- the folds split over two spawned worker processes (one kernel and BLAS thread each, as
  ``average --jobs 2`` runs them), each running leave_one_out's own loop over its share of the
  recordings with the library's functions, after building the full templates itself;
- today's, with ``decide``'s DTW distances computed on the kernels' thread pool (a change the
  recognition module could make: no process start-up, nothing built twice).

The results must be the same (prediction and every distance of every recording), else the run
stops. Printed: wall time of each and their ratio, and, load-independent, how the serial run's
CPU time divides between the main thread (work no thread pool shares) and the kernel pool's
threads: only the first gains from more processes, so on an idle machine with two cores the gain
is about 1 + main ÷ (main + pool) (more where the pool's threads wait for each other). The load
average is printed: on a busy machine two processes also get a larger share of the cores than
one, which flatters them.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import threading
import time
from pathlib import Path

DEFAULT = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "shorin_ryu" / "session1"
DECIDE = None  # the library's evaluation.decide, as protocols calls it


def thread_cpu() -> dict[str, float]:
    """CPU seconds of this process's threads: the main thread, the kernel pool's, the others."""
    import psutil

    names = {t.native_id: t.name for t in threading.enumerate()}
    split = {"main": 0.0, "pool": 0.0, "other": 0.0}
    for t in psutil.Process().threads():
        name = names.get(t.id, "")
        key = "main" if name == "MainThread" else "pool" if name.startswith("mocap-kernels") else "other"
        split[key] += t.user_time + t.system_time
    return split


def _options(method: str):
    from mocap_studio.recognition.classifier import PAPER_OPTIONS, with_method

    return with_method(PAPER_OPTIONS, method)  # as `classify --loo --method M`: paper features, set templates


def _decisions(evaluation) -> dict[str, tuple]:
    return {i.file: (i.predicted, i.distances) for i in [*evaluation.items, *evaluation.absent]}


def decide_on_the_pool(features, templates, options, memo=None):
    """evaluation.decide with its DTW distances on the kernels' thread pool (the kernel is nogil)."""
    from mocap_studio.kernels.parallel import parallel_map
    from mocap_studio.recognition import evaluation
    from mocap_studio.recognition.options import sequence_distance

    others = [template.features(options) for template in templates]
    known = parallel_map(lambda other: sequence_distance(features, other, options), others)
    table = dict(zip(map(id, others), known))

    class Memo:  # decide asks it for each template's distance, in order: already computed
        def distance(self, x, y, options):
            return table[id(y)]

    return evaluation.decide(features, templates, options, Memo())


def serial(root: str, method: str, classes: str, threaded_distances: bool = False):
    from mocap_studio.recognition import protocols
    from mocap_studio.recognition.classifier import TemplateCache, leave_one_out, load_labelled_set

    protocols.decide = decide_on_the_pool if threaded_distances else DECIDE
    data = load_labelled_set(root, classes)
    before = thread_cpu()
    started = time.perf_counter()
    evaluation = leave_one_out(data, _options(method), cache=TemplateCache())
    wall = time.perf_counter() - started
    after = thread_cpu()
    return _decisions(evaluation), wall, {k: after[k] - before[k] for k in after}


def _folds(root: str, method: str, classes: str, indices: list[int]) -> dict[str, tuple]:
    """leave_one_out's loop for some of the recordings (its own code, a subset of the folds)."""
    from mocap_studio.recognition.classifier import load_labelled_set
    from mocap_studio.recognition.evaluation import Evaluation
    from mocap_studio.recognition.protocols import _Builder, _classify, _Steps, templates_without, usable_items
    from mocap_studio.recognition.templates import template_units

    options = _options(method)
    items, _ = usable_items(load_labelled_set(root, classes), options)
    units = template_units(items, options.templates, options.base)
    builder, steps = _Builder(options, None), _Steps(0, None, None)
    full = {unit: builder.template(unit) for unit in units}
    evaluation = Evaluation("loo", options, [], [])
    for item in (items[i] for i in indices):
        _classify(item, templates_without(item, units, full, builder), builder, evaluation, steps)
    return _decisions(evaluation)


def distributed(root: str, method: str, classes: str, items: int, workers: int = 2):
    from mocap_studio.archive.worker_setup import worker_pool

    started = time.perf_counter()
    with worker_pool(workers, 1) as pool:
        shares = [list(range(w, items, workers)) for w in range(workers)]
        futures = [pool.submit(_folds, root, method, classes, share) for share in shares]
        results = {file: decision for future in futures for file, decision in future.result().items()}
    return results, time.perf_counter() - started


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("train", nargs="?", default=str(DEFAULT))
    parser.add_argument("--method", choices=("la", "na"), default="la")
    parser.add_argument("--classes", default="")
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    if not Path(args.train).is_dir():
        print(f"skipped: {args.train} not found (the shared/ data folder is absent)")
        return 0
    global DECIDE
    from mocap_studio.kernels.blas_threads import one_blas_thread_for_the_process
    from mocap_studio.recognition import protocols

    one_blas_thread_for_the_process()  # as `mocap-studio classify` takes it (cli.main); workers take theirs

    DECIDE = protocols.decide
    serial(args.train, args.method, args.classes)  # warm: numba's cache, the files in the page cache
    rows = []
    for _ in range(args.repeats):
        load = os.getloadavg()[0]
        items, one, split = serial(args.train, args.method, args.classes)
        spread, two = distributed(args.train, args.method, args.classes, len(items))
        threaded, three, _ = serial(args.train, args.method, args.classes, threaded_distances=True)
        if not items == spread == threaded:
            raise SystemExit("the folds in worker processes or the threaded distances gave other results")
        rows.append((one, two, split, (load + os.getloadavg()[0]) / 2, three))
        print(
            f"serial {one:.1f} s, two processes {two:.1f} s ({one / two:.2f}×), distances on the pool {three:.1f} s "
            f"({one / three:.2f}×); serial CPU: main thread {split['main']:.1f} s, kernel pool {split['pool']:.1f} s; "
            f"load {rows[-1][3]:.1f}",
            flush=True,
        )
    main_cpu = statistics.median(r[2]["main"] for r in rows)
    pool_cpu = statistics.median(r[2]["pool"] for r in rows)
    print(f"\nclassify --loo --method {args.method} on {args.train} ({len(items)} recordings; {os.cpu_count()} cores)")
    print("| way | wall time (s), median | ratio |")
    print("|---|---|---|")
    print(f"| today: this process, kernel pool | {statistics.median(r[0] for r in rows):.1f} | 1 |")
    print(
        f"| folds over 2 worker processes | {statistics.median(r[1] for r in rows):.1f} | "
        f"{statistics.median(r[0] / r[1] for r in rows):.2f}× |"
    )
    print(
        f"| this process, the DTW distances on the kernel pool | {statistics.median(r[4] for r in rows):.1f} | "
        f"{statistics.median(r[0] / r[4] for r in rows):.2f}× |"
    )
    print(
        f"serial run's CPU: main thread {main_cpu:.1f} s, kernel pool {pool_cpu:.1f} s: about "
        f"{1 + main_cpu / (main_cpu + pool_cpu):.2f}× from a second process on an idle 2-core machine; "
        f"load {statistics.mean(r[3] for r in rows):.1f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

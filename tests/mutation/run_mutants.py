"""Mutation run over mocap_studio/core and mocap_studio/kernels: which single changes to the code
do the tests catch? Not part of the test suite and not run in CI (see README.md here).

    nice -n 15 python tests/mutation/run_mutants.py --work /tmp/mutation-run

The run works on a copy of the repository in ``--work`` (never on your checkout): one mutant at a
time is written into the copy, the module's fast tests run (stopping at the first failure), and
the original file goes back, also on Ctrl-C or a crash. Results are appended to
``WORK/results.jsonl`` as they come, so a second call with the same ``--work`` resumes. The
report (``WORK/report.md``) classifies survivors with ``triage.json`` beside this file.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from xml.etree import ElementTree

sys.path.insert(0, str(Path(__file__).resolve().parent))

from module_tests import import_graph, tests_for  # noqa: E402
from operators import Mutant, mutants_of  # noqa: E402
from report import source_description, write_report  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
TRIAGE = Path(__file__).resolve().parent / "triage.json"

# module → the fast tests that exercise it, the module's own mirror first (-x stops at the first
# failure); a module not named here gets its tests from the import graph (module_tests.py)
TESTS = {
    "core/angles.py": [
        "test_angles",
        "test_preprocessing",
        "test_metrics",
        "test_flagging",
        "test_lcac",
        "test_engine",
        "test_demo_accuracy",
    ],
    "core/preprocessing.py": ["test_preprocessing", "test_engine", "test_demo_accuracy"],
    "core/lcac.py": ["test_lcac", "test_engine", "test_demo_accuracy"],
    "core/flagging.py": ["test_flagging", "test_engine", "test_demo_accuracy"],
    "core/metrics.py": ["test_metrics", "test_engine", "test_cli_average"],
    "core/na.py": ["test_na", "test_dba", "test_engine"],
    "core/la.py": ["test_la", "test_lcac", "test_kalman", "test_engine"],
    "core/engine.py": ["test_engine", "test_demo_accuracy", "test_workspace", "test_session", "test_cli_average"],
    "core/results.py": ["test_engine", "test_session", "test_workspace", "test_cli_average"],
    "core/channels.py": ["test_engine", "test_cli_average", "test_workspace"],
    "core/report.py": ["test_cli_average"],
    "core/figures.py": ["test_cli_average"],
    "core/bvh.py": ["test_bvh", "test_dataset", "test_csvio"],
    "core/csvio.py": ["test_csvio"],
    "core/dataset.py": ["test_dataset", "test_bvh", "test_cli_average"],
    "core/demo_data.py": ["test_demo_generator", "test_demo_accuracy"],
    "core/kinematics.py": ["test_kinematics", "test_features"],
    "core/skeleton.py": ["test_bvh", "test_kinematics", "test_dataset"],
    "core/recording.py": ["test_bvh", "test_csvio"],
    "core/atomic.py": ["test_atomic", "test_session", "test_csvio", "test_bvh", "test_demo_generator"],
    "core/errors.py": ["test_errors", "test_bvh", "test_dataset"],
    "kernels/dtw.py": ["test_dtw", "test_dba", "test_metrics", "test_lcac", "test_na"],
    "kernels/dba.py": ["test_dba", "test_na"],
    "kernels/kalman.py": ["test_kalman", "test_la", "test_lcac"],
    "kernels/parallel.py": ["test_parallel", "test_dba", "test_metrics", "test_engine"],
    # the methods register themselves and core/methods/__init__.py imports them by name (importlib),
    # which the import graph cannot see
    "core/methods/rotation.py": ["test_methods_rotation", "test_la_rot", "test_na_rot", "test_engine"],
    "core/methods/la.py": ["test_la", "test_engine", "test_cli_average"],
    "core/methods/na.py": ["test_na", "test_engine", "test_cli_average"],
    "core/methods/la_rot.py": ["test_la_rot", "test_methods_rotation", "test_engine"],
    "core/methods/na_rot.py": ["test_na_rot", "test_methods_rotation", "test_engine"],
}
# the run is niced, so the caller of this test is already below the workers' priority
DESELECT = ["tests/test_parallel.py::test_workers_in_background_run_at_a_lower_priority_than_the_caller"]
# the method's algorithms: every mutant runs; elsewhere a seeded sample
FULL = {"core/angles.py", "core/preprocessing.py", "core/lcac.py", "core/flagging.py", "core/metrics.py", "core/na.py"}
# numba caches a kernel with the kernels it calls compiled in: a mutant of dtw.py also stales dba's
# and pose's
NUMBA_DEPENDENTS = {
    "kernels/dtw.py": ("dtw", "dba", "pose"),
    "kernels/dba.py": ("dba",),
    "kernels/kalman.py": ("kalman",),
    "kernels/pose.py": ("pose",),
}
STARTUP_SECONDS = 10  # pytest, numpy, scipy and numba imported, caches loaded
COPIED = ("mocap_studio", "tests", "pyproject.toml", "README.md")


def sync_tree(tree: Path) -> None:
    """Make the copy's sources equal the checkout's (changed files only, times kept, so the
    copy's bytecode and numba caches stay valid); a file left mutated by a killed run goes back."""
    tree.mkdir(parents=True, exist_ok=True)
    shared = REPO.parent / "shared"
    link = tree.parent / "shared"
    if shared.exists() and not link.exists():
        link.symlink_to(shared.resolve())  # the tests read ../shared/data
    for name in COPIED:
        source = REPO / name
        files = (
            [source]
            if source.is_file()
            else [p for p in source.rglob("*") if p.is_file() and "__pycache__" not in p.parts]
        )
        for path in files:
            target = tree / path.relative_to(REPO)
            if not target.exists() or target.read_bytes() != path.read_bytes():
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(path, target)


def all_modules() -> list[str]:
    """Every module of core/ and kernels/ (sub-packages included), as paths inside the package."""
    package = REPO / "mocap_studio"
    paths = [
        p for folder in ("core", "kernels") for p in (package / folder).rglob("*.py") if "__pycache__" not in p.parts
    ]
    return sorted(str(p.relative_to(package)) for p in paths)


_DERIVED: dict[str, list[str]] = {}


def tests_of(module: str) -> list[str]:
    if module in TESTS:
        return TESTS[module]
    if module not in _DERIVED:
        graph = _DERIVED.setdefault("<graph>", import_graph(REPO))  # type: ignore[arg-type]
        _DERIVED[module] = tests_for(module, REPO, graph)
    return _DERIVED[module]


def pytest_command(module: str) -> list[str]:
    files = [f"tests/{name}.py" for name in tests_of(module)]
    deselect = [a for d in DESELECT for a in ("--deselect", d)]
    return [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *deselect, *files]


def run_tests(tree: Path, module: str, timeout: float, write_bytecode: bool = False) -> tuple[str, float, str]:
    """('passed' | 'failed' | 'timeout', seconds, first failing test or the output's tail)."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    if not write_bytecode:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
    started = time.perf_counter()
    process = subprocess.Popen(
        pytest_command(module),
        cwd=tree,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        output, _ = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        return "timeout", time.perf_counter() - started, ""
    except BaseException:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        raise
    text = output.decode(errors="replace")
    failures = [line for line in text.splitlines() if line.startswith(("FAILED ", "ERROR "))]
    detail = failures[0] if failures else text.strip().splitlines()[-1] if text.strip() else ""
    return ("passed" if process.returncode == 0 else "failed"), time.perf_counter() - started, detail


class NumbaCaches:
    """The copy's kernel caches as compiled from the unmutated sources, put back after each
    kernel mutant (whose own compilation must not be reused, nor stale caches of its callers).

    Where the package drops its whole cache when any kernel source changes (``kernels/cache.py``
    and its stamp file), a kernel mutant recompiles everything and the whole folder comes back
    after it; otherwise only the mutated module's caches and its dependents' are dropped."""

    def __init__(self, tree: Path, work: Path):
        self.live = tree / "mocap_studio" / "kernels" / "__pycache__"
        self.pristine = work / "numba-pristine"
        self.whole = (tree / "mocap_studio" / "kernels" / "cache.py").exists()

    def _files(self, folder: Path, prefixes=None):
        if prefixes is None:
            return [p for p in folder.glob("*") if p.suffix in (".nbi", ".nbc", ".sha256")]
        return [p for prefix in prefixes for p in folder.glob(f"{prefix}.*.nb[ic]")]

    def snapshot(self) -> None:
        shutil.rmtree(self.pristine, ignore_errors=True)
        self.pristine.mkdir(parents=True)
        for path in self._files(self.live):
            shutil.copy2(path, self.pristine / path.name)

    def dependents(self, module: str):
        """None: every cache file; else the module-name prefixes of the cache files to drop."""
        if not module.startswith("kernels/") or module == "kernels/parallel.py":
            return ()
        return None if self.whole else NUMBA_DEPENDENTS.get(module, ())

    def drop(self, prefixes) -> None:
        for path in self._files(self.live, prefixes):
            path.unlink()

    def restore(self, prefixes) -> None:
        self.drop(prefixes)
        for path in self._files(self.pristine, prefixes):
            shutil.copy2(path, self.live / path.name)


def run_mutant(tree: Path, mutant: Mutant, caches: NumbaCaches, timeout: float) -> dict:
    path = tree / "mocap_studio" / mutant.module
    original = path.read_bytes()
    stat = path.stat()
    dependents = caches.dependents(mutant.module)
    try:
        path.write_bytes(mutant.apply(original))
        # a different time, so no bytecode or numba cache of the original passes for the mutant
        os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 100_000_000_000))
        caches.drop(dependents)
        outcome, seconds, detail = run_tests(tree, mutant.module, timeout)
    finally:
        path.write_bytes(original)
        os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
        caches.restore(dependents)
    status = {"passed": "survived", "failed": "killed", "timeout": "timeout"}[outcome]
    return {
        "id": mutant.id,
        "module": mutant.module,
        "status": status,
        "seconds": round(seconds, 1),
        "mutant": mutant.describe(),
        "detail": detail,
    }


def _share(total, count: int, of: int, least: int) -> int:
    return max(least, round(total * count / (of or 1)))


def chosen_mutants(modules, sample: int, kernel_sample: int, seed: int, kernel_total=None, core_total=None, least=3):
    """Per module: the mutants to run, and how many the module has. Every mutant of a SPEC
    algorithm; ``sample`` from each other core module and ``kernel_sample`` from each kernel
    module, or ``core_total`` / ``kernel_total`` shared in proportion to the modules' mutants
    (at least ``least`` each). Modules without tests (none import them) are left out."""
    every = {m: mutants_of(m, (REPO / "mocap_studio" / m).read_bytes()) for m in modules}
    every = {m: v for m, v in every.items() if v and tests_of(m)}
    kernel_count = sum(len(v) for m, v in every.items() if m.startswith("kernels/"))
    core_count = sum(len(v) for m, v in every.items() if not m.startswith("kernels/") and m not in FULL)
    chosen = {}
    for module, mutants in every.items():
        if module in FULL:
            size = len(mutants)
        elif module.startswith("kernels/"):
            size = kernel_sample if kernel_total is None else _share(kernel_total, len(mutants), kernel_count, least)
        else:
            size = sample if core_total is None else _share(core_total, len(mutants), core_count, least)
        picked = mutants if size >= len(mutants) else random.Random(f"{seed}:{module}").sample(mutants, size)
        chosen[module] = sorted(picked, key=lambda m: m.start)
    return chosen, {m: len(v) for m, v in every.items()}


def baseline(tree: Path, modules, work: Path) -> dict[str, float]:
    """The tests of every module, run once together on the unmutated copy: they must pass, and
    each test file's time, summed over a module's files (+ the start-up), sets its timeout."""
    seconds_file = work / "baseline.json"
    known = json.loads(seconds_file.read_text()) if seconds_file.exists() else {}
    missing = [m for m in modules if m not in known]
    if not missing:
        return known
    files = sorted({f"tests/{name}.py" for m in missing for name in tests_of(m)})
    xml = work / "baseline.xml"
    deselect = [a for d in DESELECT for a in ("--deselect", d)]
    command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"--junitxml={xml}", *deselect, *files]
    print(f"baseline: {len(files)} test files for {len(missing)} modules", flush=True)
    done = subprocess.run(
        command, cwd=tree, env=dict(os.environ, PYTHONPATH=str(tree)), capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        failures = [line for line in done.stdout.splitlines() if line.startswith(("FAILED ", "ERROR "))]
        raise SystemExit(f"the tests fail without any mutant ({failures[:3] or done.stdout[-800:]}); fix that first")
    per_file: dict[str, float] = {}
    for case in ElementTree.parse(xml).iter("testcase"):
        name = next(part for part in case.get("classname", "").split(".") if part.startswith("test_"))
        per_file[name] = per_file.get(name, 0.0) + float(case.get("time", 0))
    for module in missing:
        known[module] = round(STARTUP_SECONDS + sum(per_file.get(n, 0.0) for n in tests_of(module)), 1)
    seconds_file.write_text(json.dumps(known, indent=1))
    return known


def parse_arguments(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--work", type=Path, default=Path("/tmp/mocap-mutation"), help="copy, results and report go here"
    )
    parser.add_argument(
        "--modules", nargs="*", default=None, help="paths inside mocap_studio/ (default: all of core/ and kernels/)"
    )
    parser.add_argument("--sample", type=int, default=30, help="mutants per module outside the SPEC algorithms")
    parser.add_argument("--kernel-sample", type=int, default=30, help="mutants per numba kernel module (20–90 s each)")
    parser.add_argument(
        "--kernel-total", type=int, default=None, help="instead: mutants over all kernel modules together"
    )
    parser.add_argument(
        "--core-total", type=int, default=None, help="instead of --sample: mutants over all other core modules together"
    )
    parser.add_argument("--least", type=int, default=3, help="with a total: at least this many per module")
    parser.add_argument(
        "--functions", nargs="*", default=None, help="only the mutants inside these functions (qualified names)"
    )
    parser.add_argument("--ids", nargs="*", default=None, help="only these mutants (ids as --list prints them)")
    parser.add_argument("--seed", type=int, default=10)
    parser.add_argument("--budget-minutes", type=float, default=None, help="stop (resumably) after this long")
    parser.add_argument(
        "--rerun-survivors",
        action="store_true",
        help="run the survivors not triaged as equivalent again (after new tests)",
    )
    parser.add_argument(
        "--reverse", action="store_true", help="run the pending mutants last first (a second worker on another --work)"
    )
    parser.add_argument("--list", action="store_true", help="print the chosen mutants and stop")
    parser.add_argument("--report-only", action="store_true", help="rewrite the report from the results so far")
    return parser.parse_args(argv)


def _interrupt(signum, frame):
    raise KeyboardInterrupt  # so that `kill PID` also puts the mutated file back


def main(argv=None) -> int:
    signal.signal(signal.SIGTERM, _interrupt)
    args = parse_arguments(argv)
    args.modules = args.modules or all_modules()
    chosen, generated = chosen_mutants(
        args.modules, args.sample, args.kernel_sample, args.seed, args.kernel_total, args.core_total, args.least
    )
    if args.functions or args.ids:
        wanted = lambda x: x.function in (args.functions or ()) or x.id in (args.ids or ())  # noqa: E731
        chosen = {
            m: [x for x in mutants_of(m, (REPO / "mocap_studio" / m).read_bytes()) if wanted(x)] for m in chosen
        }  # every mutant asked for, no sample
    if args.list:
        for mutants in chosen.values():
            print("\n".join(f"{m.id}  {m.describe()}" for m in mutants))
        return 0
    work, tree = args.work, args.work / "tree"
    results_file = work / "results.jsonl"
    if not args.report_only:
        work.mkdir(parents=True, exist_ok=True)
        sync_tree(tree)
        (work / "source.txt").write_text(source_description(REPO) + "\n")
        run_all(tree, work, chosen, results_file, args.budget_minutes, args.rerun_survivors, args.seed, args.reverse)
    results = [json.loads(line) for line in results_file.read_text().splitlines()] if results_file.exists() else []
    triage = json.loads(TRIAGE.read_text()) if TRIAGE.exists() else {}
    write_report(work / "report.md", chosen, generated, results, triage, args)
    print(f"report: {work / 'report.md'}")
    return 0


def run_all(
    tree: Path, work: Path, chosen, results_file: Path, budget_minutes, rerun_survivors=False, seed=10, reverse=False
) -> None:
    caches = NumbaCaches(tree, work)
    times = baseline(tree, list(chosen), work)
    if caches.pristine.exists():
        caches.restore(None)  # after a killed run
    else:
        caches.snapshot()
    latest = {}
    if results_file.exists():
        latest = {r["id"]: r["status"] for r in map(json.loads, results_file.read_text().splitlines())}
    equivalent = {
        i for i, v in (json.loads(TRIAGE.read_text()) if TRIAGE.exists() else {}).items() if v["class"] == "equivalent"
    }
    done = {i for i, status in latest.items() if not (rerun_survivors and status == "survived" and i not in equivalent)}
    deadline = time.monotonic() + 60 * budget_minutes if budget_minutes else None
    pending = [m for mutants in chosen.values() for m in mutants if m.id not in done]
    random.Random(seed).shuffle(pending)  # a run cut short by its budget is still a sample of every module
    if reverse:
        pending.reverse()
    print(f"{len(pending)} mutants to run ({len(done)} done before)", flush=True)
    for number, mutant in enumerate(pending, 1):
        if deadline is not None and time.monotonic() > deadline:
            print("budget used up; run again with the same --work to go on")
            break
        compile_time = 0 if caches.dependents(mutant.module) == () else 300
        timeout = 3 * times[mutant.module] + 60 + compile_time
        result = run_mutant(tree, mutant, caches, timeout)
        with results_file.open("a") as out:
            out.write(json.dumps(result, ensure_ascii=False) + "\n")
        print(
            f"[{number}/{len(pending)}] {result['status']:8} {result['seconds']:6.1f}s {mutant.describe()}", flush=True
        )


if __name__ == "__main__":
    sys.exit(main())

"""`mocap-studio average PATH`: templates and a JSON report for every technique group under PATH.

Groups run one at a time per worker (``archive/``): in this process, in ``--jobs N`` worker
processes, or on a dask cluster (``--scheduler``); each group's templates and record are written
as it finishes, and ``--resume`` keeps the groups whose record still matches.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..archive.engine_adapter import report_frame
from ..archive.executors import SerialExecutor, choose_executor
from ..archive.runner import ArchiveOptions, ArchiveRun, average_archive
from ..core.errors import MocapInputError
from ..core.metrics import format_table1
from ..core.parameters import AveragingParameters
from .parameter_options import add_parameter_options, parameters_from_args
from .progress import ProgressBar


def add_arguments(parser):
    parser.add_argument("path", help="a technique group folder, or any folder above groups")
    parser.add_argument("--out", default="templates", metavar="DIR",
                        help="where OUT/<group path>/template_la.bvh and template_na.bvh go (default: ./templates)")
    parser.add_argument("--report", metavar="FILE", help="write the JSON report here")
    parser.add_argument("--csv", action="store_true", help="also write the templates as CSV")
    parser.add_argument("--skip-bad-files", action="store_true",
                        help="average the readable recordings of a group that has unreadable or mismatched files "
                        "(by default such a group fails, so no template silently leaves a recording out)")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    add_archive_arguments(parser)
    add_parameter_options(parser)


def add_archive_arguments(parser):
    group = parser.add_argument_group("large archives")
    group.add_argument("--jobs", type=_positive, metavar="N",
                       help="average N groups at a time in worker processes (default: one per core; 1: in this process)")
    group.add_argument("--resume", action="store_true",
                       help="keep every group whose record in OUT still matches its recordings and parameters; "
                       "average the rest")
    group.add_argument("--scheduler", metavar="ADDRESS",
                       help="send the groups to this dask.distributed scheduler (tcp://host:8786), or 'local' for a "
                       "cluster of --jobs worker processes here; needs pip install \"mocap-studio[cluster]\"")


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a whole number expected, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"at least 1, got {value}")
    return value


def average_dataset(path: Path, parameters: AveragingParameters, *, skip_bad_files=False,
                    progress=None) -> tuple[list[dict], dict]:
    """Average every group in this process and write nothing: (group reports in order, timing)."""
    options = ArchiveOptions(parameters, out=None, skip_bad_files=skip_bad_files)
    run = average_archive(path, options, lambda tasks: SerialExecutor(), progress=progress)
    try:
        return [run.parts.part(index) for index in range(run.groups)], run.timing
    finally:
        run.close()


def run(args) -> int:
    path = Path(args.path)
    if not path.exists():
        raise MocapInputError("no such folder", path)
    if args.scheduler not in (None, "local") and args.jobs is not None:
        raise MocapInputError("--jobs is for this machine; with --scheduler ADDRESS the cluster's workers decide")
    parameters = parameters_from_args(args)
    out = Path(args.out)
    options = ArchiveOptions(parameters, out, csv=args.csv, skip_bad_files=args.skip_bad_files, resume=args.resume)
    run = ArchiveRun(path, options)
    bar = ProgressBar("averaging")

    def show(line):
        if not args.quiet:
            bar.close()
            print(line, flush=True)

    try:
        average_archive(path, options, lambda tasks: choose_executor(tasks, jobs=args.jobs, scheduler=args.scheduler),
                        on_line=show, progress=bar.update, run=run)
    except KeyboardInterrupt:
        bar.close()
        done = ", ".join(run.written) if run.written else "none"
        print(f"mocap-studio average: interrupted; groups finished and written: {done}", file=sys.stderr)
        run.close()
        return 130
    bar.close()
    try:
        return _finish(args, path, out, run)
    finally:
        run.close()


def _finish(args, path: Path, out: Path, run: ArchiveRun) -> int:
    timing, failed = run.timing, run.failed
    if args.report:
        run.parts.write_report(args.report, report_frame(str(path), run.options.parameters, timing))
    if not args.quiet:
        kept = f", {len(run.kept)} kept from the last run" if run.kept else ""
        print(f"averaged {run.groups - len(failed)} of {run.groups} groups in {timing['total_seconds']:.2f} s "
              f"({run.executor}{kept}); templates in {out}" + (f"; report {args.report}" if args.report else ""))
        print(format_table1(run.parts.summary(), with_paper=False))
    for g in failed:
        for e in g["errors"]:
            where = e["file"] + (f":{e['line']}" if e.get("line") else "") + ": " if e.get("file") else ""
            print(f"mocap-studio average: {g['path']}: {where}{e['message']}", file=sys.stderr)
    return 1 if failed else 0

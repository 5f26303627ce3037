"""`mocap-studio average PATH`: templates and a JSON report for every technique group under PATH.

Groups run one at a time per worker (``archive/``): in this process, in ``--jobs N`` worker
processes, or on a dask cluster (``--scheduler``); each group's templates and record are written
as it finishes, and ``--resume`` keeps the groups whose record still matches.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from functools import partial
from pathlib import Path

from ..archive.engine_adapter import FEEDBACK_AUTO, report_frame
from ..archive.executors import SerialExecutor
from ..archive.runner import ArchiveOptions, ArchiveRun, average_archive, choose_executor
from ..core.atomic import atomic_write_text
from ..core.dataset import OUTPUT_MARKER
from ..core.errors import MocapInputError, printable
from ..core.metrics import format_table1
from ..core.parameters import AveragingParameters
from .feedback_option import add_feedback_argument, feedback_from_args
from .parameter_options import add_parameter_options, parameters_from_args, parameters_over
from .progress import ProgressBar
from .session_option import add_session_option, session_to_follow


def add_arguments(parser):
    parser.add_argument("path", help="a technique group folder, or any folder above groups")
    parser.add_argument(
        "--out",
        default="templates",
        metavar="DIR",
        help="where OUT/<group path>/template_la.bvh, template_na.bvh (template_la_rot.bvh, "
        "template_na_rot.bvh) go (default: ./templates)",
    )
    parser.add_argument("--report", metavar="FILE", help="write the JSON report here")
    parser.add_argument("--csv", action="store_true", help="also write the templates as CSV")
    parser.add_argument(
        "--skip-bad-files",
        action="store_true",
        help="average the readable recordings of a group that has unreadable or mismatched files "
        "(by default such a group fails, so no template silently leaves a recording out)",
    )
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    add_feedback_argument(parser)
    add_archive_arguments(parser)
    add_session_option(parser)
    add_parameter_options(parser)


def add_archive_arguments(parser):
    group = parser.add_argument_group("large archives")
    group.add_argument(
        "--jobs",
        type=_positive,
        metavar="N",
        help="average N groups at a time in worker processes (default: one per core; 1: in this process)",
    )
    group.add_argument(
        "--resume",
        action="store_true",
        help="keep every group whose record in OUT still matches its recordings and parameters; average the rest",
    )
    group.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="send the groups to this dask.distributed scheduler (tcp://host:8786), or 'local' for a "
        'cluster of --jobs worker processes here; needs pip install "mocap-studio[cluster]"',
    )


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a whole number expected, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"at least 1, got {value}")
    return value


def average_dataset(
    path: Path,
    parameters: AveragingParameters,
    *,
    skip_bad_files=False,
    progress=None,
    feedback=FEEDBACK_AUTO,
    edits_of=None,
) -> tuple[list[dict], dict]:
    """Average every group in this process and write nothing: (group reports in order, timing);
    ``edits_of(group folder)``: the reviewer's edits of a group (ArchiveOptions)."""
    options = ArchiveOptions(parameters, out=None, skip_bad_files=skip_bad_files, feedback=feedback, edits_of=edits_of)
    run = average_archive(path, options, lambda tasks: SerialExecutor(), progress=progress)
    try:
        return [run.parts.part(index) for index in range(run.groups)], run.timing
    finally:
        run.close()


def run(args) -> int:
    path = Path(args.path)
    if not path.is_dir():
        raise MocapInputError("not a folder" if path.exists() else "no such folder", path)
    if args.scheduler not in (None, "local") and args.jobs is not None:
        raise MocapInputError("--jobs is for this machine; with --scheduler ADDRESS the cluster's workers decide")
    parameters = parameters_from_args(args)
    reviewed = session_to_follow(args, path, quiet=args.quiet)
    if reviewed is not None:
        parameters = parameters_over(reviewed.parameters, args)
    feedback = feedback_from_args(args, parameters)
    out = Path(args.out)
    prepare_outputs(out, args.report, path)
    options = ArchiveOptions(
        parameters,
        out,
        csv=args.csv,
        skip_bad_files=args.skip_bad_files,
        resume=args.resume,
        feedback=feedback,
        edits_of=None if reviewed is None else partial(reviewed.edits, root=path),
    )
    run = ArchiveRun(path, options)
    bar = ProgressBar("averaging")

    def show(line):
        if not args.quiet:
            bar.close()
            print(line, flush=True)

    def warn(group, text):
        if not args.quiet:
            bar.close()
            print(f"mocap-studio average: warning: {group}: {text}", file=sys.stderr)

    try:
        average_archive(
            path,
            options,
            lambda tasks: choose_executor(tasks, jobs=args.jobs, scheduler=args.scheduler),
            on_line=show,
            on_warning=warn,
            progress=bar.update,
            run=run,
        )
    except KeyboardInterrupt:
        bar.close()
        done = ", ".join(run.written) if run.written else "none"
        print(f"mocap-studio average: interrupted; groups finished and written: {done}", file=sys.stderr)
        run.close()
        return 130
    except OSError as exc:  # a group's template or record (the disk is full, read-only, ...)
        run.close()
        raise output_error(exc, out, run.written) from None
    finally:
        bar.close()
    try:
        return _finish(args, path, out, run)
    finally:
        run.close()


def _finish(args, path: Path, out: Path, run: ArchiveRun) -> int:
    timing, failed = run.timing, run.failed
    if args.report:
        try:
            run.parts.write_report(args.report, report_frame(path, run.options.parameters, timing))
        except OSError as exc:
            raise output_error(exc, Path(args.report), run.written) from None
    if not args.quiet:
        kept = f", {len(run.kept)} kept from the last run" if run.kept else ""
        print(
            f"averaged {run.groups - len(failed)} of {run.groups} groups in {timing['total_seconds']:.2f} s "
            f"({run.executor}{kept}); templates in {printable(out)}"
            + (f"; report {printable(args.report)}" if args.report else "")
        )
        print(format_table1(run.parts.summary(), with_paper=False))
    for g in failed:
        for e in g["errors"]:
            where = e["file"] + (f":{e['line']}" if e.get("line") else "") + ": " if e.get("file") else ""
            print(f"mocap-studio average: {g['path']}: {where}{e['message']}", file=sys.stderr)
    return 1 if failed else 0


# ---- the outputs: checked before averaging, one clear line when a write fails ----------------------


def prepare_outputs(out: Path, report: str | None, source: Path) -> None:
    """Fail at once, naming the path, when ``--out`` or ``--report`` cannot be written; and mark
    ``--out`` as templates, so that no later scan of a dataset holding it averages them again."""
    if out.resolve() == source.resolve() or out.resolve() in source.resolve().parents:
        raise MocapInputError(
            "is the dataset folder or above it: the templates would land among the recordings; "
            "give --out another folder",
            out,
        )
    marker = {"format": "mocap-studio-templates", "source": printable(source.resolve())}
    try:
        atomic_write_text(out / OUTPUT_MARKER, json.dumps(marker) + "\n")
    except OSError as exc:
        raise output_error(exc, out, []) from None
    if report is None:
        return
    target = Path(report)
    if target.is_dir():
        raise MocapInputError("is a folder: give a file name for the report", target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=target.parent).close()
    except OSError as exc:
        raise output_error(exc, target, []) from None


def output_error(exc: OSError, path: Path, finished: list[str]) -> MocapInputError:
    """One line: the path that could not be written, why, and the groups written before (kept)."""
    where = exc.filename if isinstance(exc.filename, str) else path
    kept = f"; the templates of {', '.join(finished)} were written and are kept" if finished else ""
    return MocapInputError(f"cannot write: {exc.strerror or exc}{kept}", where)

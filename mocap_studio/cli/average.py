"""`mocap-studio average PATH`: templates and a JSON report for every technique group under PATH."""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

from ..core.atomic import atomic_write_text
from ..core.bvh import write_bvh
from ..core.csvio import write_csv
from ..core.dataset import OUTPUT_MARKER, scan_dataset
from ..core.engine import average_group
from ..core.errors import MocapInputError, printable
from ..core.group_input import GroupInput
from ..core.methods import TEMPLATE_DECIMALS, template_file_name
from ..core.metrics import format_table1
from ..core.parameters import AveragingParameters
from ..core.report import build_report, failed_group_report, group_report, write_report
from .parameter_options import add_parameter_options, parameters_from_args
from .progress import ProgressBar


def add_arguments(parser):
    parser.add_argument("path", help="a technique group folder, or any folder above groups")
    parser.add_argument("--out", default="templates", metavar="DIR",
                        help="where OUT/<group path>/template_la.bvh, template_na.bvh (template_la_rot.bvh, "
                        "template_na_rot.bvh) go (default: ./templates)")
    parser.add_argument("--report", metavar="FILE", help="write the JSON report here")
    parser.add_argument("--csv", action="store_true", help="also write the templates as CSV")
    parser.add_argument("--skip-bad-files", action="store_true",
                        help="average the readable recordings of a group that has unreadable or mismatched files "
                        "(by default such a group fails, so no template silently leaves a recording out)")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    add_parameter_options(parser)


def average_dataset(path: Path, parameters: AveragingParameters, *, skip_bad_files=False,
                    on_group_done=None, progress=None, on_warning=None) -> tuple[list[dict], list, dict]:
    """Average every group; returns (group reports, results of the groups that worked, timing).
    ``on_warning(group, text)`` hears what the scan found (a duplicate recording, ...)."""
    if not path.is_dir():
        raise MocapInputError("not a folder", path)
    dataset = scan_dataset(path)
    if not dataset.groups:
        raise MocapInputError("no BVH recordings in this folder or below", path)
    reports, results = [], []
    started = time.perf_counter()
    for index, group in enumerate(dataset.groups):

        def step(done, total, message, _index=index, _path=group.path):
            if progress is not None:
                progress(_index + done / max(total, 1), len(dataset.groups), f"{_path}: {message}")

        for warning in group.warnings if on_warning is not None else ():
            on_warning(group.path, warning)

        try:
            result = average_group(_group_input(group, skip_bad_files), parameters, progress=step)
        except MocapInputError as exc:
            # the report is per group already: the message need not repeat the group's path
            message = exc.message if exc.file in (None, group.path) else exc.describe()
            errors = [] if skip_bad_files else [e.to_json() for e in group.errors]
            reports.append(failed_group_report(group, [*errors, {"file": None, "line": None, "message": message}]))
        else:
            reports.append(_with_scan_warnings(group_report(result), group))
            results.append(result)
            if on_group_done is not None:
                on_group_done(result)
        if progress is not None:
            progress(index + 1, len(dataset.groups), group.path)
    timing = {"total_seconds": time.perf_counter() - started, "groups": len(dataset.groups)}
    return reports, results, timing


def _with_scan_warnings(report: dict, group) -> dict:
    """The scan's warnings (a duplicate recording) in the report, as a failed group's has them."""
    return {**report, "warnings": [*group.warnings, *report["warnings"]]}


def _group_input(group, skip_bad_files: bool) -> GroupInput:
    if group.errors and not skip_bad_files:
        raise MocapInputError(f"{len(group.errors)} unreadable or mismatched file(s); fix them or use --skip-bad-files")
    return GroupInput.from_group(group)


def run(args) -> int:
    path = Path(args.path)
    if not path.is_dir():
        raise MocapInputError("not a folder" if path.exists() else "no such folder", path)
    parameters = parameters_from_args(args)
    out = Path(args.out)
    prepare_outputs(out, args.report, path)
    finished: list[str] = []

    def save_templates(result):
        try:
            write_templates(result, out / result.group_path, args.csv)
        except OSError as exc:
            raise output_error(exc, out / result.group_path, finished) from None
        finished.append(result.group_path)

    def warn(group, text):
        if not args.quiet:
            bar.close()
            print(f"mocap-studio average: warning: {group}: {text}", file=sys.stderr)

    bar = ProgressBar("averaging")
    try:
        reports, _, timing = average_dataset(
            path, parameters, skip_bad_files=args.skip_bad_files, on_group_done=save_templates,
            progress=bar.update, on_warning=warn,
        )
    except KeyboardInterrupt:
        bar.close()
        done = ", ".join(finished) if finished else "none"
        print(f"mocap-studio average: interrupted; groups finished and written: {done}", file=sys.stderr)
        return 130
    bar.close()
    report = build_report(printable(path), parameters, reports, timing)
    if args.report:
        try:
            write_report(report, args.report)
        except OSError as exc:
            raise output_error(exc, Path(args.report), finished) from None
    failed = [g for g in reports if g["errors"] and not g["channels"]]
    if not args.quiet:
        print(f"averaged {len(reports) - len(failed)} of {len(reports)} groups in {timing['total_seconds']:.2f} s; "
              f"templates in {printable(out)}" + (f"; report {printable(args.report)}" if args.report else ""))
        print(format_table1(report["summary"], with_paper=False))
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
        raise MocapInputError("is the dataset folder or above it: the templates would land among the recordings; "
                              "give --out another folder", out)  # fmt: skip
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


def write_templates(result, folder: Path, csv: bool) -> None:
    for method in result.methods:
        template = result.template(method)
        write_bvh(template, folder / template_file_name(method, "bvh"), precision=TEMPLATE_DECIMALS)
        if csv:
            write_csv(template, folder / template_file_name(method, "csv"), precision=TEMPLATE_DECIMALS)


def output_error(exc: OSError, path: Path, finished: list[str]) -> MocapInputError:
    """One line: the path that could not be written, why, and the groups written before (kept)."""
    where = exc.filename if isinstance(exc.filename, str) else path
    kept = f"; the templates of {', '.join(finished)} were written and are kept" if finished else ""
    return MocapInputError(f"cannot write: {exc.strerror or exc}{kept}", where)

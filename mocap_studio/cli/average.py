"""`mocap-studio average PATH`: templates and a JSON report for every technique group under PATH."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..core.bvh import write_bvh
from ..core.csvio import write_csv
from ..core.dataset import scan_dataset
from ..core.engine import average_group
from ..core.errors import MocapInputError
from ..core.group_input import GroupInput
from ..core.metrics import format_table1
from ..core.parameters import AveragingParameters
from ..core.report import build_report, failed_group_report, group_report, write_report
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
    add_parameter_options(parser)


def average_dataset(path: Path, parameters: AveragingParameters, *, skip_bad_files=False,
                    on_group_done=None, progress=None) -> tuple[list[dict], list, dict]:
    """Average every group; returns (group reports, results of the groups that worked, timing)."""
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

        try:
            result = average_group(_group_input(group, skip_bad_files), parameters, progress=step)
        except MocapInputError as exc:
            # the report is per group already: the message need not repeat the group's path
            message = exc.message if exc.file in (None, group.path) else exc.describe()
            errors = [] if skip_bad_files else [e.to_json() for e in group.errors]
            reports.append(failed_group_report(group, [*errors, {"file": None, "line": None, "message": message}]))
        else:
            reports.append(group_report(result))
            results.append(result)
            if on_group_done is not None:
                on_group_done(result)
        if progress is not None:
            progress(index + 1, len(dataset.groups), group.path)
    timing = {"total_seconds": time.perf_counter() - started, "groups": len(dataset.groups)}
    return reports, results, timing


def _group_input(group, skip_bad_files: bool) -> GroupInput:
    if group.errors and not skip_bad_files:
        raise MocapInputError(f"{len(group.errors)} unreadable or mismatched file(s); fix them or use --skip-bad-files")
    return GroupInput.from_group(group)


def run(args) -> int:
    path = Path(args.path)
    if not path.exists():
        raise MocapInputError("no such folder", path)
    parameters = parameters_from_args(args)
    out = Path(args.out)
    finished: list[str] = []

    def save_templates(result):
        folder = out / result.group_path
        for method in result.methods:
            template = result.template(method)
            write_bvh(template, folder / f"template_{method}.bvh")
            if args.csv:
                write_csv(template, folder / f"template_{method}.csv")
        finished.append(result.group_path)

    bar = ProgressBar("averaging")
    try:
        reports, _, timing = average_dataset(
            path, parameters, skip_bad_files=args.skip_bad_files, on_group_done=save_templates,
            progress=bar.update,
        )
    except KeyboardInterrupt:
        bar.close()
        done = ", ".join(finished) if finished else "none"
        print(f"mocap-studio average: interrupted; groups finished and written: {done}", file=sys.stderr)
        return 130
    bar.close()
    report = build_report(str(path), parameters, reports, timing)
    if args.report:
        write_report(report, args.report)
    failed = [g for g in reports if g["errors"] and not g["channels"]]
    if not args.quiet:
        print(f"averaged {len(reports) - len(failed)} of {len(reports)} groups in {timing['total_seconds']:.2f} s; "
              f"templates in {out}" + (f"; report {args.report}" if args.report else ""))
        print(format_table1(report["summary"], with_paper=False))
    for g in failed:
        for e in g["errors"]:
            where = e["file"] + (f":{e['line']}" if e.get("line") else "") + ": " if e.get("file") else ""
            print(f"mocap-studio average: {g['path']}: {where}{e['message']}", file=sys.stderr)
    return 1 if failed else 0

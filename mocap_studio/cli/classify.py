"""`mocap-studio classify --train PATH [--test PATH | --loo] [--method la|na] [--classes REGEX] [--json]`."""

from __future__ import annotations

import json
import sys

from ..core.errors import MocapInputError
from ..core.methods import METHODS
from ..recognition.classifier import (
    FEATURE_MODES,
    ClassifierOptions,
    Evaluation,
    TemplateCache,
    cross_set,
    leave_one_out,
    load_labelled_set,
)
from ..recognition.report import confusion_table


def add_arguments(parser):
    parser.add_argument("--train", required=True, metavar="PATH", help="folder whose technique groups are the classes")
    protocol = parser.add_mutually_exclusive_group(required=True)
    protocol.add_argument("--loo", action="store_true", help="leave-one-out within --train")
    protocol.add_argument("--test", metavar="PATH", help="classify every recording there whose group name is a class")
    parser.add_argument("--method", choices=METHODS, default="la", help="averaging that makes the templates (default la)")
    parser.add_argument("--classes", metavar="REGEX", default="", help="only groups whose folder name matches (re.search)")
    parser.add_argument(
        "--features", choices=tuple(FEATURE_MODES), default="paper",
        help="paper: the twelve angles as in the paper (default); improved: smoothed, centred angles plus their rates of change",
    )  # fmt: skip
    parser.add_argument("--window", type=int, metavar="FRAMES", help="Sakoe–Chiba band of the classifier's DTW")
    parser.add_argument("--json", action="store_true", help="print JSON instead of the table")


def options_from_args(args) -> ClassifierOptions:
    base = FEATURE_MODES[args.features]
    if args.window is not None and args.window < 0:
        raise MocapInputError(f"--window must be ≥ 0, got {args.window}")
    return ClassifierOptions(
        method=args.method,
        smoothing=base.smoothing,
        centred=base.centred,
        velocity_weight=base.velocity_weight,
        velocity_smoothing=base.velocity_smoothing,
        window=args.window,
    )


def _progress_printer():
    if not sys.stderr.isatty():
        return None

    def show(done, total, message):
        end = "\n" if done == total else ""
        print(f"\r  {done}/{total} {message[:60]:<60}", end=end, file=sys.stderr, flush=True)

    return show


def run(args) -> int:
    options = options_from_args(args)
    train = load_labelled_set(args.train, args.classes)
    cache = TemplateCache()
    if args.loo:
        evaluation = leave_one_out(train, options, cache=cache, progress=_progress_printer())
    else:
        test = load_labelled_set(args.test, args.classes)
        evaluation = cross_set(train, test, options, cache=cache, progress=_progress_printer())
    print(json.dumps(evaluation.to_json(), indent=2) if args.json else text_report(evaluation))
    return 0


def text_report(evaluation: Evaluation) -> str:
    if evaluation.protocol == "loo":
        title = f"Leave-one-out within {evaluation.train}"
    else:
        title = f"Templates from {evaluation.train} classify {evaluation.test}"
    lines = [
        title,
        f"  {evaluation.options.describe()}; {len(evaluation.items)} recordings, "
        f"{sum(i.correct for i in evaluation.items)} correct: accuracy {100 * evaluation.accuracy:.1f}%",
        "  rows: true class; columns: assigned class",
        "",
        confusion_table(evaluation.classes, evaluation.confusion),
    ]
    wrong = [i for i in evaluation.items if not i.correct]
    if wrong:
        lines += ["", "Misclassified:"]
        lines += [f"  {i.file}: {i.true} → {i.predicted}" for i in wrong]
    if evaluation.skipped:
        lines += ["", "Not used:"] + [f"  {s}" for s in evaluation.skipped]
    return "\n".join(lines)

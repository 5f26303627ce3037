"""`mocap-studio classify --train PATH (--loo | --loso | --test PATH) [--features …] [--templates …] …`."""

from __future__ import annotations

import json
import sys
from dataclasses import replace

from ..core.errors import MocapInputError
from ..core.methods import method_keys
from ..recognition.classifier import (
    FEATURE_SETS,
    TEMPLATE_MODES,
    ClassifierOptions,
    TemplateCache,
    cross_set,
    leave_one_out,
    leave_one_set_out,
    load_labelled_set,
    read_roles_file,
)
from ..recognition.report import text_report
from ..recognition.selection import choose_options, default_candidates, nested_leave_one_set_out

FEATURE_HELP = (
    "auto (default): the feature set and template mode that do best on --train alone, by leave-one-(set-)out "
    "(with --loso, chosen again for each held-out set on the others); paper: the paper's twelve leg angles (its "
    "protocol: --features paper --templates set); improved: those smoothed, centred and with their rates; "
    "legs: trunk, thigh and shin directions in the pelvis's heading frame; body: the whole body's directions "
    "and the pelvis's travel (for techniques that are not kicks)"
)


def add_arguments(parser):
    parser.add_argument("--train", required=True, metavar="PATH", help="folder whose technique groups are the classes")
    protocol = parser.add_mutually_exclusive_group(required=True)
    protocol.add_argument("--loo", action="store_true", help="leave-one-out within --train")
    protocol.add_argument("--loso", action="store_true", help="leave-one-set-out within --train (see --sets)")
    protocol.add_argument("--test", metavar="PATH", help="classify every recording there with the templates of --train")
    parser.add_argument(
        "--method", choices=method_keys(), default="la", help="averaging that makes the templates (default la)"
    )
    parser.add_argument("--features", choices=tuple(FEATURE_SETS) + ("auto",), default="auto", help=FEATURE_HELP)
    parser.add_argument(
        "--templates",
        choices=TEMPLATE_MODES,
        help="class: one template per class; set: one per class and set, nearest wins (the default with a named "
        "--features); knn: no averaging, the --k nearest training recordings vote; with --features auto, set "
        "and knn are both tried unless this is given",
    )
    parser.add_argument(
        "--k", type=int, default=1, metavar="N", help="neighbours that vote with --templates knn (default 1)"
    )
    parser.add_argument(
        "--sets",
        metavar="folder|none|REGEX",
        default="folder",
        help="what a recording's set is: the folders above its group (default), none, or the first group of a "
        r"regular expression searched in its path, e.g. '_([a-z-]+)_\d+\.bvh$' for Bandai Namco's styles",
    )
    parser.add_argument(
        "--roles", metavar="FILE", help='JSON naming body roles: {"roles": {"left_knee": "JointName", ...}}'
    )
    parser.add_argument(
        "--classes", metavar="REGEX", default="", help="only groups whose folder name matches (re.search)"
    )
    parser.add_argument("--window", type=int, metavar="FRAMES", help="Sakoe–Chiba band of the classifier's DTW")
    parser.add_argument("--json", action="store_true", help="print JSON instead of the table")


def options_from_args(args) -> ClassifierOptions:
    if args.window is not None and args.window < 0:
        raise MocapInputError(f"--window must be ≥ 0, got {args.window}")
    if args.k < 1:
        raise MocapInputError(f"--k must be ≥ 1, got {args.k}")
    base = FEATURE_SETS["paper" if args.features == "auto" else args.features]
    return replace(base, method=args.method, templates=args.templates or "set", k=args.k, window=args.window)


def _progress_printer():
    if not sys.stderr.isatty():
        return None

    def show(done, total, message):
        end = "\n" if done == total else ""
        print(f"\r  {done}/{total} {message[:60]:<60}", end=end, file=sys.stderr, flush=True)

    return show


def _candidates(args, options):
    modes = (args.templates,) if args.templates else ("set", "knn")
    return {
        name: replace(o, k=options.k, window=options.window)
        for name, o in default_candidates(args.method, modes).items()
    }


def _evaluate(args, train, options, roles, cache):
    steps = {"cache": cache, "progress": _progress_printer()}
    if args.loo:
        return leave_one_out(train, options, **steps)
    if args.loso:
        return leave_one_set_out(train, options, **steps)
    test = load_labelled_set(args.test, args.classes, roles=roles, sets=args.sets)
    return cross_set(train, test, options, **steps)


def run(args) -> int:
    options = options_from_args(args)
    roles = read_roles_file(args.roles) if args.roles else None
    train = load_labelled_set(args.train, args.classes, roles=roles, sets=args.sets)
    cache = TemplateCache(share_distances=args.features == "auto")
    selection, note = None, ""
    if args.features == "auto" and args.loso:  # each held-out set with settings chosen on the others
        evaluation = nested_leave_one_set_out(train, _candidates(args, options), cache=cache)
    else:
        if args.features == "auto":
            selection = choose_options(train, _candidates(args, options), cache=cache)
            options = selection.options
            if args.loo:
                note = (
                    "\n(these recordings chose the settings, so this accuracy is optimistic; --loso "
                    "chooses them on the other sets for each held-out set)"
                )
        evaluation = _evaluate(args, train, options, roles, cache)
    if args.json:
        data = evaluation.to_json()
        if selection is not None:
            data["selection"] = {
                "protocol": selection.protocol,
                "chosen": selection.chosen,
                "candidates": selection.table,
            }
        print(json.dumps(data, indent=2))
    else:
        print(text_report(evaluation) + ("\n\n" + selection.describe() if selection is not None else "") + note)
    return 0

"""`mocap-studio evaluate PATH|REPORT --figures DIR`: Table 1 beside the paper's, and Figs. 11–14."""

from __future__ import annotations

from pathlib import Path

from ..core.errors import MocapInputError
from ..core.figures import write_heatmaps
from ..core.metrics import format_table1
from ..core.report import read_report, summary
from ..core.results import AveragingParameters
from .average import average_dataset


def add_arguments(parser):
    parser.add_argument("source", help="a report JSON written by `average --report`, or a dataset folder "
                        "(averaged here with the paper's channels, both methods)")
    parser.add_argument("--figures", metavar="DIR", help="write the four techniques × channels heatmaps here")
    parser.add_argument("--channels", choices=("all", "paper16"), default="paper16",
                        help="channel set when SOURCE is a folder (default: paper16, as in the paper)")


def run(args) -> int:
    source = Path(args.source)
    if source.is_file():
        groups = read_report(source)["groups"]
    elif source.is_dir():
        groups, _, _ = average_dataset(source, AveragingParameters(channel_set=args.channels))
    else:
        raise MocapInputError("no such report or folder", source)
    averaged = [g for g in groups if g["channels"]]
    if not averaged:
        raise MocapInputError("nothing averaged to evaluate (every group failed)", source)
    cells = sum(len(g["channels"]) for g in averaged)
    print(f"Table 1 over {len(averaged)} techniques × channels = {cells} cells (paper's value in brackets)")
    print(format_table1(summary(averaged)))
    if args.figures:
        for path in write_heatmaps(averaged, args.figures):
            print(f"wrote {path}")
    return 0

"""`mocap-studio evaluate PATH|REPORT --figures DIR`: Table 1 beside the paper's, and Figs. 11–14;
the 3D measures per template (docs/method.md §13) and their techniques × joints heatmaps; and per
group the feedback on every repetition (ranking, the moments it departs, consistency)."""

from __future__ import annotations

from dataclasses import replace
from functools import partial
from pathlib import Path

from ..coaching.report_text import format_feedback
from ..core.errors import MocapInputError
from ..core.figures import write_heatmaps
from ..core.metrics import format_table1
from ..core.report import format_summary_3d, read_report, summary, summary_3d
from .average import average_dataset
from .feedback_option import NONE, add_feedback_argument, feedback_from_args
from .parameter_options import add_parameter_options, parameters_from_args
from .session_option import add_session_option, session_to_follow


def add_arguments(parser):
    parser.add_argument(
        "source",
        help="a report JSON written by `average --report`, or a dataset folder "
        "(averaged here with the paper's channels, both methods, and its review session's edits)",
    )
    parser.add_argument(
        "--figures",
        metavar="DIR",
        help="write the four techniques × channels heatmaps here, and "
        "techniques × joints heatmaps of the 3D position errors of every template",
    )
    add_feedback_argument(parser)
    # when SOURCE is a folder; its channels are the paper's by default, as Table 1 is
    add_parameter_options(parser, names=("channel_set",), defaults={"channel_set": "paper16"})
    add_session_option(parser)


def run(args) -> int:
    source = Path(args.source)
    if source.is_file():
        groups = read_report(source)["groups"]
    elif source.is_dir():
        parameters = parameters_from_args(args, names=("channel_set",))
        reviewed = session_to_follow(args, source)
        edits_of = None
        if reviewed is not None:  # the session's parameters on the channels Table 1 is made of
            parameters = replace(reviewed.parameters, channel_set=parameters.channel_set)
            edits_of = partial(reviewed.edits, root=source)
        feedback = feedback_from_args(args, parameters)
        groups, _ = average_dataset(source, parameters, feedback=feedback, edits_of=edits_of)
    else:
        raise MocapInputError("no such report or folder", source)
    averaged = [g for g in groups if g["channels"]]
    if not averaged:
        raise MocapInputError("nothing averaged to evaluate (every group failed)", source)
    cells = sum(len(g["channels"]) for g in averaged)
    print(f"Table 1 over {len(averaged)} techniques × channels = {cells} cells (paper's value in brackets)")
    print(format_table1(summary(averaged)))
    measured = summary_3d(averaged)
    if measured:
        joints = sum(len(g.get("joints", [])) for g in averaged)
        print(
            f"\n3D (docs/method.md §13) over {len(averaged)} techniques × joints = {joints} cells; MPJPE in the files' units "
            "(cm on the suit), geodesic in degrees; medoid: NA-rot's medoid recording as the template"
        )
        print(format_summary_3d(measured))
    if args.feedback != NONE:
        print("\nFeedback per repetition (docs/user-guide.md): scores in the files' units (cm on the suit)")
        for group in averaged:
            print(format_feedback(group["path"], group.get("feedback")))
    if args.figures:
        for path in write_heatmaps(averaged, args.figures):
            print(f"wrote {path}")
    return 0

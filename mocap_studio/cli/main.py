"""`mocap-studio`: the GUI with no sub-command, command-line jobs with one."""

from __future__ import annotations

import argparse
import importlib
import sys

from .. import __version__
from ..core.errors import MocapInputError
from ..kernels.blas_threads import one_blas_thread_for_the_process

# sub-command -> module under mocap_studio.cli with add_arguments(parser) and run(args) -> int
SUBCOMMANDS = {
    "info": ("info", "describe a recording or a dataset folder"),
    "demo-data": ("demo_data", "write the synthetic demo dataset with its ground truth"),
    "average": ("average", "average every technique group under a folder into templates"),
    "evaluate": ("evaluate", "Table 1 and the techniques × channels heatmaps from a report"),
    "classify": ("classify", "recognise techniques with a DTW classifier over templates"),
    "compare": ("compare", "compare a recording with a template, joint by joint"),
    "video": ("video", "render a group's sources and templates to MP4 or GIF"),
    "report": ("report", "the printable review report of a dataset (HTML or PDF)"),
    "progress": ("athlete_progress", "one athlete's progress across sessions, technique by technique (HTML)"),
    "split": ("split", "cut a continuous take into its repetitions, one BVH file each"),
}

NEVER_AVERAGE = ("info", "demo-data")  # sub-commands that start faster without loading the BLAS


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # bad arguments: one line, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="mocap-studio",
        description="Average repeated motion-capture recordings into full-body templates and review them.",
        epilog="Sub-commands: " + ", ".join(SUBCOMMANDS) + ". Without one, the review window opens.",
    )
    parser.add_argument("--version", action="version", version=f"mocap-studio {__version__}")
    parser.add_argument("path", nargs="?", help="dataset folder to open in the window")
    parser.add_argument("--demo", action="store_true", help="open the built-in demo dataset")
    parser.add_argument(
        "--smoke-test",
        metavar="OUT.png",
        help="open, average the first group, exercise LCAC and the viewer, save a screenshot, exit",
    )
    parser.add_argument(
        "--prepare-engine",
        action="store_true",
        help="compile (or load) the averaging kernels and exit; the packaging build ships what this compiles",
    )
    return parser


def build_subcommand_parser(name: str) -> tuple[argparse.ArgumentParser, object]:
    module_name, help_text = SUBCOMMANDS[name]
    module = importlib.import_module(f"{__package__}.{module_name}")
    parser = _Parser(prog=f"mocap-studio {name}", description=help_text)
    module.add_arguments(parser)
    return parser, module


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in NEVER_AVERAGE:
        # the pool is the parallelism, and only the main thread can say so (kernels/blas_threads.py)
        one_blas_thread_for_the_process()
    try:
        if argv and argv[0] in SUBCOMMANDS:
            parser, module = build_subcommand_parser(argv[0])
            args = parser.parse_args(argv[1:])
            return int(module.run(args) or 0)
        args = build_parser().parse_args(argv)
        if args.prepare_engine:
            from ..review.warm_up import warm_up_engine

            print(f"averaging engine ready in {warm_up_engine():.1f} s")
            return 0
        from ..gui.app import run_gui  # imported late: the core and the jobs never load Qt

        return run_gui(path=args.path, demo=args.demo, smoke_test=args.smoke_test)
    except MocapInputError as exc:
        print(f"mocap-studio: error: {exc.describe()}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mocap-studio: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and closed early: not an error of ours
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())

"""`--feedback auto|none|la|na|la-rot|na-rot`: which template `average` and `evaluate` give each
repetition's feedback against (``coaching.feedback``), checked before anything is averaged."""

from __future__ import annotations

from ..archive.engine_adapter import FEEDBACK_AUTO
from ..core.engine import methods_to_run
from ..core.errors import MocapInputError
from ..core.methods import method_keys, short_label
from ..core.parameters import AveragingParameters

NONE = "none"
CHOICES = (FEEDBACK_AUTO, NONE, *method_keys())


def add_feedback_argument(parser) -> None:
    parser.add_argument(
        "--feedback",
        default=FEEDBACK_AUTO,
        choices=CHOICES,
        metavar="|".join(CHOICES),
        help="the template every repetition's feedback (score, rank, the moments it departs, the group's "
        "consistency) is given against in the report: auto (NA-rot, or the best template computed), a method "
        "that is computed, or none (default: auto)",
    )


def feedback_from_args(args, parameters: AveragingParameters) -> str | None:
    """The archive's feedback option (None: none); a method the parameters do not compute is refused."""
    if args.feedback == NONE:
        return None
    if args.feedback != FEEDBACK_AUTO and args.feedback not in methods_to_run(parameters):
        computed = ", ".join(short_label(m) for m in methods_to_run(parameters))
        raise MocapInputError(
            f"--feedback {args.feedback}: the {short_label(args.feedback)} template is not computed "
            f"(computed: {computed}); add it to --methods"
        )
    return args.feedback

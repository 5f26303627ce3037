"""The one place the archive runner calls the engine and the report builder.

``average_one`` averages one loaded group with the CLI's policy for bad files and gives back what
the output step needs: the group's part of the JSON report (with the feedback per repetition,
``coaching.feedback``) and its templates. ``report_frame`` is the report's top level without its
groups. When the engine's API changes, only this module does.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..coaching.feedback import feedback_report
from ..core.dataset import TechniqueGroup
from ..core.edits import Edit
from ..core.engine import average_group
from ..core.errors import MocapInputError, printable
from ..core.group_input import GroupInput
from ..core.parameters import AveragingParameters
from ..core.recording import Recording
from ..core.report import build_report, failed_group_report, group_report

FEEDBACK_AUTO = "auto"  # NA-rot, or the best template the group measured in 3D


@dataclass
class GroupProduct:
    part: dict  # the group's entry in the report's "groups"
    templates: dict[str, Recording] = field(default_factory=dict)  # method -> template; empty if it failed

    @property
    def failed(self) -> bool:
        return not self.templates


def average_one(
    group: TechniqueGroup,
    parameters: AveragingParameters,
    *,
    skip_bad_files: bool,
    edits: Sequence[Edit] = (),
    progress=None,
    feedback: str | None = FEEDBACK_AUTO,
) -> GroupProduct:
    """Average a group with ``edits`` (the reviewer's); a user's mistake (bad file, too few
    recordings) becomes the part's errors. A group with unreadable or mismatched files fails
    unless ``skip_bad_files``, when they are left out (GroupInput names them in the warnings)."""
    try:
        if group.errors and not skip_bad_files:
            raise MocapInputError(
                f"{len(group.errors)} unreadable or mismatched file(s); fix them or use --skip-bad-files"
            )
        result = average_group(GroupInput.from_group(group), parameters, edits=edits, progress=progress)
    except MocapInputError as exc:
        # the report is per group already: the message need not repeat the group's path
        message = exc.message if exc.file in (None, group.path) else exc.describe()
        errors = [] if skip_bad_files else [e.to_json() for e in group.errors]
        return GroupProduct(failed_group_report(group, [*errors, {"file": None, "line": None, "message": message}]))
    part = group_report(result)
    part["warnings"] = [*group.warnings, *part["warnings"]]  # the scan's (a duplicate), as a failed group has them
    if feedback is not None:
        part["feedback"] = feedback_report(result, None if feedback == FEEDBACK_AUTO else feedback)
    return GroupProduct(part, {method: result.template(method) for method in result.methods})


def report_frame(root: Path, parameters: AveragingParameters, timing: dict) -> dict:
    """The report without its groups: every top-level key in order, "groups" empty."""
    return build_report(printable(root), parameters, [], timing)

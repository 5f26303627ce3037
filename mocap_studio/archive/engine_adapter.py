"""The one place the archive runner calls the engine and the report builder.

``average_one`` averages one loaded group with the CLI's policy for bad files and gives back what
the output step needs: the group's part of the JSON report and its templates. ``report_frame`` is
the report's top level without its groups. When the engine's API changes, only this module does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..core.dataset import TechniqueGroup
from ..core.engine import average_group
from ..core.errors import MocapInputError
from ..core.recording import Recording
from ..core.report import build_report, failed_group_report, group_report
from ..core.results import AveragingParameters



@dataclass
class GroupProduct:
    part: dict  # the group's entry in the report's "groups"
    templates: dict[str, Recording] = field(default_factory=dict)  # method -> template; empty if it failed

    @property
    def failed(self) -> bool:
        return not self.templates


def average_one(group: TechniqueGroup, parameters: AveragingParameters, *, skip_bad_files: bool,
                progress=None) -> GroupProduct:
    """Average a group; a user's mistake (bad file, too few recordings) becomes the part's errors."""
    file_errors = [e.to_json() for e in group.errors]
    try:
        if file_errors and not skip_bad_files:
            raise MocapInputError(
                f"{len(file_errors)} unreadable or mismatched file(s); fix them or use --skip-bad-files"
            )
        if skip_bad_files and file_errors:
            group.errors = []
            group.warnings += [f"left out: {e['file']}: {e['message']}" for e in file_errors]
        result = average_group(group, parameters, progress=progress)
    except MocapInputError as exc:
        # the report is per group already: the message need not repeat the group's path
        message = exc.message if exc.file in (None, group.path) else exc.describe()
        errors = file_errors if not skip_bad_files else []
        errors.append({"file": None, "line": None, "message": message})
        return GroupProduct(part=failed_group_report(group, errors))
    return GroupProduct(part=group_report(result), templates={m: result.template(m) for m in result.methods})


def report_frame(root: str, parameters: AveragingParameters, timing: dict) -> dict:
    """The report without its groups: every top-level key in order, "groups" empty."""
    method = "both" if len(parameters.methods) > 1 else parameters.methods[0]
    return build_report(root, method, parameters.channel_set, [], timing)

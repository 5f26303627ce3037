"""The template a recording of a recognition run is shown beside, and what to call the two.

The classifier's own templates carry only the feature joints; beside a recording the whole body
is shown, so the class's complete template is averaged from the same members: in leave-one-out
the recording's own class without the recording, otherwise the class's training recordings.
Templates are kept by (method, members), so showing another recording of the same cell again
averages nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.recording import Recording
from .classifier import RecognitionRun, full_template


@dataclass(frozen=True)
class ComparisonPair:
    template: Recording
    recording: Recording
    template_name: str  # e.g. "mae_geri_left LA template (9 recordings without it)"
    recording_name: str  # the recording's file, relative to its set
    method: str


class ComparisonTemplates:
    """Complete class templates by (method, members), built on demand."""

    def __init__(self):
        self._templates: dict[tuple, Recording] = {}

    def __len__(self) -> int:
        return len(self._templates)

    def pair(self, run: RecognitionRun, file: str, label: str) -> ComparisonPair:
        """Recording ``file`` of ``run`` beside the complete template of class ``label``."""
        item = run.item(file)
        method = run.evaluation.method
        members = run.template_members(file, label)
        key = (method, tuple(m.identity for m in members))
        if key not in self._templates:
            self._templates[key] = full_template(members, method, label)
        without = " without it" if run.test is None and label == item.label else ""
        name = f"{label} {method.upper()} template ({len(members)} recordings{without})"
        return ComparisonPair(self._templates[key], item.recording, name, file, method)

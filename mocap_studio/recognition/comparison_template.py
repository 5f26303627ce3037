"""The template a recording of a recognition run (or a dropped recording) is shown beside, and
what to call the two.

The classifier's own templates carry only the feature joints; beside a recording the whole body
is shown, so the class's complete template is averaged from the same members: in leave-one-out
the recording's own class without the recording, otherwise the members of the class's template
nearest to the recording. For heading-frame features the members are turned to face one way
first, as the classifier's templates were, and so is the recording shown beside them. Templates are kept by (method, base, members), so
showing another recording of the same cell again averages nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.recording import Recording
from .classifier import RecognitionRun, full_template
from .facing import face_forward
from .feature_sets import BASES
from .labelled import LabelledRecording
from .roles import RoleMap


@dataclass(frozen=True)
class ComparisonPair:
    template: Recording
    recording: Recording
    template_name: str  # e.g. "mae_geri_left LA template (9 recordings without it)"
    recording_name: str  # the recording's file, relative to its set
    method: str


class ComparisonTemplates:
    """Complete class templates by (method, base, members), built on demand."""

    def __init__(self):
        self._templates: dict[tuple, Recording] = {}

    def __len__(self) -> int:
        return len(self._templates)

    def pair(self, run: RecognitionRun, file: str, label: str) -> ComparisonPair:
        """Recording ``file`` of ``run`` beside the complete template of class ``label``."""
        item = run.item(file)
        without = run.test is None and label == item.label
        options = run.evaluation.options
        members = run.template_members(file, label)
        return self.beside(item.recording, file, members, label, options.method, options.base, without, item.roles)

    def beside(
        self,
        recording: Recording,
        recording_name: str,
        members: list[LabelledRecording],
        label: str,
        method: str,
        base: str,
        without: bool = False,
        roles: RoleMap | None = None,
    ) -> ComparisonPair:
        """``recording`` beside the complete template of class ``label`` averaged from
        ``members`` (``without``: the recording's own class, made without it). For heading-frame
        features the recording is turned as the members were (its ``roles`` say where its hips
        are), so the two face one way and the hips' heading is no deviation."""
        if roles is not None and not BASES[base].rigid_invariant:
            recording = face_forward(recording, roles)
        key = (method, base, tuple((m.identity, tuple(sorted(m.roles.joints.items()))) for m in members))
        if key not in self._templates:
            self._templates[key] = full_template(members, method, label, base=base)
        if len(members) == 1:
            name = f"{label}: the recording {members[0].file}"
        else:
            name = f"{label} {method.upper()} template ({len(members)} recordings{' without it' if without else ''})"
        return ComparisonPair(self._templates[key], recording, name, recording_name, method)

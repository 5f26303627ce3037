"""The DTW template classifier (docs/method.md §10, paper §3.5, and what makes it hold up): the API the CLI
and the GUI use.

A class is a technique group's folder name. Its template(s) are averaged recordings (a method of
the engine, ``core/methods``) turned into features through forward kinematics
and body roles; a recording goes to the class whose nearest template has the smallest DTWn to it
(symmetric2, Euclidean local cost over the feature vector).

Pieces, one module each: roles of any skeleton (:mod:`.roles`), what is measured
(:mod:`.feature_sets`, :mod:`.features`, :mod:`.heading`), how (:mod:`.options`), labelled data
and its sets (:mod:`.labelled`), templates (:mod:`.templates`), decisions and their evaluation
(:mod:`.evaluation`), the protocols and a trained :class:`Recogniser` (:mod:`.protocols`).

The paper's protocol is :data:`PAPER_OPTIONS` (``--features paper --method la``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..core.engine import average_group
from ..core.errors import MocapInputError
from ..core.recording import Recording
from ..core.results import AveragingParameters
from .evaluation import ClassifiedItem, Decision, Evaluation
from .facing import face_forward
from .feature_sets import BASES
from .labelled import LabelledRecording, LabelledSet, load_labelled_set
from .options import (
    FEATURE_SETS,
    IMPROVED_OPTIONS,
    PAPER_OPTIONS,
    TEMPLATE_MODES,
    ClassifierOptions,
    feature_set,
    sequence_features,
    with_method,
)
from .protocols import (
    PROTOCOLS,
    ClassificationCancelled,
    Recogniser,
    cross_set,
    leave_one_out,
    leave_one_set_out,
)
from .roles import RoleOverrides, read_roles_file
from .templates import Template, TemplateCache

FEATURE_MODES = FEATURE_SETS  # the name the GUI knows them by
__all__ = [
    "FEATURE_MODES",
    "FEATURE_SETS",
    "IMPROVED_OPTIONS",
    "PAPER_OPTIONS",
    "PROTOCOLS",
    "TEMPLATE_MODES",
    "ClassificationCancelled",
    "ClassifiedItem",
    "ClassifierOptions",
    "Decision",
    "Evaluation",
    "LabelledRecording",
    "LabelledSet",
    "Recogniser",
    "RecognitionRun",
    "RoleOverrides",
    "Template",
    "TemplateCache",
    "cross_set",
    "feature_set",
    "full_template",
    "leave_one_out",
    "leave_one_set_out",
    "load_labelled_set",
    "read_roles_file",
    "run_recognition",
    "sequence_features",
    "with_method",
]


@dataclass
class RecognitionRun:
    """An evaluation with the sets it came from, so that any item can be shown beside a template."""

    evaluation: Evaluation
    train: LabelledSet
    test: LabelledSet | None = None

    def item(self, file: str) -> LabelledRecording:
        source = self.train if self.test is None else self.test
        for item in source.items:
            if item.file == file:
                return item
        raise KeyError(file)

    def _classified(self, file: str) -> ClassifiedItem | None:
        for item in self.evaluation.items + self.evaluation.absent:
            if item.file == file:
                return item
        return None

    def template_members(self, file: str, label: str) -> list[LabelledRecording]:
        """The training recordings of ``label``'s template nearest to ``file`` when it was
        classified: in leave-one-out, made without it."""
        classified = self._classified(file)
        if classified is not None and label in classified.templates:
            return list(classified.templates[label].members)
        members = self.train.of_class(label)
        if self.test is None:
            members = [m for m in members if m.file != file]
        return members


def run_recognition(
    train_root,
    *,
    test_root=None,
    protocol: str | None = None,
    classes: str = "",
    options: ClassifierOptions = PAPER_OPTIONS,
    roles: RoleOverrides | str | Path | None = None,
    sets: str | None = None,
    cache: TemplateCache | None = None,
    progress=None,
    cancel=None,
) -> RecognitionRun:
    """Leave-one-out within ``train_root`` (or leave-one-set-out with ``protocol="loso"``) when
    ``test_root`` is None, else cross-set. ``roles``: a roles file or its contents."""
    if isinstance(roles, (str, Path)):
        roles = read_roles_file(roles)
    protocol = protocol or ("loo" if test_root is None else "cross-set")
    if protocol not in PROTOCOLS:
        raise MocapInputError(f"unknown protocol {protocol!r}; choose from {', '.join(PROTOCOLS)}")
    if (protocol == "cross-set") != (test_root is not None):
        raise MocapInputError("the cross-set protocol, and only it, needs a test folder")
    train = load_labelled_set(train_root, classes, roles=roles, sets=sets)
    steps = {"cache": cache, "progress": progress, "cancel": cancel}
    if protocol == "loo":
        return RecognitionRun(leave_one_out(train, options, **steps), train)
    if protocol == "loso":
        return RecognitionRun(leave_one_set_out(train, options, **steps), train)
    test = load_labelled_set(test_root, classes, roles=roles, sets=sets)
    return RecognitionRun(cross_set(train, test, options, **steps), train, test)


def full_template(members: list[LabelledRecording], method: str, label: str, base: str = "angles") -> Recording:
    """The complete template (every joint) of a class, for showing beside a recording; the
    classifier's own templates carry only the joints of the features. One recording is its own
    template; recordings of heading-frame features are turned to face one way first."""
    if not members:
        raise MocapInputError(f"class {label!r} has no recording to make a template from")
    if len(members) == 1:
        return members[0].recording
    recordings = [m.recording for m in members]
    if not BASES[base].rigid_invariant:
        recordings = [face_forward(m.recording, m.roles) for m in members]
    result = average_group(recordings, AveragingParameters(methods=(method,)), group_path=label, templates_only=True)
    return result.template(method)

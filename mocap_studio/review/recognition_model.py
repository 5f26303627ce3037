"""The Recognition page's model: the classifier's settings, its last run, a single recording's
verdict, the cell of the confusion matrix looked at, and what goes to the Compare page.

Everything computed is ``mocap_studio.recognition``'s (``settings`` runs a classification and
classifies a file, ``comparison_template`` and ``compare_scene`` make the pair the Compare page
shows, ``role_editing`` the roles editor's model); this model keeps the state, starts that work in
its ``Background`` and takes the answers. A classification (a run or one recording) makes it
``busy``; building a pair or reading the training skeleton does not. The training templates are
kept across runs (``template_cache``), so a second run or a dropped file averages nothing again.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from enum import StrEnum
from pathlib import Path

from ..recognition.classifier import RecognitionRun
from ..recognition.compare_scene import CompareScene
from ..recognition.comparison_template import ComparisonPair, ComparisonTemplates
from ..recognition.evaluation import ClassifiedItem
from ..recognition.role_editing import RoleEditing
from ..recognition.settings import Recognisers, RecognitionSettings, Verdict
from ..recognition.templates import TemplateCache
from .background import Background, RunNow, Ticket
from .evented import EventedModel, choose

log = logging.getLogger(__name__)
STATUS_REASONS = 2  # skipped files named in the status (all of them in its detail)
ShowPair = Callable[[ComparisonPair, CompareScene], None]


class Beside(StrEnum):
    """Which class's template a recording of the matrix goes beside."""

    TRUE = "true"  # its own class's
    PREDICTED = "predicted"  # the class it was taken for


@dataclass(eq=False)
class RecognitionModel(EventedModel):
    BY_IDENTITY = ("run", "verdict", "role_editing")
    settings: RecognitionSettings = field(default_factory=lambda: RecognitionSettings(train=""))
    run: RecognitionRun | None = None  # the last classification of a training (and test) set
    verdict: Verdict | None = None  # the last single recording classified
    cell: tuple[str, str] | None = None  # (true class, assigned class) looked at in the matrix
    beside: Beside = Beside.TRUE
    busy: bool = False  # a classification is on
    progress: tuple[int, int, str] = (0, 0, "")  # of the classification on: done, total (0: unknown), what
    status: str = ""
    status_detail: str = ""  # all of what the status says in short
    role_editing: RoleEditing | None = None  # the training skeleton's roles, to edit
    folder: Path | None = None  # where the file dialogs start: the open dataset

    def __post_init__(self):
        self.template_cache = TemplateCache()  # used in the background only, one job at a time
        self.recognisers = Recognisers(self.template_cache)
        self.comparisons = ComparisonTemplates()  # the complete templates shown beside a recording
        self._run_settings: RecognitionSettings | None = None  # what ``run`` was made with
        self._background: Background = RunNow()
        self._classifying: list[Ticket] = []
        self._show_pair: ShowPair | None = None

    def set_background(self, background: Background) -> None:
        self._background = background

    def show_pairs_with(self, show: ShowPair | None) -> None:
        """Where a recording beside its template goes (the workspace: its Compare page)."""
        self._show_pair = show

    def open_dataset(self, root: Path | None) -> None:
        """The open dataset becomes the training set (and the folder the dialogs start in)."""
        self._set("folder", Path(root) if root else None)
        if root:
            self.set_settings(replace(self.settings, train=str(root)))

    # ----- commands -------------------------------------------------------------------------------
    def set_settings(self, settings: RecognitionSettings) -> None:
        if not isinstance(settings, RecognitionSettings):
            raise TypeError(f"recognition settings expected, got {type(settings).__name__}")
        self._set("settings", settings)

    def run_classification(self) -> None:
        """Classify with the settings (the training set, and the test set for cross-set)."""
        if self.busy:
            return
        settings = self.settings
        if settings.problem():
            self._say(settings.problem())
            return
        cache = self.template_cache

        def finished(outcome) -> None:
            self._run_settings, run = outcome
            self._set("run", run)
            self._set("cell", None)
            self._say_skipped(run.evaluation.skipped)

        self._classify(
            lambda progress, cancel: (settings, settings.run(cache, progress, cancel)),
            f"Classifying ({settings.options().describe()})…",
            "classify",
            finished,
        )

    def classify_file(self, path: str | Path) -> None:
        """Rank the training set's classes for one recording (the current settings' templates)."""
        if self.busy:
            self._say("Wait for the current classification to finish (or cancel it).")
            return
        settings, run, run_settings, recognisers = self.settings, self.run, self._run_settings, self.recognisers
        self._classify(
            lambda progress, cancel: recognisers.classify_file(path, settings, run, run_settings, progress, cancel),
            f"Classifying {Path(path).name}…",
            "classify the recording",
            lambda verdict: self._set("verdict", verdict),
        )

    def cancel(self) -> None:
        for ticket in self._classifying:
            ticket.cancel()
            self._say("Cancelling…")

    def select_cell(self, true: str, predicted: str) -> None:
        """Look at the recordings of class ``true`` assigned to class ``predicted``."""
        if self.run is not None:
            self._set("cell", (true, predicted))

    def set_beside(self, beside: Beside) -> None:
        self._set("beside", choose(Beside, beside, "beside"))

    def compare_item(self, item: ClassifiedItem) -> None:
        """A recording of the run beside the template of its class or of the one it was taken for."""
        run, comparisons = self.run, self.comparisons
        label = item.true if self.beside is Beside.TRUE else item.predicted
        self._compare(lambda: comparisons.pair(run, item.file, label), f"{item.file} beside the {label} template")

    def compare_verdict(self, label: str | None = None) -> None:
        """The last single recording beside the nearest template of ``label`` (None: the winner's)."""
        verdict = self.verdict
        if verdict is None:
            return
        label = label or verdict.decision.predicted
        members = list(verdict.decision.templates[label].members)
        options, comparisons = verdict.options, self.comparisons
        self._compare(
            lambda: comparisons.beside(
                verdict.recording, verdict.name, members, label, options.method, options.base, roles=verdict.roles
            ),
            f"{verdict.name} beside the {label} template",
        )

    def edit_roles(self) -> None:
        """Read the training set's first skeleton (in the background) and edit its roles."""
        train, roles = self.settings.train.strip(), self.settings.roles.strip()
        if not train:
            self._say("Choose a training set first: its skeleton's roles are edited.")
            return
        self._say("Reading the training skeleton…")
        self._background.start(
            lambda progress, cancel: RoleEditing.of_training_set(train, roles or None),
            finished=lambda editing: (self._say(""), self._set("role_editing", editing)),
            failed=lambda message, details: self._failed("read the training skeleton", message, details),
        )

    def use_roles_file(self, path: str | Path) -> None:
        self.set_settings(replace(self.settings, roles=str(path)))
        self._say(f"Roles from {path} are used from the next classification on.")

    # ----- the background work --------------------------------------------------------------------
    def _classify(self, work, message: str, what: str, finished: Callable[[object], None]) -> None:
        self._say(message)
        self._set("progress", (0, 0, ""))

        def answered(then: Callable[[], None]) -> None:
            self._classifying = [t for t in self._classifying if t.open]
            then()
            self._set("busy", bool(self._classifying))

        ticket = self._background.start(
            work,
            finished=lambda outcome: answered(lambda: (self._say(""), finished(outcome))),
            failed=lambda message, details: answered(lambda: self._failed(what, message, details)),
            cancelled=lambda: answered(lambda: self._say("Cancelled; the previous result is kept.")),
            progress=lambda done, total, text: self._set("progress", (done, total, text)),
        )
        if ticket.open:
            self._classifying.append(ticket)
        self._set("busy", bool(self._classifying))

    def _compare(self, make_pair: Callable[[], ComparisonPair], what: str) -> None:
        if self._show_pair is None:
            self._say("No Compare view to show the comparison in.")
            return

        def pair_and_align(progress, cancel):
            pair = make_pair()
            return pair, CompareScene.build(pair.template, pair.recording)

        def finished(outcome) -> None:
            self._say("")
            self._show_pair(*outcome)

        self._say(f"Building the template to show {what}…")
        self._background.start(
            pair_and_align,
            finished=finished,
            failed=lambda message, details: self._failed("build the template", message, details),
        )

    def _failed(self, what: str, message: str, details: str) -> None:
        if details:
            log.error("recognition job failed:\n%s", details)  # a bug, not the user's input
        self._say(f"Could not {what}: {message}", message)

    def _say(self, status: str, detail: str = "") -> None:
        self._set("status", status)
        self._set("status_detail", detail)

    def _say_skipped(self, skipped: list[str]) -> None:
        if skipped:
            more = f" (and {len(skipped) - STATUS_REASONS} more)" if len(skipped) > STATUS_REASONS else ""
            shown = "; ".join(s[:160] for s in skipped[:STATUS_REASONS])
            self._say(f"Not used: {shown}{more}", "\n".join(skipped))

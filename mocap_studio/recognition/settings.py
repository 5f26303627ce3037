"""What the Recognition tab asks for, Qt-free: the form's settings, a run from them, and a single
recording (dropped on the tab or opened) classified against the current training set.

The tab only fills a :class:`RecognitionSettings` from its widgets and hands it to a worker job;
everything here runs on that job's thread. :class:`Recognisers` keeps the trained recogniser of
the last settings, so a second dropped file against the same training set averages nothing (and
a leave-one-out run's full templates, kept in the shared :class:`TemplateCache`, serve the first).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..core.bvh import read_bvh
from ..core.errors import MocapInputError
from ..core.recording import Recording
from .classifier import RecognitionRun, run_recognition
from .evaluation import Decision
from .labelled import load_labelled_set
from .options import ClassifierOptions, feature_set
from .protocols import Recogniser
from .roles import RoleMap, RoleOverrides, read_roles_file, resolve_roles
from .templates import TemplateCache

PROTOCOL_NAMES = {"loo": "leave-one-out", "cross-set": "cross-set", "loso": "leave-one-set-out"}


@dataclass(frozen=True)
class RecognitionSettings:
    train: str
    test: str = ""
    protocol: str = "loo"  # see protocols.PROTOCOLS
    features: str = "paper"  # a name of options.FEATURE_SETS
    method: str = "la"
    templates: str = "set"
    k: int = 1
    sets: str = "folder"  # labelled.set_namer's rule
    classes: str = ""  # regular expression on group names
    roles: str = ""  # a roles file; "" = the built-in namings

    def problem(self) -> str | None:
        """What the user must fill in before a run, or None."""
        if not self.train.strip():
            return "Choose a training set first."
        if self.protocol == "cross-set" and not self.test.strip():
            return "Choose a test set for the cross-set protocol."
        return None

    def options(self) -> ClassifierOptions:
        return feature_set(self.features, method=self.method, templates=self.templates, k=self.k)

    def role_overrides(self) -> RoleOverrides | None:
        return read_roles_file(self.roles) if self.roles.strip() else None

    def run(self, cache: TemplateCache | None = None, progress=None, cancel=None) -> RecognitionRun:
        problem = self.problem()
        if problem:
            raise MocapInputError(problem)
        test = self.test.strip() if self.protocol == "cross-set" else None
        return run_recognition(
            self.train.strip(),
            test_root=test,
            protocol=self.protocol,
            classes=self.classes,
            options=self.options(),
            roles=self.role_overrides(),
            sets=self.sets or None,
            cache=cache,
            progress=progress,
            cancel=cancel,
        )

    @property
    def training_key(self) -> tuple:
        """What the templates of the training set depend on (not the protocol nor the test set)."""
        return (
            str(Path(self.train.strip()).resolve()),
            self.classes,
            self.sets,
            _file_stamp(self.roles),
            self.options(),
        )

    def same_training(self, run: RecognitionRun | None, settings: RecognitionSettings | None) -> bool:
        """Whether ``run`` (made with ``settings``) loaded the training set these settings ask for."""
        return run is not None and settings is not None and settings.training_key == self.training_key


def _file_stamp(path: str) -> tuple:
    """A file by name and version: a roles file saved again under the same name is another file."""
    if not path.strip():
        return ()
    try:
        info = Path(path).stat()
    except OSError:
        return (path,)
    return (str(Path(path).resolve()), info.st_mtime_ns, info.st_size)


@dataclass
class Verdict:
    """A single recording classified: its decision and what it was classified with."""

    path: Path
    recording: Recording
    decision: Decision
    options: ClassifierOptions
    classes: list[str]  # the classes of the training set
    in_training: bool = False  # the file is one of the training recordings (its own nearest template)
    roles: RoleMap | None = None  # the recording's, as it was measured

    @property
    def name(self) -> str:
        return self.path.name

    def rows(self) -> list[tuple[str, float, str]]:
        """(class, DTWn of its nearest template, that template's name), nearest first."""
        return [(label, distance, self.decision.templates[label].name) for label, distance in self.decision.ranking]


class Recognisers:
    """The recogniser of the last training settings (only one is kept: it holds templates)."""

    def __init__(self, cache: TemplateCache):
        self.cache = cache
        self._key: tuple | None = None
        self._recogniser: Recogniser | None = None

    def forget(self) -> None:
        self._key, self._recogniser = None, None

    def get(
        self,
        settings: RecognitionSettings,
        run: RecognitionRun | None = None,
        run_settings=None,
        progress=None,
        cancel=None,
    ) -> Recogniser:
        """Trained on ``run``'s training set when it is the one ``settings`` ask for, else loaded."""
        if self._key != settings.training_key:
            self.forget()
            if settings.same_training(run, run_settings):
                train = run.train
            else:
                if not settings.train.strip():
                    raise MocapInputError(
                        "Choose a training set first: a recording is classified against its templates."
                    )
                train = load_labelled_set(
                    settings.train.strip(),
                    settings.classes,
                    roles=settings.role_overrides(),
                    sets=settings.sets or None,
                )
            options = settings.options()
            self._recogniser = Recogniser(train, options, cache=self.cache, progress=progress, cancel=cancel)
            self._key = settings.training_key
        return self._recogniser

    def classify_file(
        self, path, settings: RecognitionSettings, run=None, run_settings=None, progress=None, cancel=None
    ) -> Verdict:
        """Read ``path`` and rank the training set's classes for it."""
        recording = read_bvh(path)
        recogniser = self.get(settings, run, run_settings, progress, cancel)
        decision = recogniser.classify(recording)
        in_training = str(Path(path).resolve()) in {item.identity for item in recogniser.train.items}
        roles = resolve_roles(recording.skeleton, recogniser.train.roles, recording.source)
        return Verdict(
            Path(path), recording, decision, recogniser.options, list(recogniser.classes), in_training, roles
        )

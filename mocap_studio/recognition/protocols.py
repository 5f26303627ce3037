"""Evaluation protocols (docs/method.md §10 and beyond) and a trained recogniser for single recordings.

- leave-one-out: every recording against the templates of all classes, the template(s) it was
  part of rebuilt without it;
- cross-set: templates from one folder classify every recording of another;
- leave-one-set-out: for each set (session, style), templates from all the other sets classify
  its recordings: nothing of the held-out set is seen, as for a new session.

In each, a recording whose class has no template among the training data is reported apart
(``Evaluation.absent``) and not counted, and every template that is a single recording is named
in ``Evaluation.notes``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..core.errors import MocapInputError
from ..core.recording import Recording
from .evaluation import ClassifiedItem, Decision, DistanceMemo, Evaluation, decide
from .feature_sets import BASES
from .labelled import LabelledRecording, LabelledSet, Measured
from .options import PAPER_OPTIONS, ClassifierOptions
from .roles import RoleOverrides, resolve_roles
from .templates import Template, TemplateCache, Unit, template_units

ProgressCallback = Callable[[int, int, str], None]
CancelCheck = Callable[[], bool]
PROTOCOLS = ("loo", "cross-set", "loso")


class ClassificationCancelled(Exception):
    """The user stopped a run; nothing of it is kept."""


class _Steps:
    """Progress and cancellation between templates and between classified recordings."""

    def __init__(self, total: int, progress: ProgressCallback | None, cancel: CancelCheck | None):
        self.total, self.done, self.progress, self.cancel = total, 0, progress, cancel
        self.check()

    def check(self):
        if self.cancel is not None and self.cancel():
            raise ClassificationCancelled()

    def step(self, message: str):
        self.done += 1
        if self.progress is not None:
            self.progress(self.done, self.total, message)
        self.check()


class _Builder:
    """Templates of units through the cache, noting every one that is a single recording."""

    def __init__(self, options: ClassifierOptions, cache: TemplateCache | None):
        self.options = options
        self.cache = cache if cache is not None else TemplateCache()
        self.notes: dict[str, None] = {}  # ordered set
        self.memo = DistanceMemo(self.cache.distances)

    def template(self, unit: Unit) -> Template:
        template = self.cache.get(unit.label, unit.set, list(unit.members), self.options.method, self.options.base)
        if template.single and self.options.templates != "knn":
            where = f" in {template.set}" if template.set not in (None, ".") else ""
            self.notes[f"{template.label}{where}: one recording ({template.members[0].file}), its own template"] = None
        return template

    def templates(self, units: list[Unit], steps: _Steps) -> dict[Unit, Template]:
        out = {}
        for unit in units:
            out[unit] = self.template(unit)
            steps.step(f"template {out[unit].name}")
        return out


def usable_items(data: LabelledSet, options: ClassifierOptions) -> tuple[list[LabelledRecording], list[str]]:
    """The recordings with the roles the features need; none at all is an error naming why."""
    items, reasons = data.usable(options)
    if not items:
        more = f" (and {len(reasons) - 1} more like it)" if len(reasons) > 1 else ""
        raise MocapInputError(f"no usable recordings: {reasons[0]}{more}", data.root)
    return items, reasons


@dataclass
class _Fold:
    """Templates trained on ``units`` classify ``test``; ``leave_out``: a tested recording's own
    templates are rebuilt without it (leave-one-out). A named fold is reported in ``folds``."""

    units: list[Unit]
    test: list[LabelledRecording]
    name: str | None = None
    leave_out: bool = False


def _evaluate(protocol: str, folds: list[_Fold], options, cache, progress, cancel, **where) -> Evaluation:
    """The one loop of every protocol: per fold its templates, then its recordings against them."""
    steps = _Steps(sum(len(fold.units) + len(fold.test) for fold in folds), progress, cancel)
    builder = _Builder(options, cache)
    classes = sorted({unit.label for fold in folds for unit in fold.units})
    evaluation = Evaluation(protocol, options, classes, [], **where)
    for fold in folds:
        full = builder.templates(fold.units, steps)
        counted, absent = len(evaluation.items), len(evaluation.absent)
        for item in fold.test:
            templates = templates_without(item, fold.units, full, builder) if fold.leave_out else list(full.values())
            _classify(item, templates, builder, evaluation, steps)
        if fold.name is not None:
            fold_items = evaluation.items[counted:]
            evaluation.folds.append(
                {
                    "set": fold.name,
                    "recordings": len(fold_items),
                    "correct": sum(i.correct for i in fold_items),
                    "absent": len(evaluation.absent) - absent,
                }
            )
    evaluation.notes = list(builder.notes)
    return evaluation


def _classify(
    item: LabelledRecording, templates: list[Template], builder: _Builder, evaluation: Evaluation, steps: _Steps
):
    options = builder.options
    result = ClassifiedItem.of(item, decide(item.features(options), templates, options, builder.memo))
    if item.label in {t.label for t in templates}:
        evaluation.items.append(result)
    else:
        evaluation.absent.append(result)
    steps.step(f"{item.file} → {result.predicted}")


def leave_one_out(
    data: LabelledSet,
    options: ClassifierOptions = PAPER_OPTIONS,
    *,
    cache: TemplateCache | None = None,
    progress: ProgressCallback | None = None,
    cancel: CancelCheck | None = None,
) -> Evaluation:
    """Each recording against every template, the ones it was part of rebuilt without it."""
    items, reasons = usable_items(data, options)
    fold = _Fold(template_units(items, options.templates, options.base), items, leave_out=True)
    return _evaluate(
        "loo", [fold], options, cache, progress, cancel, train=str(data.root), skipped=data.skipped + reasons
    )


def templates_without(item, units, full: dict, builder) -> list:
    """Every template of ``full``, those ``item`` was part of rebuilt without it (one fold)."""
    templates = []
    for unit in units:
        if item not in unit.members:
            templates.append(full[unit])
        elif (rest := unit.without(item)) is not None:
            templates.append(builder.template(rest))
    return templates


def cross_set(
    train: LabelledSet,
    test: LabelledSet,
    options: ClassifierOptions = PAPER_OPTIONS,
    *,
    cache: TemplateCache | None = None,
    progress: ProgressCallback | None = None,
    cancel: CancelCheck | None = None,
) -> Evaluation:
    """Templates from ``train`` classify every recording of ``test``."""
    train_items, train_reasons = usable_items(train, options)
    test_items, test_reasons = usable_items(test, options)
    fold = _Fold(template_units(train_items, options.templates, options.base), test_items)
    skipped = train.skipped + train_reasons + test.skipped + test_reasons
    return _evaluate(
        "cross-set",
        [fold],
        options,
        cache,
        progress,
        cancel,
        train=str(train.root),
        test=str(test.root),
        skipped=skipped,
    )


def leave_one_set_out(
    data: LabelledSet,
    options: ClassifierOptions = PAPER_OPTIONS,
    *,
    cache: TemplateCache | None = None,
    progress: ProgressCallback | None = None,
    cancel: CancelCheck | None = None,
) -> Evaluation:
    """For each set, templates from every other set classify its recordings."""
    items, reasons = usable_items(data, options)
    sets = sorted({item.set for item in items})
    if len(sets) < 2:
        raise MocapInputError(
            f"leave-one-set-out needs recordings in at least two sets, found {len(sets)} ({', '.join(sets)}); "
            f"say how to find the sets with --sets",
            data.root,
        )
    folds = [
        _Fold(
            template_units([i for i in items if i.set != held_out], options.templates, options.base),
            [i for i in items if i.set == held_out],
            name=held_out,
        )
        for held_out in sets
    ]
    return _evaluate(
        "loso", folds, options, cache, progress, cancel, train=str(data.root), skipped=data.skipped + reasons
    )


class Recogniser:
    """Templates made once from a training set; any recording (any skeleton with the roles) is
    then classified against them, with the ranking of classes — what the GUI asks for a dropped
    file."""

    def __init__(
        self,
        train: LabelledSet,
        options: ClassifierOptions = PAPER_OPTIONS,
        *,
        cache: TemplateCache | None = None,
        progress: ProgressCallback | None = None,
        cancel: CancelCheck | None = None,
    ):
        self.train, self.options = train, options
        items, self.skipped = usable_items(train, options)
        units = template_units(items, options.templates, options.base)
        builder = _Builder(options, cache)
        self.templates = list(builder.templates(units, _Steps(len(units), progress, cancel)).values())
        self.notes = list(builder.notes)
        self.classes = sorted({t.label for t in self.templates})

    def classify(self, recording: Recording, roles: RoleOverrides | None = None) -> Decision:
        """Rank the classes for one recording; its roles are read with ``roles`` (default: the
        training set's roles file)."""
        overrides = roles if roles is not None else self.train.roles
        measured = Measured(recording, resolve_roles(recording.skeleton, overrides, recording.source))
        spec = BASES[self.options.base]
        measured.roles.require(spec.roles, spec.purpose, recording.source)
        return decide(measured.features(self.options), self.templates, self.options)

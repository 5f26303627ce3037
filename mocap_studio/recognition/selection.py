"""Choose the classifier's settings from the training data alone.

Settings tuned on the data they are then measured on give optimistic figures. This procedure
looks only at the training set: it evaluates every candidate by leave-one-set-out when the
training data holds two or more sets (an unseen set is what the classifier will meet), else by
leave-one-out, and keeps the candidate with the highest accuracy; among equals, the one whose
recordings lie clearest of the other classes: the largest geometric mean, over the recordings,
of the *own-class margin* d(nearest other class) / d(own class) (above 1 when right, below when
wrong, so a near miss and a near win both count for what they are).

A figure measured on the data the settings were chosen on is optimistic; measured on a set
that took no part in choosing them it is not. :func:`nested_leave_one_set_out` gives the second
kind without a test folder: each held-out set is classified with the settings chosen on the
others.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from ..core.errors import MocapInputError
from .evaluation import ClassifiedItem, Evaluation
from .labelled import LabelledSet
from .options import FEATURE_SETS, ClassifierOptions, feature_set
from .protocols import cross_set, leave_one_out, leave_one_set_out
from .templates import TemplateCache


def own_class_margin(item: ClassifiedItem) -> float:
    """d(nearest other class) / d(own class); inf when there is no other class or own is 0."""
    own = item.distances[item.true]
    others = [d for c, d in item.distances.items() if c != item.true]
    if not others or own <= 0:
        return math.inf
    return min(others) / own


def separation(evaluation: Evaluation) -> float:
    """Geometric mean of the own-class margins of the counted recordings."""
    logs = [math.log(m) for m in map(own_class_margin, evaluation.items) if math.isfinite(m)]
    return math.exp(sum(logs) / len(logs)) if logs else math.inf


@dataclass
class Selection:
    chosen: str
    options: ClassifierOptions
    protocol: str  # how the candidates were judged: "loo" or "loso"
    table: list[dict] = field(default_factory=list)  # per candidate: name, accuracy, separation

    def describe(self) -> str:
        rows = [
            f"  {r['name']:<10} accuracy {100 * r['accuracy']:5.1f}%  separation {r['separation']:.3f}"
            for r in self.table
        ]
        return "\n".join([f"settings chosen by {self.protocol} on the training data: {self.chosen}"] + rows)


def default_candidates(
    method: str = "la", modes=("set", "knn"), methods: tuple[str, ...] | None = None
) -> dict[str, ClassifierOptions]:
    """Every named feature set with averaged templates (one per class and set) made by ``method``
    (or by each of ``methods``), and with the nearest recording instead: "body", "body/knn", or
    with several methods "body/la", "body/na-rot", …, "body/knn" (the nearest recording needs no
    method)."""
    methods = tuple(methods) if methods else (method,)
    out = {}
    for name in FEATURE_SETS:
        for mode in modes:
            if mode == "knn":
                out[f"{name}/knn"] = feature_set(name, method=methods[0], templates="knn")
                continue
            for m in methods:
                label = "/".join(
                    part for part in (name, None if mode == "set" else mode, m if len(methods) > 1 else None) if part
                )
                out[label] = feature_set(name, method=m, templates=mode)
    return out


def judging_protocol(train: LabelledSet) -> str:
    """Leave-one-set-out when a class of ``train`` spans two sets (an unseen set is what the
    classifier will meet), else leave-one-out."""
    sets_of_class: dict[str, set] = {}
    for item in train.items:
        sets_of_class.setdefault(item.label, set()).add(item.set)
    return "loso" if any(len(s) > 1 for s in sets_of_class.values()) else "loo"


def choose_options(
    train: LabelledSet,
    candidates: dict[str, ClassifierOptions] | None = None,
    *,
    cache: TemplateCache | None = None,
) -> Selection:
    """The best of ``candidates`` (default: :func:`default_candidates`) judged on ``train`` only."""
    candidates = candidates or default_candidates()
    cache = cache if cache is not None else TemplateCache(share_distances=True)
    protocol = judging_protocol(train)
    run = leave_one_set_out if protocol == "loso" else leave_one_out
    table = []
    for name, options in candidates.items():
        evaluation = run(train, options, cache=cache)
        table.append({"name": name, "accuracy": evaluation.accuracy, "separation": separation(evaluation)})
    best = max(table, key=lambda r: (r["accuracy"], r["separation"]))
    return Selection(best["name"], candidates[best["name"]], protocol, table)


def nested_leave_one_set_out(
    data: LabelledSet,
    candidates: dict[str, ClassifierOptions] | None = None,
    *,
    cache: TemplateCache | None = None,
) -> Evaluation:
    """Leave-one-set-out in which each held-out set is classified with the settings that
    :func:`choose_options` picks on the other sets alone: the held-out set plays no part in
    choosing them, so the accuracy is that of the whole procedure on an unseen set. The
    evaluation's ``folds`` name each fold's choice; its ``options`` are the most chosen ones."""
    candidates = candidates or default_candidates()
    cache = cache if cache is not None else TemplateCache(share_distances=True)
    sets = data.sets
    if len(sets) < 2:
        raise MocapInputError(
            f"choosing settings per held-out set needs at least two sets, found {len(sets)}", data.root
        )
    folds, items, absent, notes = [], [], [], {}
    for held_out in sets:
        train = LabelledSet(data.root, data.classes, [i for i in data.items if i.set != held_out], roles=data.roles)
        test = LabelledSet(data.root, data.classes, [i for i in data.items if i.set == held_out], roles=data.roles)
        selection = choose_options(train, candidates, cache=cache)
        fold = cross_set(train, test, selection.options, cache=cache)
        items += fold.items
        absent += fold.absent
        notes.update(dict.fromkeys(fold.notes))
        folds.append(
            {
                "set": held_out,
                "chosen": selection.chosen,
                "by": selection.protocol,
                "recordings": len(fold.items),
                "correct": sum(i.correct for i in fold.items),
                "absent": len(fold.absent),
            }
        )
    most = Counter(f["chosen"] for f in folds).most_common(1)[0][0]
    classes = sorted({i.true for i in items} | {i.predicted for i in items})
    evaluation = Evaluation("loso", candidates[most], classes, items, train=str(data.root), skipped=list(data.skipped))
    evaluation.absent, evaluation.notes, evaluation.folds = absent, list(notes), folds
    return evaluation

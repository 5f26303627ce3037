"""Choose the classifier's settings from the training data alone.

Settings tuned on the data they are then measured on give optimistic figures. This procedure
looks only at the training set: it evaluates every candidate by leave-one-set-out when the
training data holds two or more sets (an unseen set is what the classifier will meet), else by
leave-one-out, and keeps the candidate with the highest accuracy; among equals, the one whose
recordings lie clearest of the other classes: the largest geometric mean, over the recordings,
of the *own-class margin* d(nearest other class) / d(own class) (above 1 when right, below when
wrong, so a near miss and a near win both count for what they are).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .evaluation import ClassifiedItem, Evaluation
from .labelled import LabelledSet
from .options import FEATURE_SETS, ClassifierOptions, feature_set
from .protocols import leave_one_out, leave_one_set_out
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
        rows = [f"  {r['name']:<10} accuracy {100 * r['accuracy']:5.1f}%  separation {r['separation']:.3f}" for r in self.table]
        return "\n".join([f"settings chosen by {self.protocol} on the training data: {self.chosen}"] + rows)


def default_candidates(method: str = "la", modes=("set", "knn")) -> dict[str, ClassifierOptions]:
    """Every named feature set, with averaged templates (one per class and set) and with the
    nearest recording instead: "body", "body/knn", …"""
    out = {}
    for name in FEATURE_SETS:
        for mode in modes:
            out[name if mode == "set" else f"{name}/{mode}"] = feature_set(name, method=method, templates=mode)
    return out


def choose_options(
    train: LabelledSet,
    candidates: dict[str, ClassifierOptions] | None = None,
    *,
    cache: TemplateCache | None = None,
) -> Selection:
    """The best of ``candidates`` (default: :func:`default_candidates`) judged on ``train`` only."""
    candidates = candidates or default_candidates()
    cache = cache if cache is not None else TemplateCache()
    sets_of_class: dict[str, set] = {}
    for item in train.items:
        sets_of_class.setdefault(item.label, set()).add(item.set)
    protocol = "loso" if any(len(s) > 1 for s in sets_of_class.values()) else "loo"
    run = leave_one_set_out if protocol == "loso" else leave_one_out
    table = []
    for name, options in candidates.items():
        evaluation = run(train, options, cache=cache)
        table.append({"name": name, "accuracy": evaluation.accuracy, "separation": separation(evaluation)})
    best = max(table, key=lambda r: (r["accuracy"], r["separation"]))
    return Selection(best["name"], candidates[best["name"]], protocol, table)

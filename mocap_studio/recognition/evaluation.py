"""Decisions and their evaluation: nearest template, margins, confusion, classes absent from training.

A decision ranks the classes by the DTWn of their nearest template (several per class in ``set``
mode; every training recording in ``knn`` mode, where the k nearest vote). Its *margin* is the
second-best class's distance over the winner's: 1.0 is a coin toss, 2.0 means the runner-up is
twice as far. A recording whose class has no template in training cannot be right or wrong; it is
reported apart (``absent``), with the class it was taken for, and not counted in the accuracy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .options import ClassifierOptions, sequence_distance
from .templates import Template


@dataclass
class Decision:
    predicted: str
    distances: dict[str, float]  # class -> DTWn of its nearest template
    templates: dict[str, Template]  # class -> that template
    votes: dict[str, int] | None = None  # knn: votes among the k nearest

    @property
    def ranking(self) -> list[tuple[str, float]]:
        """Classes from the nearest to the farthest (the winner first in knn mode)."""
        order = sorted(self.distances, key=lambda c: (c != self.predicted, self.distances[c], c))
        return [(c, self.distances[c]) for c in order]

    @property
    def margin(self) -> float:
        """Second-best class distance / the winner's; inf with one class or a zero distance."""
        others = [d for c, d in self.distances.items() if c != self.predicted]
        best = self.distances[self.predicted]
        if not others or best <= 0:
            return math.inf
        return min(others) / best


class DistanceMemo:
    """DTWn of sequence pairs already compared (DTW symmetric2 is symmetric): in leave-one-set-out
    with the nearest recordings every pair comes up twice, and runs that share a
    :class:`~.templates.TemplateCache` (the settings chosen fold by fold) share its ``distances``."""

    def __init__(self, store: dict | None = None):
        self._distances: dict[tuple, tuple[float, object, object]] = store if store is not None else {}

    def distance(self, x: np.ndarray, y: np.ndarray, options: ClassifierOptions) -> float:
        pair = (id(x), id(y)) if id(x) < id(y) else (id(y), id(x))
        key = pair + (options.window,)
        if key not in self._distances:  # the arrays are kept with it, so their ids stay theirs
            self._distances[key] = (sequence_distance(x, y, options), x, y)
        return self._distances[key][0]


def decide(
    features, templates: list[Template], options: ClassifierOptions, memo: DistanceMemo | None = None
) -> Decision:
    distances: dict[str, float] = {}
    nearest: dict[str, Template] = {}
    scored = []
    for template in templates:
        other = template.features(options)
        d = memo.distance(features, other, options) if memo is not None else sequence_distance(features, other, options)
        scored.append((d, template.label))
        if template.label not in distances or d < distances[template.label]:
            distances[template.label], nearest[template.label] = d, template
    votes = None
    if options.templates == "knn":
        votes = {}
        for _distance, label in sorted(scored)[: options.k]:
            votes[label] = votes.get(label, 0) + 1
        predicted = min(votes, key=lambda c: (-votes[c], distances[c], c))
    else:
        predicted = min(distances, key=lambda c: (distances[c], c))
    return Decision(predicted, distances, nearest, votes)


@dataclass
class ClassifiedItem:
    file: str
    true: str
    predicted: str
    distances: dict[str, float]  # class -> DTWn to its nearest template
    set: str = "."
    margin: float = math.inf
    nearest: dict[str, str] = field(default_factory=dict)  # class -> the template's name
    templates: dict[str, Template] = field(default_factory=dict, repr=False)

    @classmethod
    def of(cls, item, decision: Decision) -> ClassifiedItem:
        return cls(
            item.file,
            item.label,
            decision.predicted,
            dict(decision.distances),
            set=item.set,
            margin=decision.margin,
            nearest={c: t.name for c, t in decision.templates.items()},
            templates=dict(decision.templates),
        )

    @property
    def correct(self) -> bool:
        return self.true == self.predicted

    def to_json(self) -> dict:
        return {
            "file": self.file,
            "set": self.set,
            "true": self.true,
            "predicted": self.predicted,
            "margin": None if math.isinf(self.margin) else self.margin,
            "template": self.nearest.get(self.predicted, ""),
            "distances": dict(self.distances),
        }


@dataclass
class Evaluation:
    protocol: str  # "loo" | "cross-set" | "loso"
    options: ClassifierOptions
    classes: list[str]  # classes with templates in training
    items: list[ClassifiedItem]  # recordings of those classes: what the accuracy counts
    train: str = ""
    test: str = ""
    skipped: list[str] = field(default_factory=list)
    absent: list[ClassifiedItem] = field(default_factory=list)  # their class had no template
    notes: list[str] = field(default_factory=list)  # single-recording templates, splits, …
    folds: list[dict] = field(default_factory=list)  # leave-one-set-out: per held-out set

    @property
    def method(self) -> str:
        return self.options.method

    @property
    def confusion(self) -> np.ndarray:
        """Rows: true class; columns: predicted class (the paper's Table 2)."""
        index = {c: i for i, c in enumerate(self.classes)}
        out = np.zeros((len(self.classes), len(self.classes)), dtype=np.int64)
        for item in self.items:
            out[index[item.true], index[item.predicted]] += 1
        return out

    @property
    def accuracy(self) -> float:
        return sum(item.correct for item in self.items) / len(self.items) if self.items else float("nan")

    @property
    def margins(self) -> np.ndarray:
        return np.array([item.margin for item in self.items], dtype=float)

    def margin_summary(self) -> dict:
        """Median and smallest margin of the right decisions, and the margins of the wrong ones."""
        right = np.array([i.margin for i in self.items if i.correct], dtype=float)
        wrong = [i.margin for i in self.items if not i.correct]
        finite = right[np.isfinite(right)]
        return {
            "median_correct": float(np.median(finite)) if finite.size else None,
            "min_correct": float(finite.min()) if finite.size else None,
            "wrong": [float(m) for m in wrong],
        }

    def items_in_cell(self, true: str, predicted: str) -> list[ClassifiedItem]:
        return [item for item in self.items if item.true == true and item.predicted == predicted]

    def to_json(self) -> dict:
        return {
            "protocol": self.protocol,
            "method": self.method,
            "features": self.options.features,
            "templates": self.options.templates,
            "classes": list(self.classes),
            "accuracy": self.accuracy,
            "confusion": self.confusion.tolist(),
            "margins": self.margin_summary(),
            "items": [item.to_json() for item in self.items],
            "absent": [item.to_json() for item in self.absent],
            "notes": list(self.notes),
            "folds": list(self.folds),
            "options": self.options.to_json(),
            "train": self.train,
            "test": self.test,
            "skipped": list(self.skipped),
        }

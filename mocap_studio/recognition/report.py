"""Text reports of an evaluation: the confusion matrix laid out as the paper's Table 2 (rows true,
columns assigned), margins, recordings of classes absent from training, and notes."""

from __future__ import annotations

import math

import numpy as np

from .evaluation import ClassifiedItem, Evaluation

LEAST_CONFIDENT = 3  # right decisions listed with the smallest margins


def class_caption(label: str) -> tuple[str, str]:
    """Two header lines: 'mae_geri_left' -> ('mae geri', 'left'), as the paper wraps its columns."""
    words = label.replace("_", " ").split()
    if len(words) <= 1:
        return (label, "")
    return (" ".join(words[:-1]), words[-1])


def confusion_table(classes: list[str], confusion: np.ndarray) -> str:
    """Zero cells are left blank, as in the paper."""
    row_names = [label.replace("_", " ") for label in classes]
    first = max(len(n) for n in row_names) + 2
    captions = [class_caption(label) for label in classes]
    width = max(6, *(len(part) for caption in captions for part in caption)) + 2
    header1 = " " * first + "".join(c[0].rjust(width) for c in captions)
    header2 = " " * first + "".join(c[1].rjust(width) for c in captions)
    lines = [header1.rstrip(), header2.rstrip()]
    for name, row in zip(row_names, confusion):
        cells = "".join((str(int(v)) if v else "").rjust(width) for v in row)
        lines.append((name.ljust(first) + cells).rstrip())
    return "\n".join(lines)


def _margin(value: float) -> str:
    return "∞" if math.isinf(value) else f"{value:.2f}"


def _title(evaluation: Evaluation) -> str:
    if evaluation.protocol == "loo":
        return f"Leave-one-out within {evaluation.train}"
    if evaluation.protocol == "loso":
        return f"Leave-one-set-out within {evaluation.train}"
    return f"Templates from {evaluation.train} classify {evaluation.test}"


def _decision_line(item: ClassifiedItem) -> str:
    return f"  {item.file}: {item.true} → {item.predicted} (margin {_margin(item.margin)}; {item.nearest.get(item.predicted, '')})"


def _margin_lines(evaluation: Evaluation) -> list[str]:
    summary = evaluation.margin_summary()
    if summary["median_correct"] is None:
        return []
    lines = [
        "",
        f"Margins (second-best class distance / the chosen class's): right decisions median "
        f"{summary['median_correct']:.2f}, smallest {summary['min_correct']:.2f}",
    ]
    right = sorted((i for i in evaluation.items if i.correct), key=lambda i: i.margin)[:LEAST_CONFIDENT]
    lines += [f"  least sure: {i.file} → {i.predicted} (margin {_margin(i.margin)})" for i in right]
    return lines


def text_report(evaluation: Evaluation) -> str:
    counted = len(evaluation.items)
    correct = sum(i.correct for i in evaluation.items)
    lines = [
        _title(evaluation),
        f"  {evaluation.options.describe()}",
        f"  {counted} recordings, {correct} correct: accuracy {100 * evaluation.accuracy:.1f}%",
        "  rows: true class; columns: assigned class",
        "",
        confusion_table(evaluation.classes, evaluation.confusion),
    ]
    if evaluation.folds:
        lines += ["", "Per held-out set:"]
        lines += [
            f"  {f['set']}: {f['correct']}/{f['recordings']}"
            + (f" ({f['absent']} of absent classes)" if f["absent"] else "")
            + (f"; settings {f['chosen']}, chosen by {f['by']} on the other sets" if "chosen" in f else "")
            for f in evaluation.folds
        ]
    wrong = [i for i in evaluation.items if not i.correct]
    if wrong:
        lines += ["", "Misclassified:"] + [_decision_line(i) for i in wrong]
    lines += _margin_lines(evaluation)
    if evaluation.absent:
        lines += ["", "Not counted: their class has no template in the training data"]
        lines += [f"  {i.file} ({i.true}): nearest class {i.predicted}" for i in evaluation.absent]
    if evaluation.notes:
        lines += ["", "Notes:"] + [f"  {n}" for n in evaluation.notes]
    if evaluation.skipped:
        lines += ["", "Not used:"] + [f"  {s}" for s in evaluation.skipped]
    return "\n".join(lines)

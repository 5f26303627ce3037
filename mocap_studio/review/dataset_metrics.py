"""Metrics over a whole dataset: the techniques × channels matrices (Figs. 11–14) and Table 1."""

from __future__ import annotations

import math

import numpy as np

from ..core.methods import METHODS
from ..core.metrics import table1
from ..core.results import GroupResult


def metric_matrix(results: dict[str, GroupResult], metric: str, method: str) -> tuple[list[str], list[str], np.ndarray]:
    """Techniques × channels of one metric ("rmsd" | "dtwn") and method over the averaged groups
    (``results``: group path -> result, in tree order); NaN where a group lacks the channel."""
    rows, channels = [], []
    for group_path, result in results.items():
        if method not in result.metrics:
            continue
        rows.append(group_path)
        channels.extend(c for c in result.channels if c not in channels)
    matrix = np.full((len(rows), len(channels)), np.nan)
    column = {c: j for j, c in enumerate(channels)}
    for i, group_path in enumerate(rows):
        for channel, metrics in results[group_path].metrics[method].items():
            matrix[i, column[channel]] = getattr(metrics, metric)
    return rows, channels, matrix


def dataset_table1(results: dict[str, GroupResult]) -> dict[str, dict | None]:
    """Table 1 over every averaged group × channel cell."""
    cells = {}
    for metric in ("rmsd", "dtwn"):
        for method in METHODS:
            _, _, matrix = metric_matrix(results, metric, method)
            cells[f"{metric}_{method}"] = [v for v in matrix.ravel() if math.isfinite(v)]
    return table1(cells)

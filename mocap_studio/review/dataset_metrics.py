"""Metrics over a whole dataset: the techniques × channels matrices (Figs. 11–14) and Table 1, and
the techniques × joints matrices of the 3D measures (docs/method.md §13) with their summary."""

from __future__ import annotations

import math

import numpy as np

from ..core import report
from ..core.methods import paper_methods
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
    """Table 1 over every averaged group × channel cell (the paper's methods)."""
    cells = {}
    for metric in ("rmsd", "dtwn"):
        for method in paper_methods():
            _, _, matrix = metric_matrix(results, metric, method)
            cells[f"{metric}_{method}"] = [v for v in matrix.ravel() if math.isfinite(v)]
    return table1(cells)


def _joint_reports(results: dict[str, GroupResult]) -> list[dict]:
    return [
        {"path": path, "channels": r.channels, "joints": report.joints_report(r), "errors_3d": report.measured_3d(r)}
        for path, r in results.items()
    ]


def joint_matrix(
    results: dict[str, GroupResult], template: str, figure: str
) -> tuple[list[str], list[str], np.ndarray]:
    """Techniques × joints of one 3D figure (``report.FIGURES_3D``: "mpjpe_aligned", ...) of one
    template ("la", ..., "na-rot", "medoid") as edited; NaN where a group did not measure it."""
    return report.joint_matrix(_joint_reports(results), template, figure)


def dataset_summary_3d(results: dict[str, GroupResult]) -> dict[str, dict[str, dict | None]]:
    """Per template and 3D figure, Table 1's statistics over every technique × joint cell."""
    return report.summary_3d(_joint_reports(results))


def group_joint_figures(result: GroupResult, figure: str) -> tuple[list[str], list[str], np.ndarray, np.ndarray]:
    """One 3D figure (``report.FIGURES_3D``) of one group, as its JSON report gives it:
    (templates measured, the medoid last; joints; (J, T) per joint; (T,) the whole body)."""
    if figure not in report.FIGURES_3D:
        raise ValueError(f"a 3D figure is one of {', '.join(report.FIGURES_3D)}, got {figure!r}")
    measured = report.measured_3d(result)
    templates = report.templates_3d([{"errors_3d": measured}])
    joints = report.joints_report(result)
    per_joint = np.array([[entry[t][figure] for t in templates] for entry in joints], dtype=np.float64).reshape(
        len(joints), len(templates)
    )
    whole = np.array([measured[t].group_json()[figure] for t in templates], dtype=np.float64)
    return templates, [entry["name"] for entry in joints], per_joint, whole

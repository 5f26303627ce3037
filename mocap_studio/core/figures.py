"""Heatmaps drawn with matplotlib off screen: the techniques × channels ones of Figs. 11–14, and
techniques × joints of the 3D measures (docs/method.md §13), one per template and position figure."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .atomic import atomic_write_bytes
from .methods import METHOD_LABELS
from .report import MEDOID, joint_matrix, metric_matrix, templates_3d

HEATMAPS = {
    "rmsd_la": "RMSD, LA (degrees)",
    "rmsd_na": "RMSD, NA (degrees)",
    "dtwn_la": "DTWn, LA (degrees)",
    "dtwn_na": "DTWn, NA (degrees)",
}
HEATMAPS_3D = {
    "mpjpe_aligned": "aligned MPJPE",
    "mpjpe_plain": "plain MPJPE",
}
_CLIP_PERCENTILE = 98  # a few bad cells would flatten the scale for all others


def heatmap_png(groups: list[dict], key: str) -> bytes | None:
    """One of HEATMAPS as PNG bytes, or None when no group has a value of it."""
    rows, columns, matrix = metric_matrix(groups, key)
    return _heatmap_png(rows, columns, matrix, HEATMAPS[key], "degrees", _clip(matrix))


def heatmap_3d_png(groups: list[dict], template: str, figure: str, vmax: float | None = None) -> bytes | None:
    """Techniques × joints of one 3D position figure of one template, or None without values.
    ``vmax``: the top of the colour scale (shared by the templates, so their maps compare)."""
    rows, columns, matrix = joint_matrix(groups, template, figure)
    label = "the medoid recording" if template == MEDOID else METHOD_LABELS.get(template, template)
    title = f"{HEATMAPS_3D[figure]}, {label} (file units: cm on the suit)"
    return _heatmap_png(rows, columns, matrix, title, "file units", _clip(matrix) if vmax is None else vmax)


def _clip(matrix: np.ndarray) -> float:
    finite = matrix[np.isfinite(matrix)]
    return float(np.percentile(finite, _CLIP_PERCENTILE)) if finite.size else 1.0


def _heatmap_png(rows, columns, matrix: np.ndarray, title: str, unit: str, vmax: float) -> bytes | None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    if not rows or np.all(np.isnan(matrix)):
        return None
    fig = Figure(figsize=(max(8.0, 0.22 * len(columns) + 3), max(3.0, 0.32 * len(rows) + 2)), dpi=120)
    ax = fig.add_subplot()
    image = ax.imshow(matrix, aspect="auto", cmap="viridis", vmin=0.0, vmax=max(vmax, 1e-9), interpolation="nearest")
    ax.set_xticks(range(len(columns)), columns, rotation=90, fontsize=6)
    ax.set_yticks(range(len(rows)), rows, fontsize=7)
    ax.set_title(title)
    colorbar = fig.colorbar(image, ax=ax, fraction=0.03, pad=0.01)
    colorbar.set_label(f"{unit} (colour clipped at the {_CLIP_PERCENTILE}th percentile)", fontsize=7)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


def write_heatmaps(groups: list[dict], directory: str | Path) -> list[Path]:
    """Figs. 11–14 as heatmap_<key>.png and the 3D maps as heatmap3d_<figure>_<template>.png."""
    directory = Path(directory)
    pictures = [(f"heatmap_{key}.png", heatmap_png(groups, key)) for key in HEATMAPS]
    templates = templates_3d(groups)
    for figure in HEATMAPS_3D:
        # one colour scale for every template of a figure: the maps are read side by side
        cells = (
            np.concatenate([joint_matrix(groups, t, figure)[2].ravel() for t in templates])
            if templates
            else np.array([])
        )
        vmax = _clip(cells)
        for template in templates:
            name = f"heatmap3d_{figure}_{template.replace('-', '_')}.png"
            pictures.append((name, heatmap_3d_png(groups, template, figure, vmax)))
    written = []
    for name, png in pictures:
        if png is not None:
            atomic_write_bytes(directory / name, png)
            written.append(directory / name)
    return written

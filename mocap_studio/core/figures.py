"""Heatmaps drawn with matplotlib off screen: the techniques × channels ones of Figs. 11–14, and
techniques × joints of the 3D measures (docs/method.md §13), one per template and position figure."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .atomic import atomic_write_bytes
from .methods import label as method_label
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

# Printed on A4 (the review report): the text width between 15 mm margins, less a little, and
# labels that stay legible on paper; a map with more columns than fit is cut into several.
PAGE_WIDTH_IN = 6.9
PRINT_FONT_PT = 7.5
PRINT_DPI = 200
_COLUMN_PITCH_IN = 0.14  # one column label, rotated, with some air
_CHAR_WIDTH_EM = 0.62  # a DejaVu Sans character's mean width, in ems


def heatmap_png(groups: list[dict], key: str) -> bytes | None:
    """One of HEATMAPS as PNG bytes, or None when no group has a value of it."""
    rows, columns, matrix = metric_matrix(groups, key)
    return _heatmap_png(rows, columns, matrix, HEATMAPS[key], "degrees", _clip(matrix))


def heatmap_3d_png(groups: list[dict], template: str, figure: str, vmax: float | None = None) -> bytes | None:
    """Techniques × joints of one 3D position figure of one template, or None without values.
    ``vmax``: the top of the colour scale (shared by the templates, so their maps compare)."""
    rows, columns, matrix = joint_matrix(groups, template, figure)
    label = "the medoid recording" if template == MEDOID else method_label(template)
    title = f"{HEATMAPS_3D[figure]}, {label} (file units: cm on the suit)"
    return _heatmap_png(rows, columns, matrix, title, "file units", _clip(matrix) if vmax is None else vmax)


def _clip(matrix: np.ndarray) -> float:
    finite = matrix[np.isfinite(matrix)]
    return float(np.percentile(finite, _CLIP_PERCENTILE)) if finite.size else 1.0


def heatmap_page_pngs(groups: list[dict], key: str) -> list[bytes]:
    """One of HEATMAPS for a printed page: as wide as an A4 page's text, labels at PRINT_FONT_PT
    when printed at that width (the PNG says its resolution), columns cut into as many maps as
    they need, on one colour scale. Empty when no group has a value of it."""
    rows, columns, matrix = metric_matrix(groups, key)
    if not rows or np.all(np.isnan(matrix)):
        return []
    vmax = _clip(matrix)
    label_in = max(len(r) for r in rows) * PRINT_FONT_PT * _CHAR_WIDTH_EM / 72 + 0.15
    per_map = max(1, int((PAGE_WIDTH_IN - label_in - 0.9) / _COLUMN_PITCH_IN))
    maps = -(-len(columns) // per_map)
    size = -(-len(columns) // maps)  # balanced: no last map of two columns
    pngs = []
    for start in range(0, len(columns), size):
        stop = min(start + size, len(columns))
        title = HEATMAPS[key] + (f", channels {start + 1}–{stop} of {len(columns)}" if maps > 1 else "")
        pngs.append(_page_heatmap_png(rows, columns[start:stop], matrix[:, start:stop], title, vmax))
    return pngs


def _page_heatmap_png(rows, columns, matrix: np.ndarray, title: str, vmax: float) -> bytes:
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    label_height_in = max(len(c) for c in columns) * PRINT_FONT_PT * _CHAR_WIDTH_EM / 72
    height = 0.17 * len(rows) + label_height_in + 0.6
    fig = Figure(figsize=(PAGE_WIDTH_IN, height), dpi=PRINT_DPI)
    ax = fig.add_subplot()
    image = ax.imshow(matrix, aspect="auto", cmap="viridis", vmin=0.0, vmax=max(vmax, 1e-9), interpolation="nearest")
    ax.set_xticks(range(len(columns)), columns, rotation=90, fontsize=PRINT_FONT_PT)
    ax.set_yticks(range(len(rows)), rows, fontsize=PRINT_FONT_PT)
    ax.set_title(title, fontsize=PRINT_FONT_PT + 1.5)
    colorbar = fig.colorbar(image, ax=ax, fraction=0.04, pad=0.02)
    colorbar.ax.tick_params(labelsize=PRINT_FONT_PT)
    colorbar.set_label(f"degrees (clipped at the {_CLIP_PERCENTILE}th percentile)", fontsize=PRINT_FONT_PT)
    fig.tight_layout(pad=0.3)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=PRINT_DPI)  # the resolution goes into the PNG (pHYs)
    return buffer.getvalue()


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

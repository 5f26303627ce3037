"""The techniques × channels heatmaps of Figs. 11–14, drawn with matplotlib off screen."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .atomic import atomic_write_bytes
from .report import metric_matrix

HEATMAPS = {
    "rmsd_la": "RMSD, LA (degrees)",
    "rmsd_na": "RMSD, NA (degrees)",
    "dtwn_la": "DTWn, LA (degrees)",
    "dtwn_na": "DTWn, NA (degrees)",
}


def heatmap_png(groups: list[dict], key: str) -> bytes | None:
    """One of HEATMAPS as PNG bytes, or None when no group has a value of it."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    rows, columns, matrix = metric_matrix(groups, key)
    if not rows or np.all(np.isnan(matrix)):
        return None
    fig = Figure(figsize=(max(8.0, 0.22 * len(columns) + 3), max(3.0, 0.32 * len(rows) + 2)), dpi=120)
    ax = fig.add_subplot()
    finite = matrix[np.isfinite(matrix)]
    # a few bad channels would flatten the scale for all others: clip the colours at the 98th percentile
    vmax = float(np.percentile(finite, 98)) if finite.size else 1.0
    image = ax.imshow(matrix, aspect="auto", cmap="viridis", vmin=0.0, vmax=max(vmax, 1e-9), interpolation="nearest")
    ax.set_xticks(range(len(columns)), columns, rotation=90, fontsize=6)
    ax.set_yticks(range(len(rows)), rows, fontsize=7)
    ax.set_title(HEATMAPS[key])
    colorbar = fig.colorbar(image, ax=ax, fraction=0.03, pad=0.01)
    colorbar.set_label("degrees (colour clipped at the 98th percentile)", fontsize=7)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    return buffer.getvalue()


def write_heatmaps(groups: list[dict], directory: str | Path) -> list[Path]:
    directory = Path(directory)
    written = []
    for key in HEATMAPS:
        png = heatmap_png(groups, key)
        if png is None:
            continue
        path = directory / f"heatmap_{key}.png"
        atomic_write_bytes(path, png)
        written.append(path)
    return written

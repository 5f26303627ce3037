"""The review report's heatmaps are drawn for an A4 page: the text's width, labels that print at
PRINT_FONT_PT, as many maps as the columns need, one colour scale."""

from __future__ import annotations

import io

import numpy as np

from mocap_studio.core import figures


def groups(techniques: int, channels: int) -> list[dict]:
    rng = np.random.default_rng(0)
    return [
        {
            "path": f"kicks/technique_{t}",
            "channels": [{"name": f"Joint{c}.Rz", "rmsd_la": float(rng.uniform(0, 9))} for c in range(channels)],
        }
        for t in range(techniques)
    ]


def size_and_dpi(png: bytes) -> tuple[tuple[int, int], float]:
    from PIL import Image

    image = Image.open(io.BytesIO(png))
    return image.size, float(image.info["dpi"][0])


def test_a_wide_map_is_cut_into_page_wide_maps_of_balanced_columns():
    pngs = figures.heatmap_page_pngs(groups(6, 69), "rmsd_la")
    assert len(pngs) >= 2
    for png in pngs:
        (width, _), dpi = size_and_dpi(png)
        assert round(dpi) == figures.PRINT_DPI
        assert abs(width / dpi - figures.PAGE_WIDTH_IN) < 0.02  # printed at the text's width, so labels at their size
    per_map = -(-69 // len(pngs))
    assert per_map * figures._COLUMN_PITCH_IN <= figures.PAGE_WIDTH_IN


def test_a_narrow_map_is_one_and_no_values_is_none():
    assert len(figures.heatmap_page_pngs(groups(3, 12), "rmsd_la")) == 1
    assert figures.heatmap_page_pngs(groups(3, 12), "dtwn_na") == []

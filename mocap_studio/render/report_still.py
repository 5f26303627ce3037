"""Stills for the review report: a group's templates in front of their sources, rendered off
screen as the video export renders (``video.py``), at the middle of the movement; and the
report's pictures together (stills and the techniques × channels heatmaps)."""

from __future__ import annotations

import io

import numpy as np

from ..core.figures import HEATMAPS, heatmap_page_pngs
from ..core.report import group_report
from ..core.results import GroupResult
from ..review.scene import ReviewScene

STILL_SIZE = (1000, 420)


def template_still_png(result: GroupResult, size: tuple[int, int] = STILL_SIZE, frame: int | None = None) -> bytes:
    """PNG bytes of the front view of the group's scene at ``frame`` (the middle one by default)."""
    import imageio.v2 as imageio
    import pyvista as pv

    from .offscreen import prefer_headless_gl
    from .scene_renderer import SceneRenderer

    prefer_headless_gl()
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    try:
        renderer = SceneRenderer(plotter, ReviewScene.from_result(result))
        renderer.apply_camera("front")
        renderer.set_frame(result.frames // 2 if frame is None else frame)
        plotter.render()
        image = np.asarray(plotter.screenshot(return_img=True))[:, :, :3].copy()
    finally:
        plotter.close()
    buffer = io.BytesIO()
    imageio.imwrite(buffer, image, format="png")
    return buffer.getvalue()


def report_pictures(
    results: dict[str, GroupResult], stills: bool = True, on_problem=None
) -> tuple[dict[str, bytes], dict[str, list[bytes]]]:
    """(group -> still, heatmap key -> its PNGs for an A4 page) for the averaged groups; a still
    that cannot be rendered (no OpenGL) is left out and ``on_problem(message)`` told once."""
    reports = [group_report(r) for r in results.values()]
    heatmaps = {key: pngs for key in HEATMAPS if (pngs := heatmap_page_pngs(reports, key))}
    pictures = {}
    for group, result in results.items() if stills else ():
        try:
            pictures[group] = template_still_png(result)
        except Exception as exc:  # noqa: BLE001 - a machine without OpenGL still gets its report
            if on_problem is not None:
                on_problem(f"the 3D stills could not be rendered ({type(exc).__name__}: {exc}); the report has none")
            break
    return pictures, heatmaps


def review_report_text(workspace, *, stills: bool = True, on_problem=None) -> str:
    """The review report's HTML of what the workspace holds now (its averaged groups)."""
    from .review_report import gather, review_report_html

    results = {g: r for g in workspace.group_paths() if (r := workspace.result(g)) is not None}
    pictures, heatmaps = report_pictures(results, stills=stills, on_problem=on_problem)
    return review_report_html(
        str(workspace.dataset.root), workspace.parameters, gather(workspace, pictures), workspace.table1(), heatmaps
    )

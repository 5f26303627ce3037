"""Stills of one technique's templates from several sessions side by side, rendered off screen as
the review report's stills are (``report_still``): the sessions' templates on the first one's time
axis (``coaching.progress.aligned_templates``), each labelled with its session, at a few moments
of the technique, the moments side by side in one picture."""

from __future__ import annotations

import io

import numpy as np

from ..core.recording import Recording
from ..review.scene import ReviewScene

PANEL_SIZE = (620, 420)
MOMENTS = (0.25, 0.5, 0.75)  # of the first template's frames


def moment_frames(frames: int, moments=MOMENTS) -> list[int]:
    return [min(frames - 1, int(round(m * (frames - 1)))) for m in moments]


def sessions_still_png(templates: list[tuple[str, Recording]], frames: list[int], size=PANEL_SIZE) -> bytes:
    """PNG bytes: one front view per frame of ``frames``, side by side, each showing every
    session's template labelled with the session (``templates``: on one time axis)."""
    import imageio.v2 as imageio
    import pyvista as pv

    from .offscreen import prefer_headless_gl
    from .scene_renderer import SceneRenderer

    scene = ReviewScene([recording for _, recording in templates], {})
    for skeleton, (session, _) in zip(scene.sources, templates):
        skeleton.label = session
    prefer_headless_gl()
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    panels = []
    try:
        renderer = SceneRenderer(plotter, scene, overlay=False)
        for actors in renderer.skeletons.values():  # each session in its own colour, none behind another
            actors.set_emphasis("focused")
        for actor in renderer.legend_actors:  # "Sources X1–X2": the labels name the sessions instead
            actor.SetVisibility(False)
        renderer.apply_camera("front")
        for frame in frames:
            renderer.set_frame(frame)
            plotter.render()
            panels.append(np.asarray(plotter.screenshot(return_img=True))[:, :, :3].copy())
    finally:
        plotter.close()
    buffer = io.BytesIO()
    imageio.imwrite(buffer, np.concatenate(panels, axis=1), format="png")
    return buffer.getvalue()

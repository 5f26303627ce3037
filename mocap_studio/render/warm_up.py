"""Pay the first picture's one-off costs early: the first render of each kind of actor compiles
OpenGL shaders and builds font textures (50-90 ms under Mesa), better spent while the window
opens than when the first group appears."""

from __future__ import annotations

from ..core.bvh import parse_bvh
from ..review.scene import ReviewScene
from ..review.warm_up import TINY_HIERARCHY  # the same two bones the engine warms up on
from .scene_renderer import SceneRenderer

TWO_BONES_BVH = (
    TINY_HIERARCHY
    + """MOTION
Frames: 2
Frame Time: 0.01
0 10 0 0 0 0 0 0 0
0 10 0 0 0 0 0 0 10
"""
)


def warm_up(plotter) -> None:
    """Draw a throwaway two-bone scene with every kind of actor once, then an empty plotter again."""
    figure = parse_bvh(TWO_BONES_BVH, source="warm-up")
    renderer = SceneRenderer(plotter, ReviewScene([figure, figure], {"la": figure, "na": figure}), overlay=False)
    renderer.apply_camera("front")
    plotter.render()
    renderer.remove()
    plotter.render()  # the pane shows the empty scene again before anyone sees the other

"""The renderers of one plotter: the scene on screen, and the last one kept hidden for the next.

A group whose skeletons match the ones drawn (or the ones kept while the pane was empty) takes
their meshes and actors over, so switching between groups of one performer creates nothing.
"""

from __future__ import annotations

from ..review.scene import ReviewScene
from .scene_renderer import SceneRenderer


class RendererStage:
    def __init__(self, plotter, *, gradient: bool = True):
        self.plotter = plotter
        self.gradient = gradient  # the renderers' background (SceneRenderer's ``gradient``)
        self.current: SceneRenderer | None = None
        self.spare: SceneRenderer | None = None  # the last group's actors, hidden
        self.last_camera = None  # where the camera was when the last scene left the screen

    def kept(self) -> SceneRenderer | None:
        """The renderer on screen, or the one kept hidden (empty pane) for the next group."""
        return self.current or self.spare

    def can_take_over(self, scene: ReviewScene) -> bool:
        return any(r is not None and r.fits(scene) for r in (self.current, self.spare))

    def take_over(self, scene: ReviewScene) -> SceneRenderer | None:
        """The renderer on screen (or kept) when its skeletons fit ``scene``, moved over to it;
        None when new actors are needed."""
        for renderer in (self.current, self.spare):
            if renderer is not None and renderer.fits(scene):
                renderer.rebind(scene)
                return renderer
        return None

    def renderer_for(self, scene: ReviewScene) -> SceneRenderer:
        """Taken over when it fits, else new actors all at once (the frame label says the frame)."""
        return self.take_over(scene) or SceneRenderer(self.plotter, scene, overlay=False, gradient=self.gradient)

    def builder(self, scene: ReviewScene) -> SceneRenderer:
        """A renderer whose actors are still to be added with ``build_steps``."""
        return SceneRenderer(self.plotter, scene, overlay=False, build=False, gradient=self.gradient)

    def show(self, renderer: SceneRenderer) -> None:
        """``renderer`` on screen; every other renderer's actors go."""
        self._remember_camera()
        for old in {id(r): r for r in (self.current, self.spare) if r is not None}.values():
            if old is not renderer:
                old.remove()
        self.current, self.spare = renderer, None
        renderer.set_shown(True)

    def clear(self) -> None:
        """An empty pane: the scene's actors stay, hidden, for the next group to take over."""
        self._remember_camera()
        previous = self.current
        if previous is not None:
            previous.set_shown(False)
            if self.spare is not None and self.spare is not previous:
                self.spare.remove()
            self.spare = previous
        self.current = None

    def _remember_camera(self) -> None:
        if self.current is not None:
            self.last_camera = self.current.camera_state()

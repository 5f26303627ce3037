"""A group's 3D scene on its way to the screen, without holding the GUI thread.

A new group's scene takes a few hundred milliseconds to make (forward kinematics of a dozen
recordings, then a dozen skeletons' meshes and actors). The scene model is composed as a worker
job; when it lands, a group whose skeletons match the ones drawn takes their actors over at once,
otherwise new actors are added one skeleton per event-loop turn while the previous group stays on
screen. ``on_ready(result, scene, renderer, layout)`` follows; a later ``load`` replaces this one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from PySide6.QtCore import QObject, QTimer

from ..core.results import GroupResult
from ..review import scene as scene_model
from .workers import JobRunner


def templates_of(result: GroupResult) -> dict:
    """The result's templates as recordings, every one it can show (read on the GUI thread: LCAC
    edits change them there)."""
    return {m: result.template(m) for m in scene_model.available_templates(result)}


def errors_of(result: GroupResult) -> dict:
    """The templates' per-frame 3D errors (the deviation colours), as the edits left them."""
    return scene_model.template_errors(result, scene_model.available_templates(result))


@dataclass
class _Loading:
    job: int
    result: GroupResult
    layout: dict  # the compose_scene options the scene is being placed for
    scene: object = None
    renderer: object = None  # a SceneRenderer being built
    steps: object = None  # its build_steps() still to run
    templates_changed: bool = False  # an LCAC edit or undo arrived meanwhile


class SceneLoader(QObject):
    def __init__(self, stage, on_ready: Callable, on_failed: Callable[[str], None], parent: QObject):
        super().__init__(parent)
        self._stage = stage  # None without OpenGL: the scene model alone is made
        self._on_ready, self._on_failed = on_ready, on_failed
        self._loading: _Loading | None = None
        self.jobs = JobRunner("review-scene", self)
        self.jobs.finished.connect(self._composed)
        self.jobs.failed.connect(self._failed)
        self.timer = QTimer(self)
        self.timer.setInterval(0)  # the actors: as fast as the event loop turns
        self.timer.timeout.connect(self._step)

    @property
    def loading(self) -> bool:
        return self._loading is not None

    def load(self, result: GroupResult, layout: dict) -> None:
        self.stop()
        sources, templates, errors = list(result.sources), templates_of(result), errors_of(result)
        job = self.jobs.submit(
            lambda progress, cancel: scene_model.compose_scene(sources, templates, errors=errors, **layout)
        )
        self._loading = _Loading(job, result, dict(layout))

    def templates_changed(self) -> None:
        if self._loading is not None:
            self._loading.templates_changed = True  # the group being loaded takes them when it lands

    def stop(self) -> None:
        loading, self._loading = self._loading, None
        self.timer.stop()
        if loading is not None:
            self.jobs.cancel(loading.job)
            if loading.steps is not None:
                loading.renderer.remove()  # the half-built actors of a group nobody waits for any more

    def _composed(self, job: int) -> None:
        loading = self._loading
        scene = self.jobs.take(job)
        if loading is None or job != loading.job:
            return
        loading.scene = scene
        if self._stage is not None and not self._stage.can_take_over(scene):
            loading.renderer = self._stage.builder(scene)
            loading.steps = loading.renderer.build_steps()
            self.timer.start()
            return
        self._finish()

    def _failed(self, job: int, message: str, _details: str) -> None:
        if self._loading is not None and job == self._loading.job:
            self._loading = None  # a group whose scene cannot be made is dropped once
            self._on_failed(message)

    def _step(self) -> None:
        """One skeleton's actors per event-loop turn, then the switch."""
        loading = self._loading
        try:
            next(loading.steps)
            return
        except StopIteration:
            self.timer.stop()
        except Exception:
            self.stop()  # a failed group is dropped once, not retried on every turn
            raise  # on to the window's log through the application's exception hook
        self._finish()

    def _finish(self) -> None:
        loading, self._loading = self._loading, None
        scene = loading.scene
        if loading.templates_changed:
            errors = errors_of(loading.result)
            for template in scene.templates:
                scene.replace_template(template.key, loading.result.template(template.key), errors.get(template.key))
        self._on_ready(loading.result, scene, loading.renderer, loading.layout)

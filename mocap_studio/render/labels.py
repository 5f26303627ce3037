"""Labels above the skeletons that never overlap: where two would, the less important one waits.

Before each picture whose camera, window or focus changed, every shown label's box is placed
in display pixels (its anchor projected by the camera, its text's size measured once) and the
labels are taken in order of importance: the templates, the recording in focus, then the sources
nearest the camera. A label whose box overlaps one already taken is hidden; pointing at its
skeleton focuses it, and the focused label comes first. With a few skeletons every label shows.
"""

from __future__ import annotations

import numpy as np

from .picking import to_display

LABEL_MARGIN_PIXELS = 2.0  # air between two labels


def overlaps(
    a: tuple[float, float, float, float], b: tuple[float, float, float, float], margin: float = LABEL_MARGIN_PIXELS
) -> bool:
    """Do boxes (x0, x1, y0, y1) overlap, with ``margin`` pixels of air between them?"""
    return a[0] < b[1] + margin and b[0] < a[1] + margin and a[2] < b[3] + margin and b[2] < a[3] + margin


def keep_apart(boxes: list[tuple[float, float, float, float]]) -> list[bool]:
    """Greedy in the given order (most important first): which boxes can show without overlapping
    an earlier one that shows."""
    kept: list[tuple[float, float, float, float]] = []
    out = []
    for box in boxes:
        free = all(not overlaps(box, other) for other in kept)
        out.append(free)
        if free:
            kept.append(box)
    return out


class LabelPlacer:
    """Decides which labels of a ``SceneRenderer`` show; ``update()`` before a picture."""

    def __init__(self, renderer):
        self._renderer = renderer
        self._sizes: dict[int, tuple[float, float]] = {}  # id(actor) -> text (width, height) in pixels
        self._signature = None
        self.hidden: set[str] = set()  # keys of skeletons whose label waits

    def _size(self, actor) -> tuple[float, float]:
        key = (id(actor), actor.GetInput(), actor.GetTextProperty().GetBold())
        if key not in self._sizes:
            box = np.zeros(4)
            actor.GetBoundingBox(self._renderer.plotter.renderer, box)
            self._sizes[key] = (float(box[1] - box[0]), float(box[3] - box[2]))
        return self._sizes[key]

    def _box(self, actors, anchor_xy) -> tuple[float, float, float, float]:
        width, height = self._size(actors.label_actor)
        x, y = anchor_xy + np.asarray(actors.label_actor.GetPositionCoordinate().GetValue()[:2])
        align = actors.skeleton.label_align
        left = x - width / 2 if align == "center" else x - width if align == "right" else x
        return left, left + width, y, y + height

    def update(self, force: bool = False) -> None:
        renderer = self._renderer
        camera = renderer.plotter.renderer.GetActiveCamera()
        shown = [a for a in renderer.skeletons.values() if renderer.shown and renderer._drawn(a.skeleton)]
        signature = (
            camera.GetPosition(),
            camera.GetFocalPoint(),
            camera.GetViewUp(),
            camera.GetViewAngle(),
            tuple(renderer.plotter.window_size),
            renderer.focus,
            tuple(a.skeleton.key for a in shown),
            renderer.split_renderer is not None,
            tuple(a.skeleton.label_align for a in shown),
        )
        if signature == self._signature and not force:
            return
        self._signature = signature
        if not shown:
            self.hidden = set()
            return
        anchors = np.array([a.skeleton.label_position() for a in shown])
        distance = np.linalg.norm(anchors - np.asarray(camera.GetPosition()), axis=1)
        order = sorted(range(len(shown)), key=lambda i: (self._importance(shown[i].skeleton), distance[i]))
        boxes = []
        for i in order:
            xy = to_display(renderer.label_viewport(shown[i]), renderer.plotter.window_size, anchors[i : i + 1])[0]
            boxes.append(self._box(shown[i], xy))
        keep = keep_apart(boxes)
        self.hidden = {shown[i].skeleton.key for i, k in zip(order, keep) if not k}
        for actors in shown:
            actors.set_label_waits(actors.skeleton.key in self.hidden)

    def _importance(self, skeleton) -> int:
        if skeleton.is_template:
            return 0
        return 1 if skeleton.index is not None and skeleton.index == self._renderer.focus else 2

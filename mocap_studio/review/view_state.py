"""What the review window shows, as a Qt-free model with an event per field (napari's
``components``: the widgets subscribe to it and change it only through its commands).

``ReviewView`` holds the current group and channel, the 3D view's camera preset, which templates
stand in front and how (side by side, overlaid, two viewports), the sources' arrangement, the
deviation colouring, a focused recording (and whether it plays solo) and the page on top; its
``playback`` (``review.playback.Playback``) holds frame, playing and speed. The workspace owns one
and hands it the open dataset's groups and the session's ``ui`` dict: every change of a
persisted field is written there, so the last group, channel, frame, camera and templates come
back when the dataset is opened again. A frame change alone never writes the session file (the
frame is saved with the next save, at the latest when the window closes).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum, StrEnum

from psygnal import EmissionInfo

from ..core.methods import method_keys
from .camera import CameraPreset
from .evented import EventedModel, choose
from .playback import DEFAULT_SPEED, Playback
from .scene import Arrangement, ColourMode


class TemplateLayout(StrEnum):
    """How two templates stand in front: side by side, on one spot, in two viewports."""

    SIDE = "side"
    OVERLAID = "overlaid"
    SPLIT = "split"


class Page(StrEnum):
    """The window's pages, one tab each."""

    REVIEW = "review"
    METRICS = "metrics"
    RECOGNITION = "recognition"
    COMPARE = "compare"


SAVED_AT_ONCE = ("group", "channel", "camera", "templates", "template_layout", "arrangement", "colour_mode", "speed")


def _valid_templates(value) -> tuple[str, ...] | None:
    methods = tuple(value) if isinstance(value, (list, tuple)) else ()
    if not 1 <= len(methods) <= 2 or len(set(methods)) != len(methods) or not set(methods) <= set(method_keys()):
        return None
    return methods


@dataclass(eq=False)
class ReviewView(EventedModel):
    group: str | None = None
    channel: str | None = None
    camera: CameraPreset = CameraPreset.FRONT
    templates: tuple[str, ...] = ("la", "na")
    template_layout: TemplateLayout = TemplateLayout.SIDE
    arrangement: Arrangement = Arrangement.AUTO  # AUTO: a grid from scene_layout.GRID_FROM sources on, else a row
    colour_mode: ColourMode = ColourMode.OFF
    focus: int | None = None  # index of the recording in focus (X1 = 0), or None
    solo: bool = False  # only the recording in focus is drawn
    page: Page = Page.REVIEW

    def __post_init__(self):
        self.playback = Playback()
        self._groups: tuple[str, ...] = ()
        self._ui: dict | None = None
        self._save: Callable[[], None] | None = None
        self.events.all.connect(self._persist)
        self.playback.events.all.connect(self._persist)

    # ----- the dataset ----------------------------------------------------------------------------
    def open(self, groups, ui: dict, save: Callable[[], None] | None = None) -> None:
        """A dataset was opened: restore what ``ui`` holds (values no longer valid are left at the
        defaults; the first group when the saved one is gone), then keep ``ui`` up to date and
        call ``save`` after each change worth a write."""
        self._ui, self._save = None, None
        self._groups = tuple(groups)
        self._restore(ui)
        self._ui, self._save = ui, save
        ui["group"] = self.group

    def _restore(self, ui: dict) -> None:
        def valid(key, kind: type[Enum], default):
            return next((member for member in kind if member.value == ui.get(key)), default)

        self._set("camera", valid("camera", CameraPreset, CameraPreset.FRONT))
        self._set("arrangement", valid("arrangement", Arrangement, Arrangement.AUTO))
        self._set("colour_mode", valid("colour_mode", ColourMode, ColourMode.OFF))
        layout = valid("template_layout", TemplateLayout, TemplateLayout.SIDE)
        self.show_templates(_valid_templates(ui.get("templates")) or ("la", "na"), layout)
        speed, frame = ui.get("speed"), ui.get("frame")
        number = isinstance(speed, (int, float)) and not isinstance(speed, bool)
        self.playback.set_speed(float(speed) if number else DEFAULT_SPEED)
        self.playback.set_frame(frame if isinstance(frame, int) and not isinstance(frame, bool) else 0)
        group = ui.get("group")
        self.select_group(group if group in self._groups else self._groups[0] if self._groups else None)
        channel = ui.get("channel")
        self.select_channel(channel if isinstance(channel, str) else None)

    def close(self) -> None:
        """No dataset: nothing selected, nothing written any more."""
        self._ui, self._save = None, None
        self._groups = ()
        self.select_group(None)
        self.playback.set_time_axis(0, 0.01)

    @property
    def groups(self) -> tuple[str, ...]:
        return self._groups

    # ----- commands ---------------------------------------------------------------------------
    def select_group(self, group: str | None) -> None:
        if group is not None and group not in self._groups:
            raise KeyError(f"no technique group {group!r}")
        if self._set("group", group):
            self._set("solo", False)
            self._set("focus", None)  # an index means another recording in another group

    def select_channel(self, channel: str | None) -> None:
        self._set("channel", channel)

    def set_camera(self, preset: CameraPreset) -> None:
        self._set("camera", choose(CameraPreset, preset, "camera preset"))

    def show_templates(self, methods, layout: TemplateLayout = TemplateLayout.SIDE) -> None:
        """One or two methods' templates in front, side by side, overlaid or in two viewports
        (one template is always side by side)."""
        methods = _valid_templates(methods)
        if methods is None:
            raise ValueError(f"show one or two of {', '.join(method_keys())}")
        layout = choose(TemplateLayout, layout, "template layout")
        self._set("templates", methods)
        self._set("template_layout", layout if len(methods) == 2 else TemplateLayout.SIDE)

    def set_arrangement(self, arrangement: Arrangement) -> None:
        self._set("arrangement", choose(Arrangement, arrangement, "arrangement"))

    def set_colour_mode(self, mode: ColourMode) -> None:
        self._set("colour_mode", choose(ColourMode, mode, "colour mode"))

    def focus_recording(self, index: int | None) -> None:
        """Bring recording X(index + 1) forward in every view (None: no focus, and no solo)."""
        if index is not None and index < 0:
            raise ValueError(f"a recording index is 0 or more, got {index}")
        self._set("focus", index)
        if index is None:
            self._set("solo", False)

    def set_solo(self, solo: bool) -> None:
        """Draw only the recording in focus (needs one)."""
        self._set("solo", bool(solo) and self.focus is not None)

    def set_page(self, page: Page) -> None:
        self._set("page", choose(Page, page, "page"))

    # ----- derived ----------------------------------------------------------------------------
    @property
    def overlaid(self) -> bool:
        return self.template_layout in (TemplateLayout.OVERLAID, TemplateLayout.SPLIT)

    @property
    def split(self) -> bool:
        return self.template_layout is TemplateLayout.SPLIT

    def templates_to_show(self, available) -> tuple[str, ...]:
        """The chosen templates a result has, in the chosen order; all it has when it has none of them."""
        available = tuple(available)
        shown = tuple(m for m in self.templates if m in available)
        return shown or available

    # ----- persistence ------------------------------------------------------------------------
    def _persist(self, change: EmissionInfo) -> None:
        name, value = change.signal.name, change.args[0]
        if self._ui is None or name not in SAVED_AT_ONCE + ("frame",):
            return
        self._ui[name] = list(value) if isinstance(value, tuple) else value.value if isinstance(value, Enum) else value
        if name in SAVED_AT_ONCE and self._save is not None:
            self._save()

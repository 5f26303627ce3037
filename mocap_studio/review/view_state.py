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

from .evented import EventedModel
from .playback import DEFAULT_SPEED, Playback
from .scene import ARRANGEMENTS
from .scene import DEVIATION_MODES as COLOUR_MODES  # skeleton colours, deviation at this frame, over all frames

TEMPLATE_METHODS = ("la", "na", "la-rot", "na-rot")  # what the 3D view can stand in front
TEMPLATE_LAYOUTS = ("side", "overlaid", "split")  # side by side, on one spot, in two viewports
CAMERA_PRESETS = ("front", "side", "top", "free")
PAGES = ("review", "metrics", "recognition", "compare")
SAVED_AT_ONCE = ("group", "channel", "camera", "templates", "template_layout", "arrangement", "colour_mode", "speed")


def _valid_templates(value) -> tuple[str, ...] | None:
    methods = tuple(value) if isinstance(value, (list, tuple)) else ()
    if not 1 <= len(methods) <= 2 or len(set(methods)) != len(methods) or not set(methods) <= set(TEMPLATE_METHODS):
        return None
    return methods


class ReviewView(EventedModel):
    FIELDS = {
        "group": None,
        "channel": None,
        "camera": "front",
        "templates": ("la", "na"),
        "template_layout": "side",
        "arrangement": "auto",  # row, arc or grid; auto: a grid from scene_layout.GRID_FROM sources on, else a row
        "colour_mode": "off",
        "focus": None,  # index of the recording in focus (X1 = 0), or None
        "solo": False,  # only the recording in focus is drawn
        "page": "review",
    }

    def __init__(self):
        super().__init__()
        self.playback = Playback()
        self._groups: tuple[str, ...] = ()
        self._ui: dict | None = None
        self._save: Callable[[], None] | None = None
        self.events.connect_any(self._persist)
        self.playback.events.connect_any(self._persist)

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
        def valid(key, choices, default):
            return ui.get(key) if ui.get(key) in choices else default

        self._set("camera", valid("camera", CAMERA_PRESETS, "front"))
        self._set("arrangement", valid("arrangement", ARRANGEMENTS, "auto"))
        self._set("colour_mode", valid("colour_mode", COLOUR_MODES, "off"))
        self.show_templates(
            _valid_templates(ui.get("templates")) or ("la", "na"), valid("template_layout", TEMPLATE_LAYOUTS, "side")
        )
        speed, frame = ui.get("speed"), ui.get("frame")
        number = isinstance(speed, (int, float)) and not isinstance(speed, bool)
        self.playback.set_speed(float(speed) if number else DEFAULT_SPEED)
        self.playback.set_frame(frame if isinstance(frame, int) and not isinstance(frame, bool) else 0)
        self.select_group(valid("group", self._groups, self._groups[0] if self._groups else None))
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

    def set_camera(self, preset: str) -> None:
        """A preset frames the whole scene from the front, side or top; "free" is wherever the user orbited to."""
        if preset not in CAMERA_PRESETS:
            raise ValueError(f"camera preset must be one of {', '.join(CAMERA_PRESETS)}, got {preset!r}")
        self._set("camera", preset)

    def show_templates(self, methods, layout: str = "side") -> None:
        """One or two of TEMPLATE_METHODS in front, side by side, overlaid or in two viewports
        (one template is always "side")."""
        methods = _valid_templates(methods)
        if methods is None:
            raise ValueError(f"show one or two of {', '.join(TEMPLATE_METHODS)}")
        if layout not in TEMPLATE_LAYOUTS:
            raise ValueError(f"template layout must be one of {', '.join(TEMPLATE_LAYOUTS)}, got {layout!r}")
        self._set("templates", methods)
        self._set("template_layout", layout if len(methods) == 2 else "side")

    def set_arrangement(self, arrangement: str) -> None:
        if arrangement not in ARRANGEMENTS:
            raise ValueError(f"arrangement must be one of {', '.join(ARRANGEMENTS)}, got {arrangement!r}")
        self._set("arrangement", arrangement)

    def set_colour_mode(self, mode: str) -> None:
        if mode not in COLOUR_MODES:
            raise ValueError(f"colour mode must be one of {', '.join(COLOUR_MODES)}, got {mode!r}")
        self._set("colour_mode", mode)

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

    def set_page(self, page: str) -> None:
        if page not in PAGES:
            raise ValueError(f"page must be one of {', '.join(PAGES)}, got {page!r}")
        self._set("page", page)

    # ----- derived ----------------------------------------------------------------------------
    @property
    def overlaid(self) -> bool:
        return self.template_layout in ("overlaid", "split")

    @property
    def split(self) -> bool:
        return self.template_layout == "split"

    def templates_to_show(self, available) -> tuple[str, ...]:
        """The chosen templates a result has, in the chosen order; all it has when it has none of them."""
        available = tuple(available)
        shown = tuple(m for m in self.templates if m in available)
        return shown or available

    # ----- persistence ------------------------------------------------------------------------
    def _persist(self, name: str, value) -> None:
        if self._ui is None or name not in SAVED_AT_ONCE + ("frame",):
            return
        self._ui[name] = list(value) if isinstance(value, tuple) else value
        if name in SAVED_AT_ONCE and self._save is not None:
            self._save()

"""The 3D view's option controls, one small class per control over the ``ReviewView`` model: they
show a field and change it through the model's command, nothing else."""

from __future__ import annotations

import itertools
from collections.abc import Callable

from PySide6.QtGui import QAction
from PySide6.QtWidgets import QButtonGroup, QComboBox, QHBoxLayout, QLabel, QMenu, QPushButton, QToolButton, QWidget

from ..core.methods import get_method, method_keys, paper_methods, short_label
from ..review.camera import CameraPreset
from ..review.scene import Arrangement, ColourMode
from ..review.view_state import ReviewView, TemplateLayout
from .observe import observe, quietly

CAMERA_CHOICES = tuple((preset.value.capitalize(), preset) for preset in CameraPreset)


def template_choices() -> tuple:
    """Every pair of templates side by side, the two natural pairs (the paper's LA and NA, and
    their rotation-space twins) also overlaid and in two views, and each template alone:
    (text, (shown, layout)). After the natural pairs: each paper method with its twin, with the
    other's twin, then any other pair."""
    paper = paper_methods()
    twins = tuple(get_method(m).twin for m in paper)
    pairs = [*zip(paper, twins), *(p for p in itertools.product(paper, twins) if p not in zip(paper, twins))]
    pairs += [p for p in itertools.combinations(method_keys(), 2) if {*p} not in [{*q} for q in (paper, twins, *pairs)]]
    choices = []
    for a, b in (paper, twins):
        both = f"{short_label(a)} and {short_label(b)}"
        choices += [
            (f"{both} side by side", ((a, b), TemplateLayout.SIDE)),
            (f"{both} overlaid", ((a, b), TemplateLayout.OVERLAID)),
            (f"{short_label(a)} | {short_label(b)} in two views", ((a, b), TemplateLayout.SPLIT)),
        ]
    choices += [
        (f"{short_label(a)} and {short_label(b)} side by side", ((a, b), TemplateLayout.SIDE)) for a, b in pairs
    ]
    return tuple(choices) + tuple((f"{short_label(m)} only", ((m,), TemplateLayout.SIDE)) for m in method_keys())


ARRANGEMENT_CHOICES = (
    ("Sources: automatic", Arrangement.AUTO),
    ("Sources in a row", Arrangement.ROW),
    ("Sources in an arc", Arrangement.ARC),
    ("Sources in a grid", Arrangement.GRID),
)
COLOUR_CHOICES = (
    ("Skeleton colours", ColourMode.OFF),
    ("Deviation at this frame", ColourMode.FRAME),
    ("Deviation over all frames", ColourMode.OVERALL),
)


class ModelChoiceBox(QComboBox):
    """A combo box showing ``current()`` of the model, choosing with ``command(data)``; it shows
    the first ``letters`` of its text when room is short (the list shows them whole)."""

    def __init__(
        self, choices, current: Callable[[], object], command: Callable, events, tooltip: str, letters: int = 14
    ):
        super().__init__(toolTip=tooltip)
        self._current = current
        self.setSizeAdjustPolicy(QComboBox.AdjustToMinimumContentsLengthWithIcon)
        self.setMinimumContentsLength(letters)
        for text, data in choices:
            self.addItem(text, data)
        self.currentIndexChanged.connect(lambda i: command(self.itemData(i)))
        for event in events:
            observe(self, event, lambda _value: self.show_current())
        self.show_current()

    def show_current(self) -> None:
        wanted = self._current()
        for i in range(self.count()):
            if self.itemData(i) == wanted:
                quietly(self, lambda i=i: self.setCurrentIndex(i))
                return

    def enable_where(self, usable: Callable[[object], bool]) -> None:
        """Grey out the entries whose data ``usable`` refuses (a template the group lacks)."""
        model = self.model()
        for i in range(self.count()):
            model.item(i).setEnabled(bool(usable(self.itemData(i))))


class CameraButtons(QWidget):
    """Front, side, top and free, one lit: the model's camera preset (orbiting lights Free)."""

    def __init__(self, view: ReviewView):
        super().__init__()
        row = QHBoxLayout(self)
        row.setContentsMargins(0, 0, 0, 0)
        self.group = QButtonGroup(self)
        self.group.setExclusive(True)
        for text, preset in CAMERA_CHOICES:
            button = QPushButton(text, checkable=True)
            button.setProperty("preset", preset)
            button.setMaximumWidth(56)
            button.setToolTip(
                "Orbit with the mouse" if preset is CameraPreset.FREE else f"{text} view of the whole scene"
            )
            self.group.addButton(button)
            row.addWidget(button)
        self.group.buttonClicked.connect(lambda b: view.set_camera(b.property("preset")))
        observe(self, view.events.camera, self._show)
        self._show(view.camera)

    def buttons(self) -> list[QPushButton]:
        return self.group.buttons()

    def _show(self, preset: CameraPreset) -> None:
        for button in self.group.buttons():
            button.setChecked(button.property("preset") == preset)


class SourcesButton(QToolButton):
    """A menu to show or hide each source recording of the scene on screen."""

    def __init__(self, set_visible: Callable[[int, bool], None]):
        super().__init__(text="Sources", toolTip="Show or hide source recordings")
        self._set_visible = set_visible
        self.setPopupMode(QToolButton.InstantPopup)
        self.menu_ = QMenu(self)
        self.setMenu(self.menu_)

    def rebuild(self, sources, names: list[str]) -> None:
        """One checkable entry per scene source (``sources``: SceneSkeletons), with its file name."""
        self.menu_.clear()
        if not sources:
            return
        everyone = range(len(sources))
        self.menu_.addAction("Show all").triggered.connect(lambda: [self._set_visible(i, True) for i in everyone])
        self.menu_.addAction("Hide all").triggered.connect(lambda: [self._set_visible(i, False) for i in everyone])
        self.menu_.addSeparator()
        for i, source in enumerate(sources):
            name = names[i] if i < len(names) else source.label
            action = QAction(f"{source.label}  {name}", self.menu_, checkable=True, checked=source.visible)
            action.setData(i)
            action.toggled.connect(lambda on, i=i: self._set_visible(i, on))
            self.menu_.addAction(action)

    def show_visible(self, index: int, visible: bool) -> None:
        actions = [a for a in self.menu_.actions() if a.data() is not None]
        if index < len(actions) and actions[index].isChecked() != visible:
            quietly(actions[index], lambda: actions[index].setChecked(visible))


class ViewOptionsBar(QWidget):
    """Camera, templates, arrangement, colouring, sources, and the video export button: one row
    that fits beside the docks on a 1366-pixel laptop screen."""

    def __init__(self, view: ReviewView, set_source_visible: Callable[[int, bool], None], export: Callable[[], None]):
        super().__init__()
        row = QHBoxLayout(self)
        row.setContentsMargins(6, 0, 6, 4)
        row.addWidget(QLabel("Camera"))
        self.camera_buttons = CameraButtons(view)
        row.addWidget(self.camera_buttons)
        row.addSpacing(6)
        events = view.events
        self.template_box = ModelChoiceBox(
            template_choices(),
            lambda: (view.templates, view.template_layout),
            lambda data: view.show_templates(*data),
            (events.templates, events.template_layout),
            "Which templates stand in front, and how",
        )
        self.arrangement_box = ModelChoiceBox(
            ARRANGEMENT_CHOICES,
            lambda: view.arrangement,
            view.set_arrangement,
            (events.arrangement,),
            "How the source recordings stand behind the templates (automatic: a row, a grid from 20 recordings)",
        )
        self.colour_box = ModelChoiceBox(
            COLOUR_CHOICES,
            lambda: view.colour_mode,
            view.set_colour_mode,
            (events.colour_mode,),
            "Colour template joints by their error from the recordings",
            letters=12,
        )
        self.sources_button = SourcesButton(set_source_visible)
        for widget in (self.template_box, self.arrangement_box, self.colour_box, self.sources_button):
            row.addWidget(widget)
        row.addStretch(1)
        self.export_button = QPushButton("Export video…", toolTip="Render the scene to MP4 or GIF at the current speed")
        self.export_button.setMinimumWidth(self.export_button.fontMetrics().horizontalAdvance("Export video…") + 16)
        self.export_button.clicked.connect(export)
        row.addWidget(self.export_button)

    def show_methods(self, methods) -> None:
        """Only the template choices the group on screen has can be picked."""
        methods = set(methods)
        self.template_box.enable_where(lambda data: not methods or set(data[0]) <= methods)

    def set_enabled(self, has_scene: bool, drawing: bool) -> None:
        self.sources_button.setEnabled(has_scene)
        for widget in (
            self.template_box,
            self.arrangement_box,
            self.colour_box,
            self.export_button,
            self.camera_buttons,
        ):
            widget.setEnabled(drawing)

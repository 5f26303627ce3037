"""The recognition tab: a training set (and test set), the classifier's settings and roles, a
confusion-matrix heatmap with the recordings behind each cell, and any single recording dropped
on the tab (or opened) ranked against the training set's classes; any of them goes beside its
template in the Compare tab with one click.

The page's state is its model, ``review.recognition_model.RecognitionModel`` (Qt-free: the
settings, the run, the verdict, the cell looked at, what the page says); this module draws it,
turns clicks, typing and drops into the model's commands and gives the model its worker thread
(``gui.workers``). The view never blocks.
"""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QCoreApplication, Qt, Signal
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import (
    QFileDialog,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QProgressBar,
    QPushButton,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from ..recognition.role_editing import RoleEditing
from ..recognition.settings import PROTOCOL_NAMES
from ..render.palette import CONFUSION_COLORMAP, DARK_TEXT, HINT_TEXT, colormap_rgb
from ..review.background import RunNow
from ..review.recognition_model import Beside, RecognitionModel
from .metrics_pane import VerticalHeader
from .observe import observe, observe_now
from .recognition_form import RecognitionForm, choose, combo
from .recording_ranking import RecordingRanking
from .workers import JobRunner


def cell_colour(fraction: float) -> tuple[QColor, QColor]:
    """Background from the share of the row's recordings in the cell, and a readable text colour."""
    [(r, g, b)] = colormap_rgb(CONFUSION_COLORMAP, [0.08 + 0.85 * min(max(float(fraction), 0.0), 1.0)])
    background = QColor.fromRgbF(r, g, b)
    text = QColor("white") if 0.299 * r + 0.587 * g + 0.114 * b < 0.55 else QColor(DARK_TEXT)
    return background, text


def _local_bvh(event) -> Path | None:
    """The first local .bvh file of a drag-and-drop event."""
    mime = event.mimeData()
    for url in mime.urls() if mime.hasUrls() else ():
        if url.isLocalFile() and url.toLocalFile().lower().endswith(".bvh") and Path(url.toLocalFile()).is_file():
            return Path(url.toLocalFile())
    return None


class RecognitionView(QWidget):
    """The Recognition page over its ``RecognitionModel``: it shows the model and sends it commands."""

    busyChanged = Signal(bool)  # the model's ``busy``

    def __init__(self, model: RecognitionModel | None = None, parent: QWidget | None = None):
        super().__init__(parent)
        self.model = model or RecognitionModel()
        self.jobs = JobRunner("recognition", self)
        self.model.set_background(self.jobs)

        layout = QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.addLayout(self._create_form())
        results = QSplitter(Qt.Horizontal)
        for widget, stretch in (
            (self._create_heatmap(), 4),
            (self._create_cell_list(), 2),
            (self._create_recording_panel(), 3),
        ):
            results.addWidget(widget)
            results.setStretchFactor(results.count() - 1, stretch)
        layout.addWidget(results, 1)
        app = QCoreApplication.instance()
        if app is not None:
            app.aboutToQuit.connect(self.shutdown)
        self.setAcceptDrops(True)
        self._observe_model()

    def _observe_model(self) -> None:
        model, events = self.model, self.model.events
        observe_now(self, events.settings, self.form.show_settings, model.settings)
        observe_now(self, events.folder, lambda folder: self.form.set_start_folder(folder), model.folder)
        observe(self, events.run, lambda _run: self._fill_heatmap())
        observe(self, events.cell, lambda _cell: self._fill_cell())
        observe(self, events.verdict, self.recording_panel.show_verdict)
        observe(self, events.beside, lambda beside: choose(self.beside_box, beside))
        observe(self, events.status, lambda _text: self._show_status())
        observe(self, events.status_detail, lambda _text: self._show_status())
        observe(self, events.progress, lambda _progress: self._show_progress())
        observe(self, events.busy, self._busy_changed)
        observe(self, events.role_editing, self._open_roles_editor)
        self._show_progress()
        self._update_enabled()

    # ----- construction -------------------------------------------------------------------------
    def _create_form(self) -> QVBoxLayout:
        self.form = RecognitionForm()
        self.form.editRolesRequested.connect(lambda: self.model.edit_roles())
        self.form.settingsEdited.connect(lambda settings: self.model.set_settings(settings))
        self.status = QLabel("")
        self.status.setObjectName("recognitionStatus")
        self.status.setTextInteractionFlags(Qt.TextSelectableByMouse)
        column = QVBoxLayout()
        column.addWidget(self.form)
        column.addLayout(self._create_actions())
        column.addWidget(self.status)
        return column

    def _create_actions(self) -> QHBoxLayout:
        self.run_button = QPushButton("Classify")
        self.run_button.clicked.connect(lambda: self.model.run_classification())
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.clicked.connect(lambda: self.model.cancel())
        self.progress_bar = QProgressBar()
        self.progress_bar.setTextVisible(True)
        self.open_recording_button = QPushButton("Classify a recording…", toolTip="Or drop a BVH file on this tab")
        self.open_recording_button.clicked.connect(self._ask_recording)
        row = QHBoxLayout()
        for widget, stretch in (
            (self.run_button, 0),
            (self.cancel_button, 0),
            (self.progress_bar, 1),
            (self.open_recording_button, 0),
        ):
            row.addWidget(widget, stretch)
        return row

    def _create_heatmap(self) -> QWidget:
        self.accuracy_label = QLabel("No run yet.")
        self.accuracy_label.setObjectName("recognitionAccuracy")
        self.accuracy_label.setWordWrap(True)
        self.heatmap = QTableWidget(0, 0)
        self.heatmap.setEditTriggers(QTableWidget.NoEditTriggers)
        self.heatmap.setSelectionMode(QTableWidget.SingleSelection)
        self.heatmap.setToolTip("Rows: true class; columns: assigned class. Click a cell to list its recordings.")
        self.heatmap.cellClicked.connect(self.select_cell)
        self.heatmap.setMinimumHeight(240)
        self.heatmap.setHorizontalHeader(VerticalHeader(self.heatmap))  # narrow columns: a dozen classes fit
        self.heatmap.horizontalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.heatmap.verticalHeader().setSectionResizeMode(QHeaderView.Stretch)
        hint = QLabel("rows: true class · columns: assigned class", wordWrap=True)
        hint.setStyleSheet(f"QLabel {{ color: {HINT_TEXT}; }}")
        return _column(self.accuracy_label, (self.heatmap, 1), hint)

    def _create_cell_list(self) -> QWidget:
        self.cell_label = QLabel("Click a cell of the matrix.")
        self.cell_list = QListWidget()
        self.cell_list.itemDoubleClicked.connect(lambda _: self.show_selected())
        self.beside_box = combo(
            (
                ("beside the template of its own class", Beside.TRUE),
                ("beside the template it was assigned to", Beside.PREDICTED),
            ),
            "Which class template the recording is shown beside",
        )
        self.beside_box.currentIndexChanged.connect(lambda i: self.model.set_beside(self.beside_box.itemData(i)))
        self.show_button = QPushButton("Compare")
        self.show_button.setToolTip("Show the recording beside the template in the Compare tab")
        self.show_button.clicked.connect(self.show_selected)
        row = QHBoxLayout()
        row.addWidget(self.beside_box, 1)
        row.addWidget(self.show_button)
        return _column(self.cell_label, (self.cell_list, 1), row)

    def _create_recording_panel(self) -> QWidget:
        self.recording_panel = RecordingRanking()
        self.recording_panel.compareRequested.connect(lambda label: self.model.compare_verdict(label))
        return self.recording_panel

    # ----- commands from the widgets ------------------------------------------------------------
    def select_cell(self, row: int, column: int) -> None:
        """The recordings of true class ``row`` assigned to class ``column``."""
        if self.model.run is not None:
            classes = self.model.run.evaluation.classes
            self.model.select_cell(classes[row], classes[column])

    def show_selected(self) -> None:
        """The selected recording of the matrix beside a template, in the Compare tab."""
        entry = self.cell_list.currentItem()
        if entry is not None and self.model.run is not None:
            self.model.compare_item(entry.data(Qt.UserRole))

    def shutdown(self) -> None:
        """Stop the worker thread (the main window calls it on close; tests call it too)."""
        self.jobs.shutdown()
        self.model.set_background(RunNow())  # the model outlives this page and its thread

    def _ask_recording(self) -> None:
        path, _ = QFileDialog.getOpenFileName(
            self, "A recording to classify", self.form.start_folder, "BVH files (*.bvh);;All files (*)"
        )
        if path:
            self.model.classify_file(path)

    # ----- drag and drop ------------------------------------------------------------------------
    def dragEnterEvent(self, event) -> None:
        if _local_bvh(event) is not None:
            event.acceptProposedAction()
        else:
            event.ignore()  # a folder goes on to the window, which opens it as a dataset

    def dragMoveEvent(self, event) -> None:
        self.dragEnterEvent(event)

    def dropEvent(self, event) -> None:
        path = _local_bvh(event)
        if path is None:
            event.ignore()
            return
        event.acceptProposedAction()
        self.model.classify_file(path)

    # ----- drawing ------------------------------------------------------------------------------
    def _show_status(self) -> None:
        self.status.setText(self.model.status)
        self.status.setToolTip(self.model.status_detail)

    def _show_progress(self) -> None:
        model, bar = self.model, self.progress_bar
        if model.busy:
            done, total, message = model.progress
            bar.setRange(0, total)  # 0..0: busy, no count yet
            bar.setValue(done)
            bar.setFormat(f"%v/%m  {message[:50]}")
        else:
            shown = model.run is not None or model.verdict is not None
            bar.setRange(0, 1)
            bar.setValue(1 if shown else 0)
            bar.setFormat("%p%" if shown else "")

    def _busy_changed(self, busy: bool) -> None:
        self._show_progress()
        self._update_enabled()
        self.busyChanged.emit(busy)

    def _open_roles_editor(self, editing: RoleEditing | None) -> None:
        if editing is None:
            return
        from .roles_editor import RolesEditor

        folder = self.model.folder or Path(self.model.settings.train).parent
        editor = RolesEditor(editing, self, start_folder=str(folder))
        editor.setAttribute(Qt.WA_DeleteOnClose)
        editor.rolesSaved.connect(lambda path: self.model.use_roles_file(path))
        self.roles_editor = editor
        editor.open()

    def _fill_heatmap(self) -> None:
        e = self.model.run.evaluation
        where = Path(e.train).name if e.protocol != "cross-set" else f"{Path(e.train).name} → {Path(e.test).name}"
        margins = e.margin_summary()
        median = f"; median margin {margins['median_correct']:.2f}" if margins["median_correct"] else ""
        absent = f"; {len(e.absent)} of classes absent from training, not counted" if e.absent else ""
        self.accuracy_label.setText(
            f"<b>{100 * e.accuracy:.1f}%</b> correct ({sum(i.correct for i in e.items)} of {len(e.items)}) — "
            f"{PROTOCOL_NAMES[e.protocol]}, {where}{median}{absent}<br>{e.options.describe()}"
        )
        self.accuracy_label.setToolTip("\n".join(e.notes))
        self._fill_confusion(e.classes, e.confusion)
        self._fill_cell()

    def _fill_cell(self) -> None:
        """The recordings of the cell looked at, each with its distances."""
        self.cell_list.clear()
        cell, run = self.model.cell, self.model.run
        if cell is None or run is None:
            self.cell_label.setText("Click a cell of the matrix.")
            self._update_enabled()
            return
        true, predicted = cell
        items = run.evaluation.items_in_cell(true, predicted)
        for item in items:
            text = f"{item.file}    d(own) {item.distances[true]:.2f}"
            if predicted != true:
                text += f"   d(assigned) {item.distances[predicted]:.2f}"
            entry = QListWidgetItem(text)
            entry.setData(Qt.UserRole, item)
            self.cell_list.addItem(entry)
        if items:
            self.cell_list.setCurrentRow(0)
        what = "recognised as itself" if true == predicted else f"taken for {predicted}"
        self.cell_label.setText(f"{len(items)} recording(s) of {true} {what}")
        self._update_enabled()

    def _fill_confusion(self, classes: list[str], confusion) -> None:
        n = len(classes)
        self.heatmap.clear()
        self.heatmap.setRowCount(n)
        self.heatmap.setColumnCount(n)
        self.heatmap.setHorizontalHeaderLabels([c.replace("_", " ") for c in classes])  # written bottom-up
        self.heatmap.horizontalHeader().updateGeometry()  # its height follows the longest name
        self.heatmap.setVerticalHeaderLabels([c.replace("_", " ") for c in classes])
        totals = confusion.sum(axis=1)
        for r in range(n):
            for c in range(n):
                count = int(confusion[r, c])
                cell = QTableWidgetItem(str(count) if count else "")
                cell.setTextAlignment(Qt.AlignCenter)
                background, text = cell_colour(count / totals[r] if totals[r] else 0.0)
                cell.setBackground(QBrush(background))
                cell.setForeground(QBrush(text))
                font = cell.font()
                font.setBold(r == c)
                cell.setFont(font)
                cell.setToolTip(f"{classes[r]} → {classes[c]}: {count}")
                self.heatmap.setItem(r, c, cell)

    def _update_enabled(self) -> None:
        busy = self.model.busy
        self.run_button.setEnabled(not busy)
        self.cancel_button.setEnabled(busy)
        self.open_recording_button.setEnabled(not busy)
        self.form.set_busy(busy)
        self.show_button.setEnabled(self.cell_list.count() > 0)


def _column(*parts) -> QWidget:
    """Widgets (or (widget, stretch), or layouts) stacked in a margin-less column."""
    box = QWidget()
    col = QVBoxLayout(box)
    col.setContentsMargins(0, 0, 0, 0)
    for part in parts:
        widget, stretch = part if isinstance(part, tuple) else (part, 0)
        if isinstance(widget, QWidget):
            col.addWidget(widget, stretch)
        else:
            col.addLayout(widget)
    return box

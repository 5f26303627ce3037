"""The recognition tab: a training set (and test set), the classifier's settings and roles, a
confusion-matrix heatmap with the recordings behind each cell, and any single recording dropped
on the tab (or opened) ranked against the training set's classes; any of them goes beside its
template in the Compare tab with one click.

What is computed lives in ``mocap_studio.recognition`` (Qt-free: ``settings`` holds what the
form asks for and classifies a file, ``comparison_template`` and ``compare_scene`` make what
the Compare tab shows, ``role_editing`` the roles editor's model); this module fills the form,
submits worker jobs (``gui.workers``) and shows their results. The view never blocks.
"""

from __future__ import annotations

import logging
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

from ..recognition.compare_scene import CompareScene
from ..recognition.comparison_template import ComparisonTemplates
from ..recognition.role_editing import RoleEditing
from ..recognition.settings import PROTOCOL_NAMES, Recognisers, RecognitionSettings
from ..recognition.templates import TemplateCache
from ..render.palette import CONFUSION_COLORMAP, DARK_TEXT, HINT_TEXT, colormap_rgb
from ..review.view_state import Page
from .metrics_pane import VerticalHeader
from .recognition_form import RecognitionForm, combo
from .recording_ranking import RecordingRanking
from .workers import JobRunner

log = logging.getLogger(__name__)
STATUS_REASONS = 2  # skipped files named in the status line (all of them in its tooltip)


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
    runFinished = Signal()  # current_run holds the result
    recordingClassified = Signal()  # verdict holds the result
    busyChanged = Signal(bool)

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self._dataset_root: Path | None = None
        self.current_run = None  # recognition.classifier.RecognitionRun
        self._run_settings: RecognitionSettings | None = None  # what current_run was made with
        self.verdict = None  # recognition.settings.Verdict of the last single recording
        self._jobs: dict[int, str] = {}  # open job -> "run" | "recording" | "pair" | "roles"
        self._compare_view = None  # the Compare tab (show_comparisons_in)
        self._view_model = None
        # templates reused by later runs and dropped files; used on the worker thread only
        self.template_cache = TemplateCache()
        self.recognisers = Recognisers(self.template_cache)
        self.comparisons = ComparisonTemplates()  # the complete templates shown beside a recording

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

        self.jobs = JobRunner("recognition", self)
        self.jobs.progress.connect(self._on_progress)
        self.jobs.finished.connect(self._on_finished)
        self.jobs.failed.connect(self._on_failed)
        self.jobs.cancelled.connect(self._on_cancelled)
        app = QCoreApplication.instance()
        if app is not None:
            app.aboutToQuit.connect(self.shutdown)
        self.setAcceptDrops(True)
        self._update_enabled()

    # ----- construction -------------------------------------------------------------------------
    def _create_form(self) -> QVBoxLayout:
        self.form = RecognitionForm()
        self.form.editRolesRequested.connect(self.edit_roles)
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
        self.run_button.clicked.connect(self.run)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.clicked.connect(self.cancel)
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
            (("beside the template of its own class", "true"), ("beside the template it was assigned to", "predicted")),
            "Which class template the recording is shown beside",
        )
        self.show_button = QPushButton("Compare")
        self.show_button.setToolTip("Show the recording beside the template in the Compare tab")
        self.show_button.clicked.connect(self.show_selected)
        row = QHBoxLayout()
        row.addWidget(self.beside_box, 1)
        row.addWidget(self.show_button)
        return _column(self.cell_label, (self.cell_list, 1), row)

    def _create_recording_panel(self) -> QWidget:
        self.recording_panel = RecordingRanking()
        self.recording_panel.compareRequested.connect(self.compare_with)
        return self.recording_panel

    # ----- public API ---------------------------------------------------------------------------
    def set_dataset_root(self, path) -> None:
        """The open dataset becomes the training set (and the folder the dialogs start in)."""
        self._dataset_root = Path(path) if path else None
        self.form.start_folder = str(path) if path else ""
        if path:
            self.form.train_edit.setText(str(path))

    def show_comparisons_in(self, compare_view, view_model=None) -> None:
        """Where "Compare" shows a pair (the Compare tab's view) and the view model whose page
        is switched to it (``review.view_state.ReviewView``)."""
        self._compare_view, self._view_model = compare_view, view_model

    @property
    def busy(self) -> bool:
        return any(kind in ("run", "recording") for kind in self._jobs.values())

    def settings(self) -> RecognitionSettings:
        return self.form.settings()

    def run(self) -> None:
        if self.busy:
            return
        settings = self.settings()
        if settings.problem():
            self.status.setText(settings.problem())
            return
        cache = self.template_cache
        self._submit(
            "run",
            lambda progress, cancel: (settings, settings.run(cache, progress, cancel)),
            f"Classifying ({settings.options().describe()})…",
        )

    def classify_file(self, path) -> None:
        """Rank the training set's classes for one recording (the current settings' templates)."""
        if self.busy:
            self.status.setText("Wait for the current classification to finish (or cancel it).")
            return
        settings, run, run_settings, recognisers = (
            self.settings(),
            self.current_run,
            self._run_settings,
            self.recognisers,
        )
        self._submit(
            "recording",
            lambda progress, cancel: recognisers.classify_file(path, settings, run, run_settings, progress, cancel),
            f"Classifying {Path(path).name}…",
        )

    def cancel(self) -> None:
        for job, kind in list(self._jobs.items()):
            if kind in ("run", "recording"):
                self.jobs.cancel(job)
                self.status.setText("Cancelling…")

    def select_cell(self, row: int, column: int) -> None:
        """List the recordings of true class ``row`` assigned to class ``column``."""
        if self.current_run is None:
            return
        evaluation = self.current_run.evaluation
        true, predicted = evaluation.classes[row], evaluation.classes[column]
        items = evaluation.items_in_cell(true, predicted)
        self.cell_list.clear()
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

    def show_selected(self) -> None:
        """The selected recording of the matrix beside a template, in the Compare tab."""
        entry = self.cell_list.currentItem()
        if entry is None or self.current_run is None:
            return
        item = entry.data(Qt.UserRole)
        label = item.true if self.beside_box.currentData() == "true" else item.predicted
        run, comparisons = self.current_run, self.comparisons
        self._compare(lambda: comparisons.pair(run, item.file, label), f"{item.file} beside the {label} template")

    def compare_with(self, label: str | None = None) -> None:
        """The last single recording beside the nearest template of ``label`` (None: the winner's)."""
        verdict = self.verdict
        if verdict is None:
            return
        label = label or verdict.decision.predicted
        members = list(verdict.decision.templates[label].members)
        options, comparisons = verdict.options, self.comparisons
        self._compare(
            lambda: comparisons.beside(
                verdict.recording, verdict.name, members, label, options.method, options.base, roles=verdict.roles
            ),
            f"{verdict.name} beside the {label} template",
        )

    def edit_roles(self) -> None:
        """Open the roles editor on the training set's first skeleton (read on the worker)."""
        train, roles = self.form.train_edit.text().strip(), self.form.roles_edit.text().strip()
        if not train:
            self.status.setText("Choose a training set first: its skeleton's roles are edited.")
            return
        self._submit(
            "roles",
            lambda progress, cancel: RoleEditing.of_training_set(train, roles or None),
            "Reading the training skeleton…",
        )

    def use_roles_file(self, path: str) -> None:
        self.form.roles_edit.setText(str(path))
        self.status.setText(f"Roles from {path} are used from the next classification on.")

    def shutdown(self) -> None:
        """Stop the worker thread (the main window calls it on close; tests call it too)."""
        self.jobs.shutdown()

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
        self.classify_file(path)

    # ----- worker jobs --------------------------------------------------------------------------
    def _submit(self, kind: str, work, message: str) -> None:
        self._jobs[self.jobs.submit(work)] = kind
        self.status.setText(message)
        self.status.setToolTip("")
        if kind in ("run", "recording"):
            self.progress_bar.setRange(0, 0)
            self._update_enabled()
            self.busyChanged.emit(True)

    def _compare(self, make_pair, what: str) -> None:
        if self._compare_view is None:
            self.status.setText("No Compare view to show the comparison in.")
            return

        def pair_and_align(progress, cancel):
            pair = make_pair()
            return pair, CompareScene.build(pair.template, pair.recording)

        self._submit("pair", pair_and_align, f"Building the template to show {what}…")

    def _on_progress(self, job: int, done: int, total: int, message: str) -> None:
        if self._jobs.get(job) in ("run", "recording"):
            self.progress_bar.setRange(0, total)
            self.progress_bar.setValue(done)
            self.progress_bar.setFormat(f"%v/%m  {message[:50]}")

    def _on_finished(self, job: int) -> None:
        kind, outcome = self._jobs.pop(job, None), self.jobs.take(job)
        self.status.setText("")
        if kind == "run":
            self._run_settings, self.current_run = outcome
            self._fill_heatmap()
            self._say_skipped(self.current_run.evaluation.skipped)
        elif kind == "recording":
            self.verdict = outcome
            self.recording_panel.show_verdict(outcome)
        elif kind == "pair":
            self._show_pair(*outcome)
        elif kind == "roles":
            self._open_roles_editor(outcome)
        self._job_ended(kind)
        if kind == "run":
            self.runFinished.emit()
        elif kind == "recording":
            self.recordingClassified.emit()

    def _on_failed(self, job: int, message: str, details: str) -> None:
        if details:
            log.error("recognition job failed:\n%s", details)  # a bug, not the user's input
        kind = self._jobs.pop(job, None)
        what = {
            "run": "classify",
            "recording": "classify the recording",
            "pair": "build the template",
            "roles": "read the training skeleton",
        }.get(kind, "finish")
        self.status.setText(f"Could not {what}: {message}")
        self.status.setToolTip(message)
        self._job_ended(kind)

    def _on_cancelled(self, job: int) -> None:
        kind = self._jobs.pop(job, None)
        self.status.setText("Cancelled; the previous result is kept.")
        self._job_ended(kind)

    def _job_ended(self, kind: str | None) -> None:
        if kind in ("run", "recording"):
            self.progress_bar.setRange(0, 1)
            self.progress_bar.setValue(1 if self.current_run or self.verdict else 0)
            self.progress_bar.setFormat("%p%" if self.current_run or self.verdict else "")
            self._update_enabled()
            self.busyChanged.emit(False)

    def _show_pair(self, pair, scene) -> None:
        self._compare_view.show_scene(
            scene, template_name=pair.template_name, recording_name=pair.recording_name, method=pair.method
        )
        if self._view_model is not None:
            self._view_model.set_page(Page.COMPARE)

    def _open_roles_editor(self, editing: RoleEditing) -> None:
        from .roles_editor import RolesEditor

        editor = RolesEditor(
            editing, self, start_folder=str(self._dataset_root or Path(self.form.train_edit.text()).parent)
        )
        editor.setAttribute(Qt.WA_DeleteOnClose)
        editor.rolesSaved.connect(self.use_roles_file)
        self.roles_editor = editor
        editor.open()

    # ----- drawing ------------------------------------------------------------------------------
    def _say_skipped(self, skipped: list[str]) -> None:
        if skipped:
            more = f" (and {len(skipped) - STATUS_REASONS} more)" if len(skipped) > STATUS_REASONS else ""
            self.status.setText("Not used: " + "; ".join(s[:160] for s in skipped[:STATUS_REASONS]) + more)
            self.status.setToolTip("\n".join(skipped))

    def _fill_heatmap(self) -> None:
        e = self.current_run.evaluation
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
        self.cell_list.clear()
        self.cell_label.setText("Click a cell of the matrix.")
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
        busy = self.busy
        self.run_button.setEnabled(not busy)
        self.cancel_button.setEnabled(busy)
        self.open_recording_button.setEnabled(not busy)
        self.form.set_busy(busy)
        self.show_button.setEnabled(self.cell_list.count() > 0)

    def _ask_recording(self) -> None:
        path, _ = QFileDialog.getOpenFileName(
            self, "A recording to classify", self.form.start_folder, "BVH files (*.bvh);;All files (*)"
        )
        if path:
            self.classify_file(path)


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

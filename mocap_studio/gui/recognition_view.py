"""The recognition tab: train and test sets, protocol and method, a confusion-matrix heatmap,
the recordings behind each cell, and any of them beside its template in the compare view.

Classification, and building the template a recording is shown beside, run as worker jobs
(``gui.workers``); the view never blocks. What is computed lives in ``mocap_studio.recognition``
(Qt-free: the classifier, ``comparison_template``, ``compare_scene``); this module only asks
for it and shows it.
"""

from __future__ import annotations

import logging
from pathlib import Path

from PySide6.QtCore import QCoreApplication, Qt, Signal
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import (
    QComboBox,
    QFileDialog,
    QFormLayout,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QLineEdit,
    QListWidget,
    QListWidgetItem,
    QProgressBar,
    QPushButton,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QToolButton,
    QVBoxLayout,
    QWidget,
)

from ..recognition.classifier import FEATURE_MODES, RecognitionRun, TemplateCache, run_recognition, with_method
from ..recognition.compare_scene import CompareScene
from ..recognition.comparison_template import ComparisonTemplates
from ..recognition.report import class_caption
from ..render.palette import CONFUSION_COLORMAP, DARK_TEXT, HINT_TEXT, colormap_rgb
from .compare_view import CompareView
from .workers import JobRunner

log = logging.getLogger(__name__)
PROTOCOL_CHOICES = (("Leave-one-out within the training set", "loo"), ("Training set → test set", "cross-set"))
METHOD_CHOICES = (("LA (Kalman)", "la"), ("NA (DBA)", "na"))
FEATURE_CHOICES = (
    ("Paper: the twelve angles", "paper"),
    ("Improved: smoothed, centred angles and their rates", "improved"),
)


def cell_colour(fraction: float) -> tuple[QColor, QColor]:
    """Background from the share of the row's recordings in the cell, and a readable text colour."""
    [(r, g, b)] = colormap_rgb(CONFUSION_COLORMAP, [0.08 + 0.85 * min(max(float(fraction), 0.0), 1.0)])
    background = QColor.fromRgbF(r, g, b)
    text = QColor("white") if 0.299 * r + 0.587 * g + 0.114 * b < 0.55 else QColor(DARK_TEXT)
    return background, text


class RecognitionView(QWidget):
    runFinished = Signal()  # current_run holds the result
    busyChanged = Signal(bool)

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self._dataset_root: Path | None = None
        self.current_run: RecognitionRun | None = None
        self._busy = False
        self._classifying: int | None = None  # the job numbers this view waits for
        self._pairing: int | None = None
        self.template_cache = TemplateCache()  # classifier templates, reused by later runs (used on the worker only)
        self.comparisons = ComparisonTemplates()  # the same for the templates shown beside a recording

        layout = QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.addLayout(self._create_form())
        splitter = QSplitter(Qt.Vertical)
        upper = QSplitter(Qt.Horizontal)
        upper.addWidget(self._create_heatmap())
        upper.addWidget(self._create_cell_list())
        upper.setStretchFactor(0, 3)
        upper.setStretchFactor(1, 2)
        splitter.addWidget(upper)
        self.compare_view = CompareView()
        splitter.addWidget(self.compare_view)
        splitter.setStretchFactor(0, 2)
        splitter.setStretchFactor(1, 3)
        splitter.setSizes([360, 540])
        layout.addWidget(splitter, 1)

        self.jobs = JobRunner("recognition", self)
        self.jobs.progress.connect(self._on_progress)
        self.jobs.finished.connect(self._on_finished)
        self.jobs.failed.connect(self._on_failed)
        self.jobs.cancelled.connect(self._on_cancelled)
        app = QCoreApplication.instance()
        if app is not None:
            app.aboutToQuit.connect(self.shutdown)
        self._update_enabled()

    # ----- construction -------------------------------------------------------------------------
    def _path_row(self, edit: QLineEdit, title: str) -> QHBoxLayout:
        row = QHBoxLayout()
        row.addWidget(edit, 1)
        button = QToolButton(text="…", toolTip=f"Choose the {title.lower()}")
        button.clicked.connect(lambda: self._ask_folder(edit, title))
        row.addWidget(button)
        return row

    def _create_form(self) -> QVBoxLayout:
        self.train_edit = QLineEdit(placeholderText="folder whose technique groups are the classes")
        self.test_edit = QLineEdit(placeholderText="folder with recordings to classify (cross-set)")
        self.protocol_box = QComboBox()
        for text, value in PROTOCOL_CHOICES:
            self.protocol_box.addItem(text, value)
        self.protocol_box.currentIndexChanged.connect(self._update_enabled)
        self.method_box = QComboBox(toolTip="Averaging that makes each class template")
        for text, value in METHOD_CHOICES:
            self.method_box.addItem(text, value)
        self.features_box = QComboBox(toolTip="What the DTW compares")
        for text, value in FEATURE_CHOICES:
            self.features_box.addItem(text, value)
        self.classes_edit = QLineEdit(placeholderText="regular expression, e.g. geri (empty: every group)")
        self.run_button = QPushButton("Classify")
        self.run_button.clicked.connect(self.run)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.clicked.connect(self.cancel)
        self.progress_bar = QProgressBar()
        self.progress_bar.setTextVisible(True)
        self.status = QLabel("")
        self.status.setObjectName("recognitionStatus")
        self.status.setWordWrap(True)

        form = QFormLayout()
        form.addRow("Training set", self._path_row(self.train_edit, "Training set"))
        form.addRow("Test set", self._path_row(self.test_edit, "Test set"))
        options = QHBoxLayout()
        for label, widget in (("Protocol", self.protocol_box), ("Templates", self.method_box),
                              ("Features", self.features_box)):  # fmt: skip
            options.addWidget(QLabel(label))
            options.addWidget(widget)
        options.addWidget(QLabel("Classes"))
        options.addWidget(self.classes_edit, 1)
        form.addRow(options)
        actions = QHBoxLayout()
        actions.addWidget(self.run_button)
        actions.addWidget(self.cancel_button)
        actions.addWidget(self.progress_bar, 1)
        form.addRow(actions)
        column = QVBoxLayout()
        column.addLayout(form)
        column.addWidget(self.status)
        return column

    def _create_heatmap(self) -> QWidget:
        self.accuracy_label = QLabel("No run yet.")
        self.accuracy_label.setObjectName("recognitionAccuracy")
        self.heatmap = QTableWidget(0, 0)
        self.heatmap.setEditTriggers(QTableWidget.NoEditTriggers)
        self.heatmap.setSelectionMode(QTableWidget.SingleSelection)
        self.heatmap.setToolTip("Rows: true class; columns: assigned class. Click a cell to list its recordings.")
        self.heatmap.cellClicked.connect(self.select_cell)
        self.heatmap.setMinimumHeight(240)
        self.heatmap.horizontalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.heatmap.verticalHeader().setSectionResizeMode(QHeaderView.Stretch)
        box = QWidget()
        col = QVBoxLayout(box)
        col.setContentsMargins(0, 0, 0, 0)
        col.addWidget(self.accuracy_label)
        col.addWidget(self.heatmap, 1)
        hint = QLabel("rows: true class · columns: assigned class")
        hint.setStyleSheet(f"QLabel {{ color: {HINT_TEXT}; }}")
        col.addWidget(hint)
        return box

    def _create_cell_list(self) -> QWidget:
        self.cell_label = QLabel("Click a cell of the matrix.")
        self.cell_list = QListWidget()
        self.cell_list.itemDoubleClicked.connect(lambda _: self.show_selected())
        self.beside_box = QComboBox(toolTip="Which class template the recording is shown beside")
        self.beside_box.addItem("beside the template of its own class", "true")
        self.beside_box.addItem("beside the template it was assigned to", "predicted")
        self.show_button = QPushButton("Show beside template")
        self.show_button.clicked.connect(self.show_selected)
        box = QWidget()
        col = QVBoxLayout(box)
        col.setContentsMargins(0, 0, 0, 0)
        col.addWidget(self.cell_label)
        col.addWidget(self.cell_list, 1)
        row = QHBoxLayout()
        row.addWidget(self.beside_box, 1)
        row.addWidget(self.show_button)
        col.addLayout(row)
        return box

    # ----- public API ---------------------------------------------------------------------------
    def set_dataset_root(self, path) -> None:
        """The open dataset becomes the training set (and the folder the dialogs start in)."""
        self._dataset_root = Path(path) if path else None
        self.compare_view.set_dataset_root(path)
        if path:
            self.train_edit.setText(str(path))

    @property
    def busy(self) -> bool:
        return self._busy

    def run(self) -> None:
        if self._busy:
            return
        train = self.train_edit.text().strip()
        protocol = self.protocol_box.currentData()
        test = self.test_edit.text().strip() if protocol == "cross-set" else None
        if not train:
            self.status.setText("Choose a training set first.")
            return
        if protocol == "cross-set" and not test:
            self.status.setText("Choose a test set for the cross-set protocol.")
            return
        options = with_method(FEATURE_MODES[self.features_box.currentData()], self.method_box.currentData())
        classes, cache = self.classes_edit.text().strip(), self.template_cache
        self._set_busy(True)
        self.status.setText(f"Classifying ({options.describe()})…")
        self.progress_bar.setRange(0, 0)
        self._classifying = self.jobs.submit(
            lambda progress, cancel: run_recognition(
                train, test_root=test, classes=classes, options=options, cache=cache, progress=progress, cancel=cancel
            )
        )

    def cancel(self) -> None:
        if self._busy:
            self.jobs.cancel(self._classifying)
            self.status.setText("Cancelling…")

    def select_cell(self, row: int, column: int) -> None:
        """List the recordings of true class ``row`` assigned to class ``column``."""
        if self.current_run is None:
            return
        evaluation = self.current_run.evaluation
        true, predicted = evaluation.classes[row], evaluation.classes[column]
        items = evaluation.items_in_cell(true, predicted)
        self._cell = (row, column)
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
        entry = self.cell_list.currentItem()
        if entry is None or self.current_run is None:
            return
        item = entry.data(Qt.UserRole)
        label = item.true if self.beside_box.currentData() == "true" else item.predicted
        self.status.setText(f"Building the {label} template to show {item.file} beside it…")
        run, comparisons = self.current_run, self.comparisons

        def pair_and_align(progress, cancel):
            pair = comparisons.pair(run, item.file, label)
            return pair, CompareScene.build(pair.template, pair.recording)

        self._pairing = self.jobs.submit(pair_and_align)

    def shutdown(self) -> None:
        """Stop the worker thread (the main window calls it on close; tests call it too)."""
        self.jobs.shutdown()
        self.compare_view.shutdown()

    # ----- worker signals -----------------------------------------------------------------------
    def _on_progress(self, job: int, done: int, total: int, message: str) -> None:
        if job != self._classifying:
            return
        self.progress_bar.setRange(0, total)
        self.progress_bar.setValue(done)
        self.progress_bar.setFormat(f"%v/%m  {message[:50]}")

    def _on_finished(self, job: int) -> None:
        outcome = self.jobs.take(job)
        if job == self._classifying:
            self._classifying = None
            self._set_busy(False)
            self.current_run = outcome
            self._fill_heatmap()
            skipped = outcome.evaluation.skipped
            self.status.setText("; ".join(skipped[:3]) if skipped else "")
            self.runFinished.emit()
        elif job == self._pairing:
            pair, scene = outcome
            self.status.setText("")
            self.compare_view.show_scene(
                scene, template_name=pair.template_name, recording_name=pair.recording_name, method=pair.method
            )

    def _on_failed(self, job: int, message: str, details: str) -> None:
        if details:
            log.error("recognition job failed:\n%s", details)  # a bug, not the user's input
        if job == self._classifying:
            self._classifying = None
            self._set_busy(False)
            self.status.setText(f"Could not classify: {message}")
        elif job == self._pairing:
            self.status.setText(f"Could not build the template: {message}")

    def _on_cancelled(self, job: int) -> None:
        if job == self._classifying:
            self._classifying = None
            self._set_busy(False)
            self.status.setText("Cancelled; the previous result is kept.")

    # ----- drawing ------------------------------------------------------------------------------
    def _fill_heatmap(self) -> None:
        e = self.current_run.evaluation
        confusion = e.confusion
        n = len(e.classes)
        where = f"within {Path(e.train).name}" if e.protocol == "loo" else f"{Path(e.train).name} → {Path(e.test).name}"
        self.accuracy_label.setText(
            f"<b>{100 * e.accuracy:.1f}%</b> correct ({sum(i.correct for i in e.items)} of {len(e.items)}) — "
            f"{'leave-one-out' if e.protocol == 'loo' else 'cross-set'} {where}; {e.options.describe()}"
        )
        self.heatmap.clear()
        self.heatmap.setRowCount(n)
        self.heatmap.setColumnCount(n)
        captions = ["\n".join(part for part in class_caption(c) if part) for c in e.classes]
        self.heatmap.setHorizontalHeaderLabels(captions)
        self.heatmap.setVerticalHeaderLabels([c.replace("_", " ") for c in e.classes])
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
                cell.setToolTip(f"{e.classes[r]} → {e.classes[c]}: {count}")
                self.heatmap.setItem(r, c, cell)
        self.cell_list.clear()
        self.cell_label.setText("Click a cell of the matrix.")
        self._update_enabled()

    def _set_busy(self, busy: bool) -> None:
        self._busy = busy
        if not busy:
            self.progress_bar.setRange(0, 1)
            self.progress_bar.setValue(1 if self.current_run else 0)
            self.progress_bar.setFormat("%p%" if self.current_run else "")
        self._update_enabled()
        self.busyChanged.emit(busy)

    def _update_enabled(self) -> None:
        busy = self._busy
        self.run_button.setEnabled(not busy)
        self.cancel_button.setEnabled(busy)
        cross = self.protocol_box.currentData() == "cross-set"
        self.test_edit.setEnabled(cross)
        for widget in (self.train_edit, self.protocol_box, self.method_box, self.features_box, self.classes_edit):
            widget.setEnabled(not busy)
        self.show_button.setEnabled(self.cell_list.count() > 0)

    def _ask_folder(self, edit: QLineEdit, title: str) -> None:
        start = edit.text() or (str(self._dataset_root) if self._dataset_root else "")
        path = QFileDialog.getExistingDirectory(self, title, start)
        if path:
            edit.setText(path)

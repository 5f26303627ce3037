"""The recognition tab: train and test sets, protocol and method, a confusion-matrix heatmap,
the recordings behind each cell, and any of them beside its template in the compare view.

Classification and template building run in a worker QObject living in a QThread and talk to
the view by signals only; the view never blocks. What is computed lives in
``mocap_studio.recognition.classifier`` (Qt-free); this module only asks for it and shows it.
"""

from __future__ import annotations

import logging
import threading
import traceback
from pathlib import Path

import numpy as np
from PySide6.QtCore import QCoreApplication, QObject, Qt, QThread, Signal, Slot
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

from ..core.errors import MocapInputError
from ..recognition.classifier import (
    FEATURE_MODES,
    ClassificationCancelled,
    RecognitionRun,
    TemplateCache,
    full_template,
    run_recognition,
    with_method,
)
from ..recognition.report import class_caption
from .compare_view import CompareView
from .gui_thread_gc import collect_on_gui_thread

log = logging.getLogger(__name__)
PROTOCOL_CHOICES = (("Leave-one-out within the training set", "loo"), ("Training set → test set", "cross-set"))
METHOD_CHOICES = (("LA (Kalman)", "la"), ("NA (DBA)", "na"))
FEATURE_CHOICES = (
    ("Paper: the twelve angles", "paper"),
    ("Improved: smoothed, centred angles and their rates", "improved"),
)
HEATMAP = "Blues"


def cell_colour(fraction: float) -> tuple[QColor, QColor]:
    """Background from the share of the row's recordings in the cell, and a readable text colour."""
    from matplotlib import colormaps

    r, g, b, _ = colormaps[HEATMAP](0.08 + 0.85 * float(np.clip(fraction, 0, 1)))
    background = QColor.fromRgbF(r, g, b)
    text = QColor("white") if 0.299 * r + 0.587 * g + 0.114 * b < 0.55 else QColor("#1b1f24")
    return background, text


class RecognitionWorker(QObject):
    """Runs classifications and builds display templates off the GUI thread.

    Signals carry only numbers and text: requests and results are handed over in a locked dict
    (``submit`` / ``take``), so no Python object crosses threads inside a queued Qt signal (the
    PySide6 in use loses references that way; see ``gui.none_refcount_guard``).
    """

    progress = Signal(int, int, str)
    finished = Signal(int)  # request number; take() gives the RecognitionRun
    failed = Signal(int, str)
    cancelled = Signal(int)
    template_ready = Signal(int)  # request number; take() gives (template, recording, names)
    template_failed = Signal(int, str)

    def __init__(self):
        super().__init__()
        self._cancel = threading.Event()
        self._lock = threading.Lock()
        self._requests: dict[int, dict] = {}
        self._results: dict[int, object] = {}
        self._cache = TemplateCache()  # classifier templates, reused by later runs
        self._full_templates: dict[tuple, object] = {}

    def submit(self, number: int, request: dict) -> None:
        with self._lock:
            self._requests[number] = request

    def take(self, number: int):
        with self._lock:
            return self._results.pop(number, None)

    def _request(self, number: int) -> dict:
        with self._lock:
            return self._requests.pop(number)

    def _deliver(self, number: int, result) -> None:
        with self._lock:
            self._results[number] = result

    def request_cancel(self) -> None:
        self._cancel.set()

    @Slot(int)
    def run(self, number: int) -> None:
        """Exactly one of finished, failed or cancelled per request, whatever happens."""
        self._cancel.clear()
        request = self._request(number)
        try:
            result = run_recognition(
                request["train"],
                test_root=request.get("test"),
                classes=request.get("classes", ""),
                options=request["options"],
                cache=self._cache,
                progress=lambda d, t, m: self.progress.emit(int(d), int(t), str(m)),
                cancel=self._cancel.is_set,
            )
        except ClassificationCancelled:
            self.cancelled.emit(number)
        except MocapInputError as exc:
            self.failed.emit(number, exc.describe())
        except Exception as exc:  # noqa: BLE001 - the thread must survive anything and say what happened
            log.error("recognition failed:\n%s", traceback.format_exc())
            self.failed.emit(number, f"{type(exc).__name__}: {exc}")
        else:
            self._deliver(number, result)
            self.finished.emit(number)

    @Slot(int)
    def build_template(self, number: int) -> None:
        request = self._request(number)
        run: RecognitionRun = request["run"]
        file, label = request["file"], request["label"]
        method = run.evaluation.method
        try:
            members = run.template_members(file, label)
            key = (method, tuple(m.identity for m in members))
            if key not in self._full_templates:
                self._full_templates[key] = full_template(members, method, label)
            item = run.item(file)
            without = " without it" if run.test is None and label == item.label else ""
            name = f"{label} {method.upper()} template ({len(members)} recordings{without})"
        except MocapInputError as exc:
            self.template_failed.emit(number, exc.describe())
        except Exception as exc:  # noqa: BLE001
            log.error("template failed:\n%s", traceback.format_exc())
            self.template_failed.emit(number, f"{type(exc).__name__}: {exc}")
        else:
            self._deliver(number, (self._full_templates[key], item.recording, name, file))
            self.template_ready.emit(number)


class RecognitionView(QWidget):
    runFinished = Signal()  # current_run holds the result
    busyChanged = Signal(bool)
    _start = Signal(int)
    _start_template = Signal(int)

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self._dataset_root: Path | None = None
        self._run: RecognitionRun | None = None
        self._busy = False
        self._cell: tuple[int, int] | None = None
        self._number = 0  # requests to the worker
        collect_on_gui_thread()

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

        self._thread = QThread()
        self._thread.setObjectName("recognition")
        self._worker = RecognitionWorker()
        self._worker.moveToThread(self._thread)
        self._start.connect(self._worker.run)
        self._start_template.connect(self._worker.build_template)
        self._worker.progress.connect(self._on_progress)
        self._worker.finished.connect(self._on_finished)
        self._worker.failed.connect(self._on_failed)
        self._worker.cancelled.connect(self._on_cancelled)
        self._worker.template_ready.connect(self._on_template_ready)
        self._worker.template_failed.connect(self._on_template_failed)
        self._thread.start()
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
        hint.setStyleSheet("QLabel { color: #6c757d; }")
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

    @property
    def current_run(self) -> RecognitionRun | None:
        return self._run

    def configure(self, *, train=None, test=None, protocol=None, method=None, features=None, classes=None) -> None:
        """Set the form from code (tests, the main window's session)."""
        if train is not None:
            self.train_edit.setText(str(train))
        if test is not None:
            self.test_edit.setText(str(test))
        for box, value in ((self.protocol_box, protocol), (self.method_box, method), (self.features_box, features)):
            if value is not None:
                index = box.findData(value)
                if index < 0:
                    raise ValueError(f"unknown choice {value!r}")
                box.setCurrentIndex(index)
        if classes is not None:
            self.classes_edit.setText(classes)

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
        self._set_busy(True)
        self.status.setText(f"Classifying ({options.describe()})…")
        self.progress_bar.setRange(0, 0)
        self._send(self._start, {"train": train, "test": test, "classes": self.classes_edit.text().strip(), "options": options})

    def cancel(self) -> None:
        if self._busy:
            self._worker.request_cancel()
            self.status.setText("Cancelling…")

    def select_cell(self, row: int, column: int) -> None:
        """List the recordings of true class ``row`` assigned to class ``column``."""
        if self._run is None:
            return
        evaluation = self._run.evaluation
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
        if entry is None or self._run is None:
            return
        item = entry.data(Qt.UserRole)
        label = item.true if self.beside_box.currentData() == "true" else item.predicted
        self.status.setText(f"Building the {label} template to show {item.file} beside it…")
        self._send(self._start_template, {"run": self._run, "file": item.file, "label": label})

    def _send(self, signal, request: dict) -> None:
        self._number += 1
        self._worker.submit(self._number, request)
        signal.emit(self._number)

    def shutdown(self) -> None:
        """Stop the worker thread (the main window calls it on close; tests call it too)."""
        if self._thread.isRunning():
            self._worker.request_cancel()
            self._thread.quit()
            self._thread.wait(10000)

    # ----- worker signals -----------------------------------------------------------------------
    def _on_progress(self, done: int, total: int, message: str) -> None:
        self.progress_bar.setRange(0, total)
        self.progress_bar.setValue(done)
        self.progress_bar.setFormat(f"%v/%m  {message[:50]}")

    def _on_finished(self, number: int) -> None:
        run = self._worker.take(number)
        self._set_busy(False)
        self._run = run
        self._fill_heatmap()
        e = run.evaluation
        self.status.setText("; ".join(run.evaluation.skipped[:3]) if e.skipped else "")
        self.runFinished.emit()

    def _on_failed(self, number: int, message: str) -> None:
        self._set_busy(False)
        self.status.setText(f"Could not classify: {message}")

    def _on_cancelled(self, number: int) -> None:
        self._set_busy(False)
        self.status.setText("Cancelled; the previous result is kept.")

    def _on_template_ready(self, number: int) -> None:
        template, recording, template_name, recording_name = self._worker.take(number)
        self.status.setText("")
        self.compare_view.compare(template, recording, template_name=template_name, recording_name=recording_name)

    def _on_template_failed(self, number: int, message: str) -> None:
        self.status.setText(f"Could not build the template: {message}")

    # ----- drawing ------------------------------------------------------------------------------
    def _fill_heatmap(self) -> None:
        e = self._run.evaluation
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
            self.progress_bar.setValue(1 if self._run else 0)
            self.progress_bar.setFormat("%p%" if self._run else "")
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

"""Averaging parameters: editing marks results stale; they are re-run on request."""

from __future__ import annotations

from dataclasses import replace

from PySide6.QtCore import Signal
from PySide6.QtWidgets import (
    QComboBox,
    QDoubleSpinBox,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from ..core.channels import CHANNEL_SETS
from ..core.results import AveragingParameters


class ParametersPane(QWidget):
    parametersApplied = Signal(object)  # AveragingParameters
    rerunRequested = Signal(bool)  # True: every group, False: the current one

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self._applied = AveragingParameters()
        self.correction = QDoubleSpinBox(decimals=1, minimum=1.0, maximum=359.0, singleStep=5.0, suffix="°")
        self.correction.setToolTip("τc of Alg. 2: a jump from beyond +τc to beyond −τc counts as a wrap-around")
        self.rescaling = QDoubleSpinBox(decimals=1, minimum=1.0, maximum=720.0, singleStep=10.0, suffix="°")
        self.rescaling.setToolTip("τr of Alg. 3: a recording further than τr from the reference is moved by 360°")
        self.reference = QSpinBox(minimum=1, maximum=999, prefix="X")
        self.reference.setToolTip("the recording the others are rescaled toward (and LCAC's reference)")
        self.channel_set = QComboBox()
        self.channel_set.addItems(list(CHANNEL_SETS))
        self.channel_set.setToolTip("all: every rotation channel; paper16: the 16 joints of the paper (48 channels)")
        self.dba_iterations = QSpinBox(minimum=1, maximum=1000)
        self.dba_tolerance = QDoubleSpinBox(decimals=7, minimum=0.0, maximum=1.0, singleStep=1e-5)
        self.variance = QComboBox()
        self.variance.addItem("shared (one h)", True)
        self.variance.addItem("robust (h per recording)", False)
        self.median_window = QSpinBox(minimum=1, maximum=99, singleStep=2)
        self.median_window.setToolTip("LCAC median filter width (odd)")
        self.outlier_factor = QDoubleSpinBox(decimals=1, minimum=1.0, maximum=20.0, singleStep=0.5, suffix="×")
        self.outlier_factor.setToolTip("flag a recording whose RMSD exceeds this many times the group median")

        form = QFormLayout()
        form.addRow("τc (correction)", self.correction)
        form.addRow("τr (rescaling)", self.rescaling)
        form.addRow("Reference", self.reference)
        form.addRow("Channels", self.channel_set)
        form.addRow("DBA iterations", self.dba_iterations)
        form.addRow("DBA tolerance", self.dba_tolerance)
        form.addRow("LA variance", self.variance)
        form.addRow("Median window", self.median_window)
        form.addRow("Outlier factor", self.outlier_factor)

        self.stale_label = QLabel("")
        self.stale_label.setWordWrap(True)
        self.stale_label.setStyleSheet("color: #9a6b00;")
        self.apply_button = QPushButton("Apply")
        self.apply_button.setToolTip("use these parameters; results computed with others become stale")
        self.revert_button = QPushButton("Revert")
        self.rerun_button = QPushButton("Re-run group")
        self.rerun_all_button = QPushButton("Re-run all")
        buttons = QHBoxLayout()
        buttons.addWidget(self.apply_button)
        buttons.addWidget(self.revert_button)
        rerun = QHBoxLayout()
        rerun.addWidget(self.rerun_button)
        rerun.addWidget(self.rerun_all_button)
        layout = QVBoxLayout(self)
        layout.addLayout(form)
        layout.addWidget(self.stale_label)
        layout.addLayout(buttons)
        layout.addLayout(rerun)
        layout.addStretch(1)

        self.set_parameters(self._applied)
        for spin in (self.correction, self.rescaling, self.reference, self.dba_iterations, self.dba_tolerance,
                     self.median_window, self.outlier_factor):  # fmt: skip
            spin.valueChanged.connect(self._edited)
        for box in (self.channel_set, self.variance):
            box.currentIndexChanged.connect(self._edited)
        self.apply_button.clicked.connect(self.apply)
        self.revert_button.clicked.connect(lambda: self.set_parameters(self._applied))
        self.rerun_button.clicked.connect(lambda: self.rerunRequested.emit(False))
        self.rerun_all_button.clicked.connect(lambda: self.rerunRequested.emit(True))

    def set_parameters(self, parameters: AveragingParameters) -> None:
        self._applied = parameters
        widgets = (self.correction, self.rescaling, self.reference, self.channel_set, self.dba_iterations,
                   self.dba_tolerance, self.variance, self.median_window, self.outlier_factor)  # fmt: skip
        for widget in widgets:
            widget.blockSignals(True)
        self.correction.setValue(parameters.correction_tolerance)
        self.rescaling.setValue(parameters.rescaling_tolerance)
        self.reference.setValue(parameters.reference + 1)
        self.channel_set.setCurrentText(parameters.channel_set)
        self.dba_iterations.setValue(parameters.dba_max_iter)
        self.dba_tolerance.setValue(parameters.dba_tol)
        self.variance.setCurrentIndex(0 if parameters.shared_variance else 1)
        self.median_window.setValue(parameters.median_window)
        self.outlier_factor.setValue(parameters.outlier_factor)
        for widget in widgets:
            widget.blockSignals(False)
        self._edited()

    def edited_parameters(self) -> AveragingParameters:
        window = self.median_window.value()
        if window % 2 == 0:
            window += 1
        return replace(
            self._applied,
            correction_tolerance=self.correction.value(),
            rescaling_tolerance=self.rescaling.value(),
            reference=self.reference.value() - 1,
            channel_set=self.channel_set.currentText(),
            dba_max_iter=self.dba_iterations.value(),
            dba_tol=self.dba_tolerance.value(),
            shared_variance=bool(self.variance.currentData()),
            median_window=window,
            outlier_factor=self.outlier_factor.value(),
        )

    def apply(self) -> None:
        parameters = self.edited_parameters()
        self._applied = parameters
        self._edited()
        self.parametersApplied.emit(parameters)

    def _edited(self, *_args) -> None:
        pending = self.edited_parameters() != self._applied
        self.apply_button.setEnabled(pending)
        self.revert_button.setEnabled(pending)
        self.apply_button.setText("Apply*" if pending else "Apply")

    def show_stale(self, stale_groups: int, current_stale: bool) -> None:
        if stale_groups:
            text = f"{stale_groups} group(s) were averaged with other parameters"
            if current_stale:
                text += " — the plots show the stale result of this group"
            self.stale_label.setText(text + ". Re-run to update.")
        else:
            self.stale_label.setText("")

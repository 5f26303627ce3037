"""Averaging parameters: one row per field of the schema (``core/parameters.py``); editing marks
results stale, they are re-run on request.

Each row's widget comes from its field's type and option: a check box per method for the methods,
a combo box for choices, a check box for yes/no, spin boxes for numbers (with the option's range,
step, unit, and "none" below the range for an optional value).
"""

from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtWidgets import (
    QCheckBox,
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

from ..core.methods import label as method_label
from ..core.parameters import AveragingParameters, ParameterField, parameter_fields


class _MethodChecks(QWidget):
    """One check box per registered method."""

    def __init__(self, spec: ParameterField):
        super().__init__()
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        self.boxes = {name: QCheckBox(method_label(name)) for name in spec.choices}
        for box in self.boxes.values():
            layout.addWidget(box)

    def value(self) -> tuple[str, ...]:
        return tuple(name for name, box in self.boxes.items() if box.isChecked())

    def set_value(self, methods) -> None:
        for name, box in self.boxes.items():
            box.setChecked(name in methods)


def _editor(spec: ParameterField) -> QWidget:
    option = spec.option
    if spec.kind is tuple:
        widget = _MethodChecks(spec)
    elif spec.kind is bool:
        widget = QCheckBox()
    elif spec.choices:
        widget = QComboBox()
        widget.addItems([str(c) for c in spec.choices])
    else:
        widget = QDoubleSpinBox(decimals=option.decimals) if spec.kind is float else QSpinBox()
        low, high = spec.to_user(option.minimum), spec.to_user(option.maximum)
        widget.setRange(low - 1 if spec.optional else low, high)
        widget.setSingleStep(option.step if spec.kind is float else int(option.step))
        widget.setSuffix(option.unit)
        widget.setPrefix(option.prefix)
        if spec.optional:
            widget.setSpecialValueText(option.none_means)  # shown at the minimum, one below the range
    widget.setToolTip(option.description)
    return widget


def _read(spec: ParameterField, widget: QWidget):
    if spec.kind is tuple:
        return widget.value()
    if spec.kind is bool:
        return widget.isChecked()
    if spec.choices:
        return widget.currentText()
    value = widget.value()
    if spec.optional and value == widget.minimum():
        return None
    if spec.option.odd and value % 2 == 0:
        value += 1
    return spec.from_user(value)


def _write(spec: ParameterField, widget: QWidget, value) -> None:
    if spec.kind is tuple:
        widget.set_value(value)
    elif spec.kind is bool:
        widget.setChecked(bool(value))
    elif spec.choices:
        widget.setCurrentText(str(value))
    else:
        widget.setValue(widget.minimum() if value is None else spec.to_user(value))


def _connect(spec: ParameterField, widget: QWidget, slot) -> None:
    if spec.kind is tuple:
        for box in widget.boxes.values():
            box.toggled.connect(slot)
    elif spec.kind is bool:
        widget.toggled.connect(slot)
    elif spec.choices:
        widget.currentIndexChanged.connect(slot)
    else:
        widget.valueChanged.connect(slot)


class ParametersPane(QWidget):
    parametersApplied = Signal(object)  # AveragingParameters
    rerunRequested = Signal(bool)  # True: every group, False: the current one

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self._applied = AveragingParameters()
        self._fields = parameter_fields()
        self.editors: dict[str, QWidget] = {spec.name: _editor(spec) for spec in self._fields}
        form = QFormLayout()
        for spec in self._fields:
            form.addRow(spec.option.label, self.editors[spec.name])
        self.problem_label = QLabel("")  # why the edited values cannot be applied
        self.problem_label.setWordWrap(True)
        self.problem_label.setStyleSheet("color: #b00020;")
        self.stale_label = QLabel("")
        self.stale_label.setWordWrap(True)
        self.stale_label.setStyleSheet("color: #9a6b00;")
        self.apply_button = QPushButton("Apply")
        self.apply_button.setToolTip("use these parameters; results computed with others become stale")
        self.revert_button = QPushButton("Revert")
        self.rerun_button = QPushButton("Re-run group")
        self.rerun_all_button = QPushButton("Re-run all")
        layout = QVBoxLayout(self)
        layout.addLayout(form)
        layout.addWidget(self.problem_label)
        layout.addWidget(self.stale_label)
        layout.addLayout(_row(self.apply_button, self.revert_button))
        layout.addLayout(_row(self.rerun_button, self.rerun_all_button))
        layout.addStretch(1)

        self.set_parameters(self._applied)
        for spec in self._fields:
            _connect(spec, self.editors[spec.name], self._edited)
        self.apply_button.clicked.connect(self.apply)
        self.revert_button.clicked.connect(lambda: self.set_parameters(self._applied))
        self.rerun_button.clicked.connect(lambda: self.rerunRequested.emit(False))
        self.rerun_all_button.clicked.connect(lambda: self.rerunRequested.emit(True))

    def set_parameters(self, parameters: AveragingParameters) -> None:
        self._applied = parameters
        for spec in self._fields:
            widget = self.editors[spec.name]
            widget.blockSignals(True)
            for child in widget.findChildren(QCheckBox):
                child.blockSignals(True)
            _write(spec, widget, getattr(parameters, spec.name))
            for child in widget.findChildren(QCheckBox):
                child.blockSignals(False)
            widget.blockSignals(False)
        self._edited()

    def edited_parameters(self) -> AveragingParameters:
        """The values in the form; ValueError when they are not a valid parameter set."""
        return AveragingParameters(**{spec.name: _read(spec, self.editors[spec.name]) for spec in self._fields})

    def apply(self) -> None:
        parameters = self.edited_parameters()
        self._applied = parameters
        self._edited()
        self.parametersApplied.emit(parameters)

    def _edited(self, *_args) -> None:
        try:
            pending = self.edited_parameters() != self._applied
            problem = ""
        except ValueError as exc:
            pending, problem = False, str(exc)
        self.problem_label.setText(problem)
        self.apply_button.setEnabled(pending)
        self.revert_button.setEnabled(pending or bool(problem))
        self.apply_button.setText("Apply*" if pending else "Apply")

    def show_stale(self, stale_groups: int, current_stale: bool) -> None:
        if stale_groups:
            text = f"{stale_groups} group(s) were averaged with other parameters"
            if current_stale:
                text += " — the plots show the stale result of this group"
            self.stale_label.setText(text + ". Re-run to update.")
        else:
            self.stale_label.setText("")


def _row(*buttons: QPushButton) -> QHBoxLayout:
    row = QHBoxLayout()
    for button in buttons:
        row.addWidget(button)
    return row

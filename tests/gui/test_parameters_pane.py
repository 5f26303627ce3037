"""The parameters pane is generated from the schema: every field, its range, default and validity."""

from __future__ import annotations

import pytest

from mocap_studio.core.parameters import AveragingParameters, parameter_fields
from support.gui_support import require_display

pytestmark = pytest.mark.gui


@pytest.fixture
def pane(qtbot):
    require_display()
    from mocap_studio.gui.parameters_pane import ParametersPane

    widget = ParametersPane()
    qtbot.addWidget(widget)
    return widget


def test_every_field_has_an_editor_with_the_schema_range_and_description(pane):
    from PySide6.QtWidgets import QAbstractSpinBox

    assert list(pane.editors) == [s.name for s in parameter_fields()]
    assert pane.edited_parameters() == AveragingParameters()
    for spec in parameter_fields():
        editor = pane.editors[spec.name]
        assert editor.toolTip() == spec.option.description
        if isinstance(editor, QAbstractSpinBox) and not spec.optional:
            assert editor.minimum() == spec.to_user(spec.option.minimum)
            assert editor.maximum() == spec.to_user(spec.option.maximum)
    assert pane.editors["reference"].text() == "X1"
    assert pane.editors["dtw_window"].text() == "no band"


def test_edited_values_round_trip_and_apply(pane, qtbot):
    chosen = AveragingParameters(
        methods=("na",),
        channel_set="paper16",
        correction_tolerance=100.0,
        reference=3,
        shared_variance=False,
        dba_iterations=20,
        dba_tolerance=1e-4,
        dtw_window=10,
        median_window=7,
        outlier_floor=4.0,
        lcac="flagged",
    )
    pane.set_parameters(chosen)
    assert pane.edited_parameters() == chosen and not pane.apply_button.isEnabled()
    pane.editors["dtw_window"].setValue(pane.editors["dtw_window"].minimum())
    pane.editors["median_window"].setValue(8)  # an even width becomes the next odd one
    assert pane.apply_button.isEnabled()
    with qtbot.waitSignal(pane.parametersApplied) as applied:
        pane.apply_button.click()
    assert applied.args[0].dtw_window is None and applied.args[0].median_window == 9


def test_no_method_is_no_parameter_set(pane):
    for box in pane.editors["methods"].boxes.values():
        box.setChecked(False)
    assert not pane.apply_button.isEnabled() and "methods" in pane.problem_label.text()
    pane.revert_button.click()
    assert pane.edited_parameters() == AveragingParameters() and pane.problem_label.text() == ""

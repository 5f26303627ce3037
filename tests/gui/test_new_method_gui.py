"""The window's part of "a new method is one object": a registered method is a choice of the 3D
view's template chooser, a curve and a legend entry of the channel plots, in its own colour, and
a column of the metrics pane's 3D table, with no change to the GUI."""

from __future__ import annotations

import pytest

from mocap_studio.core.parameters import AveragingParameters
from support.gui_support import require_display
from support.review_synthetic import synthetic_recordings

pytestmark = pytest.mark.gui


@pytest.fixture
def median_result(toy_method):
    from mocap_studio.core.engine import average_group

    require_display()
    parameters = AveragingParameters(methods=("la", "median"))
    return average_group(synthetic_recordings(3, 24, seed=4), parameters, group_path="synthetic")


def test_the_template_chooser_offers_a_registered_method_where_the_group_has_it(qtbot, median_result):
    from mocap_studio.gui.view_controls import ViewOptionsBar
    from mocap_studio.review.view_state import ReviewView

    view = ReviewView()
    bar = ViewOptionsBar(view, lambda *_: None, lambda: None)
    qtbot.addWidget(bar)
    box = bar.template_box
    entries = {box.itemText(i): box.itemData(i) for i in range(box.count())}
    assert entries["Median only"] == (("median",), "side")
    assert entries["LA and Median side by side"] == (("la", "median"), "side")
    bar.show_methods(median_result.methods)
    enabled = {box.itemText(i) for i in range(box.count()) if box.model().item(i).isEnabled()}
    assert enabled == {"LA and Median side by side", "LA only", "Median only"}
    box.setCurrentIndex(box.findText("Median only"))
    assert view.templates == ("median",)


def test_the_channel_plots_draw_and_name_a_registered_method_in_its_colour(qtbot, median_result):
    from PySide6.QtGui import QColor

    from mocap_studio.gui.channel_plots import ChannelPlots

    plots = ChannelPlots()
    qtbot.addWidget(plots)
    plots.set_result(median_result, median_result.channels[0])
    names = [label.text for _, label in plots.template_legend.items]
    assert names[:3] == ["LA (Kalman)", "LA-rot (Kalman, rotations)", "Median (per frame)"]  # LA-rot: for the 3D flag
    item = plots.template_items["median"]
    assert item.isVisible() and item.opts["pen"].color() == QColor("#009E73")


def test_the_3d_table_has_a_column_for_a_registered_method(qtbot, median_result):
    from mocap_studio.gui.metrics_3d import Joints3DTable

    table = Joints3DTable()
    qtbot.addWidget(table)
    table.set_result(median_result)
    heads = [table.table.horizontalHeaderItem(i).text() for i in range(table.table.columnCount())]
    assert heads == ["Joint", "LA", "LA-rot", "Median"]

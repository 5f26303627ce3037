"""The channel plots' own pyqtgraph pieces: legend entries that always show their line and that
a click brings into focus instead of hiding, the pens of focused, dimmed and hovered
recordings, a left axis that never says "degrees (x0.001)", a frame axis counting as the 3D
view's frame label does, and the names at the end of the curves."""

from __future__ import annotations

import pyqtgraph as pg
from pyqtgraph.graphicsItems.LegendItem import ItemSample
from PySide6.QtCore import Qt

from ..core.methods import label as method_label
from ..core.methods import short_label
from ..render.palette import recording_color, recording_line_style, rgb255
from ..review.plot_data import BAND_SD

LINE_STYLES = {"solid": Qt.SolidLine, "dash": Qt.DashLine, "dot": Qt.DotLine}
NORMAL_WIDTH, FOCUS_WIDTH, HOVER_WIDTH = 1.5, 3.0, 2.6
DIMMED_ALPHA = 45  # the recordings not in focus recede, still there for context


class LegendSample(ItemSample):
    """A legend entry drawn from its item's pen whether or not the item is drawn at this moment
    (pyqtgraph's shows a "hidden" eye for an item that was invisible when the legend last
    painted), and whose click calls ``on_click`` instead of hiding the curve."""

    def __init__(self, item, on_click=None):
        super().__init__(item)
        self._on_click = on_click

    def paint(self, painter, *args):
        opts = getattr(self.item, "opts", {})
        if isinstance(self.item, pg.BarGraphItem):
            painter.setPen(pg.mkPen(None))
            painter.setBrush(pg.mkBrush(opts.get("brush")))
            painter.drawRect(2, 4, 18, 14)
            return
        painter.setRenderHint(painter.RenderHint.Antialiasing)
        painter.setPen(pg.mkPen(opts.get("pen")))
        painter.drawLine(0, 11, 20, 11)

    def mouseClickEvent(self, event):
        event.accept()
        if self._on_click is not None and event.button() == Qt.LeftButton:
            self._on_click()


def recording_pen(index: int, state: str = "normal"):
    """state: "normal", "focus", "dimmed" or "hover"."""
    r, g, b = rgb255(recording_color(index))
    style = LINE_STYLES[recording_line_style(index)]
    if state == "focus":
        return pg.mkPen((r, g, b, 255), width=FOCUS_WIDTH, style=style)
    if state == "hover":
        return pg.mkPen((r, g, b, 255), width=HOVER_WIDTH, style=style)
    if state == "dimmed":
        return pg.mkPen((r, g, b, DIMMED_ALPHA), width=NORMAL_WIDTH, style=style)
    return pg.mkPen((r, g, b, 235), width=NORMAL_WIDTH, style=style)


def degrees_axis(plot: pg.PlotItem) -> None:
    """Degrees stay degrees: no SI prefix ("x0.001") on a flat channel, whose label would
    otherwise grow and run into the plot below."""
    axis = plot.getAxis("left")
    axis.enableAutoSIPrefix(False)
    plot.setLabel("left", "degrees")


class FrameAxis(pg.AxisItem):
    """Ticks in frames (from 1, as the 3D view's frame label) on a time axis in seconds."""

    def __init__(self, orientation: str = "top"):
        super().__init__(orientation)
        self.frame_time = 0.01
        self.enableAutoSIPrefix(False)

    def tickValues(self, minVal, maxVal, size):
        frames = super().tickValues(minVal / self.frame_time, maxVal / self.frame_time, size)
        return [(spacing * self.frame_time, [v * self.frame_time for v in values]) for spacing, values in frames]

    def tickStrings(self, values, scale, spacing):
        return [f"{round(v / self.frame_time) + 1:d}" for v in values]


def end_label(plot: pg.PlotItem, text: str, index: int) -> pg.TextItem:
    """The recording's name at the right end of its curve, in its colour."""
    label = pg.TextItem(text, color=rgb255(recording_color(index)), anchor=(0, 0.5))
    font = label.textItem.font()
    font.setPointSizeF(7.5)
    label.setFont(font)
    label.setZValue(30)
    plot.addItem(label, ignoreBounds=True)
    return label


def fill_template_legend(legend: pg.LegendItem, data, templates: dict, band_sample, before: dict) -> None:
    """Entries for what is drawn, and only that (a method the group lacks has none)."""
    legend.clear()
    for method, item in templates.items():
        if method in data.templates:
            legend.addItem(LegendSample(item), method_label(method))
    if data.band is not None:
        legend.addItem(LegendSample(band_sample), f"LA ±{BAND_SD:g} sd")
    for method in data.before_edit:
        legend.addItem(LegendSample(before[method]), f"{short_label(method)} before LCAC")

"""Three stacked plots of one channel: raw, after correction, after rescaling with the templates.

Curve items are created once per group size and then only fed new arrays with ``setData`` when
the channel or the result changes. A vertical time cursor runs through all three plots; it
follows the 3D playback and, when dragged, tells the window which frame to show.
"""

from __future__ import annotations

import pyqtgraph as pg
from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QColor, QFont
from PySide6.QtWidgets import (
    QComboBox,
    QHBoxLayout,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QSplitter,
    QVBoxLayout,
    QWidget,
)

from ..core.channels import axis_of, joint_of
from ..core.flagging import recording_label
from ..core.results import METHOD_LABELS, GroupResult
from ..render.palette import CURSOR_COLOR, CURSOR_HOVER_COLOR, FLAGGED_COLOR, method_color, recording_colors, rgb255
from ..review.plot_data import BAND_SD, STAGE_TITLES, STAGES, channel_plot_data, channel_to_show, frame_at_time

FLAG_MARK = "⚑"
EDIT_MARK = "✎"


class ChannelPlots(QWidget):
    channelSelected = Signal(str)  # the user picked a channel here
    frameChanged = Signal(int)  # the user dragged the time cursor

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        pg.setConfigOptions(antialias=True, background="w", foreground="k")
        self._result: GroupResult | None = None
        self._channel: str | None = None
        self._frame = 0
        self._moving_cursor = False
        self.recording_items: dict[str, list[pg.PlotDataItem]] = {s: [] for s in STAGES}
        self.template_items: dict[str, pg.PlotDataItem] = {}
        self.before_items: dict[str, pg.PlotDataItem] = {}

        self.joint_box = QComboBox()
        self.joint_box.setMinimumContentsLength(12)
        self.axis_box = QComboBox()
        self.axis_box.addItems(["Rx", "Ry", "Rz"])
        self.title = QLabel("No group averaged yet")
        font = self.title.font()
        font.setBold(True)
        self.title.setFont(font)
        self.title.setTextInteractionFlags(Qt.TextSelectableByMouse)

        self.channel_list = QListWidget()
        self.channel_list.setMinimumWidth(100)
        self.channel_list.setMaximumWidth(170)
        self.channel_list.setToolTip(f"{FLAG_MARK} flagged, {EDIT_MARK} LCAC applied")

        self._build_plots()
        self._make_template_items()
        self._make_cursors()

        picker = QHBoxLayout()
        picker.addWidget(QLabel("Joint"))
        picker.addWidget(self.joint_box)
        picker.addWidget(QLabel("Axis"))
        picker.addWidget(self.axis_box)
        picker.addStretch(1)
        splitter = QSplitter(Qt.Horizontal)
        splitter.addWidget(self.channel_list)
        splitter.addWidget(self.graphics)
        splitter.setStretchFactor(1, 1)
        splitter.setSizes([135, 800])
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(self.title)
        layout.addLayout(picker)
        layout.addWidget(splitter, 1)

        self.joint_box.currentTextChanged.connect(self._picker_changed)
        self.axis_box.currentTextChanged.connect(self._picker_changed)
        self.channel_list.currentItemChanged.connect(self._list_changed)

    # ------------------------------------------------------------------ items
    def _build_plots(self) -> None:
        """Three stacked plots on one time axis; legends in rows of their own above and below
        the plots, so they never hide a curve."""
        self.graphics = pg.GraphicsLayoutWidget()
        self.legend = pg.LegendItem(colCount=10, labelTextSize="8pt", verSpacing=-4, horSpacing=12)
        self.graphics.addItem(self.legend, row=0, col=0)
        self.plots: dict[str, pg.PlotItem] = {}
        for row, stage in enumerate(STAGES, start=1):
            plot = self.graphics.addPlot(row=row, col=0)
            plot.setTitle(STAGE_TITLES[stage], size="8pt")
            # no grid: a pyqtgraph grid is drawn by the axis across the whole plot with alpha
            # blending, which on a software display doubles the cost of every repaint (~35 → 70 ms)
            plot.setLabel("left", "degrees")
            plot.getAxis("left").setWidth(52)
            plot.getAxis("bottom").enableAutoSIPrefix(False)  # seconds stay seconds, never "(x0.001)"
            if stage != STAGES[-1]:
                plot.getAxis("bottom").setStyle(showValues=False)  # the shared time axis is labelled once, below
            plot.setMenuEnabled(True)
            if stage != STAGES[0]:
                plot.setXLink(self.plots[STAGES[0]])
            self.plots[stage] = plot
        self.plots["rescaled"].setLabel("bottom", "time (s)")
        self.template_legend = pg.LegendItem(colCount=5, labelTextSize="8pt", verSpacing=-4, horSpacing=12)
        self.graphics.addItem(self.template_legend, row=len(STAGES) + 1, col=0)
        self.graphics.ci.layout.setRowStretchFactor(0, 0)
        self.graphics.ci.layout.setRowStretchFactor(len(STAGES) + 1, 0)

    def _make_cursors(self) -> None:
        self.cursors = []
        for stage in STAGES:
            cursor = pg.InfiniteLine(pos=0.0, angle=90, movable=True, pen=pg.mkPen(CURSOR_COLOR, width=1.5))
            cursor.setHoverPen(pg.mkPen(CURSOR_HOVER_COLOR, width=3))
            cursor.setToolTip("drag to move the 3D view to another frame")
            cursor.setZValue(50)
            cursor.sigPositionChanged.connect(self._cursor_dragged)
            self.plots[stage].addItem(cursor, ignoreBounds=True)
            self.cursors.append(cursor)

    def _make_template_items(self) -> None:
        plot = self.plots["rescaled"]
        la_color = rgb255(method_color("la"))
        self._band_low = pg.PlotCurveItem(pen=pg.mkPen(None))
        self._band_high = pg.PlotCurveItem(pen=pg.mkPen(None))
        self.band = pg.FillBetweenItem(self._band_low, self._band_high, brush=pg.mkBrush(*la_color, 55))
        plot.addItem(self._band_low)
        plot.addItem(self._band_high)
        plot.addItem(self.band)
        self.band.setZValue(5)
        for method in METHOD_LABELS:
            color = method_color(method)
            item = pg.PlotDataItem(pen=pg.mkPen(color, width=3.2))
            item.setZValue(20)
            plot.addItem(item)
            self.template_legend.addItem(item, METHOD_LABELS[method])
            self.template_items[method] = item
            before = pg.PlotDataItem(pen=pg.mkPen(color, width=1.8, style=Qt.DashLine))
            before.setZValue(19)
            plot.addItem(before)
            self.before_items[method] = before
        self.template_legend.addItem(pg.BarGraphItem(x=[0], height=[0], width=0, brush=pg.mkBrush(*la_color, 90)), f"LA ±{BAND_SD:g} sd")
        for item in (*self.template_items.values(), *self.before_items.values()):
            item.setVisible(False)

    def _ensure_recording_items(self, count: int) -> None:
        """Create curve items only when the number of recordings changes."""
        if len(self.recording_items["raw"]) == count:
            return
        for stage in STAGES:
            for item in self.recording_items[stage]:
                self.plots[stage].removeItem(item)
            self.recording_items[stage] = []
        self.legend.clear()
        colors = [rgb255(c) for c in recording_colors(count)]
        for stage in STAGES:
            for k, color in enumerate(colors):
                # thin, translucent source curves recede behind the templates; without antialiasing
                # 30 of them repaint in half the time
                item = pg.PlotDataItem(pen=pg.mkPen((*color, 200), width=1.2), antialias=False)
                item.setZValue(10)
                self.plots[stage].addItem(item)
                if stage == "raw":
                    self.legend.addItem(item, recording_label(k))
                self.recording_items[stage].append(item)

    # ------------------------------------------------------------------ data
    def set_result(self, result: GroupResult | None, channel: str | None = None) -> None:
        """Show a group's result (None clears); keeps the channel when the new group has it."""
        self._result = result
        self._fill_pickers()
        if result is None:
            self.title.setText("No group averaged yet")
            self._clear_curves()
            return
        self._ensure_recording_items(len(result.recording_names))
        self._channel = None
        self.show_channel(channel_to_show(result, channel or self._channel))
        self.plots["raw"].enableAutoRange()
        for plot in self.plots.values():
            plot.enableAutoRange(axis="y")

    def refresh(self) -> None:
        """The result changed in place (an LCAC edit, a flag): redraw the same channel."""
        if self._result is None or self._channel is None:
            return
        self._update_list_marks()
        self._draw(self._channel)

    def channel(self) -> str | None:
        return self._channel

    def show_channel(self, channel: str) -> None:
        if self._result is None or channel not in self._result.channels:
            return
        if channel == self._channel:
            self._draw(channel)
            return
        self._channel = channel
        self._sync_pickers(channel)
        self._draw(channel)

    def _draw(self, channel: str) -> None:
        data = channel_plot_data(self._result, channel)
        for stage in STAGES:
            for item, values in zip(self.recording_items[stage], data.stages[stage]):
                item.setData(data.time, values)
        for method, item in self.template_items.items():
            curve = data.templates.get(method)
            item.setVisible(curve is not None)
            if curve is not None:
                item.setData(data.time, curve)
        for method, item in self.before_items.items():
            curve = data.before_edit.get(method)
            item.setVisible(curve is not None)
            self.template_legend.removeItem(item)
            if curve is not None:
                item.setData(data.time, curve)
                self.template_legend.addItem(item, f"{method.upper()} before LCAC")
        if data.band is not None:
            self._band_low.setData(data.time, data.band[0])
            self._band_high.setData(data.time, data.band[1])
        self.band.setVisible(data.band is not None)
        state = f"  {FLAG_MARK} flagged" if data.flagged else ""
        edits = [e for e in self._result.edits if channel in e.channels and e.targets]  # those that change templates
        if edits:
            state += f"  {EDIT_MARK} {edits[-1].describe()}"
        self.title.setText(f"{self._result.group_path} — {channel}{state}")
        self.title.setToolTip("\n".join(data.reasons) or "no automatic flag")
        self.set_frame(self._frame)

    def _clear_curves(self) -> None:
        for stage in STAGES:
            for item in self.recording_items[stage]:
                item.setData([], [])
        for item in (*self.template_items.values(), *self.before_items.values()):
            item.setVisible(False)
        self.band.setVisible(False)

    # ------------------------------------------------------------------ pickers
    def _fill_pickers(self) -> None:
        for box in (self.joint_box, self.channel_list):
            box.blockSignals(True)
        self.joint_box.clear()
        self.channel_list.clear()
        if self._result is not None:
            joints = []
            for channel in self._result.channels:
                if joint_of(channel) not in joints:
                    joints.append(joint_of(channel))
                self.channel_list.addItem(QListWidgetItem(channel))
            self.joint_box.addItems(joints)
            self._update_list_marks()
        for box in (self.joint_box, self.channel_list):
            box.blockSignals(False)

    def _update_list_marks(self) -> None:
        flagged = set(self._result.flagged_channels())
        edited = {c for e in self._result.edits if e.targets for c in e.channels}
        bold = QFont(self.channel_list.font())
        bold.setBold(True)
        for row in range(self.channel_list.count()):
            item = self.channel_list.item(row)
            channel = self._result.channels[row]
            marks = (f" {FLAG_MARK}" if channel in flagged else "") + (f" {EDIT_MARK}" if channel in edited else "")
            item.setText(channel + marks)
            item.setData(Qt.UserRole, channel)
            item.setForeground(QColor(FLAGGED_COLOR) if channel in flagged else QColor(20, 20, 20))
            item.setFont(bold if channel in flagged else self.channel_list.font())
            reasons = [f.reason for f in self._result.flags_of(channel)]
            item.setToolTip("\n".join(reasons))

    def _sync_pickers(self, channel: str) -> None:
        for widget in (self.joint_box, self.axis_box, self.channel_list):
            widget.blockSignals(True)
        self.joint_box.setCurrentText(joint_of(channel))
        self.axis_box.setCurrentText(axis_of(channel))
        row = self._result.channels.index(channel)
        self.channel_list.setCurrentRow(row)
        self.channel_list.scrollToItem(self.channel_list.item(row))
        for widget in (self.joint_box, self.axis_box, self.channel_list):
            widget.blockSignals(False)

    def _picker_changed(self, _text: str) -> None:
        if self._result is None:
            return
        channel = f"{self.joint_box.currentText()}.{self.axis_box.currentText()}"
        if channel in self._result.channels:
            self.show_channel(channel)
            self.channelSelected.emit(channel)

    def _list_changed(self, item: QListWidgetItem | None, _previous) -> None:
        if item is None or self._result is None:
            return
        channel = item.data(Qt.UserRole) or item.text().split(" ")[0]
        self.show_channel(channel)
        self.channelSelected.emit(channel)

    # ------------------------------------------------------------------ time cursor
    def frame(self) -> int:
        return self._frame

    def set_frame(self, frame: int) -> None:
        """Move the cursor without announcing it (the caller already knows the frame)."""
        self._frame = int(frame)
        seconds = self._frame * (self._result.frame_time if self._result else 0.01)
        self._moving_cursor = True
        try:
            for cursor in self.cursors:
                cursor.setValue(seconds)
        finally:
            self._moving_cursor = False

    def _cursor_dragged(self, line: pg.InfiniteLine) -> None:
        if self._moving_cursor or self._result is None:
            return
        frame = frame_at_time(line.value(), self._result.frame_time, self._result.frames)
        self.set_frame(frame)  # snaps every cursor to the frame
        self.frameChanged.emit(frame)

    # ------------------------------------------------------------------ export
    def save_png(self, path) -> None:
        from .export_image import save_widget_png

        save_widget_png(self.graphics, path)

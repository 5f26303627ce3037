"""Three stacked plots of one channel: raw, after correction, after rescaling with the templates.

Curve items are created once per group size and then only fed new arrays with ``setData`` when
the channel or the result changes. A vertical time cursor runs through all three plots; it
follows the 3D playback and, when dragged, tells the window which frame to show. The time axis
is in seconds below and in frames above (counted from 1, as the 3D view and the flag reasons count).

Recordings: a curve under the pointer is emphasised and named; a click on it (or on its legend
entry) asks for it to be the recording in focus (``recordingClicked``), which the window turns
into the view model's ``focus``; the focused recording is drawn thick, the others dimmed, or
hidden when it plays solo (``set_focus``). With no result to show, the plots give way to a
message saying why (``show_message``), so no stale curve or legend stays on screen.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QPoint, Qt, Signal
from PySide6.QtGui import QColor, QCursor, QFont
from PySide6.QtWidgets import (
    QComboBox,
    QHBoxLayout,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QSizePolicy,
    QSplitter,
    QStackedWidget,
    QToolTip,
    QVBoxLayout,
    QWidget,
)

from ..core.channels import axis_of, joint_of
from ..core.flagging import recording_label
from ..core.methods import method_keys
from ..core.results import GroupResult
from ..render.palette import CURSOR_COLOR, CURSOR_HOVER_COLOR, FLAGGED_COLOR, HINT_TEXT, method_color, rgb255
from ..review.plot_data import (
    STAGE_TITLES,
    STAGES,
    channel_plot_data,
    channel_to_show,
    frame_at_time,
    nearest_curve,
    recording_titles,
    spread_labels,
)
from .plot_items import FrameAxis, LegendSample, degrees_axis, end_label, fill_template_legend, recording_pen
from .recording_bar import RecordingBar

FLAG_MARK = "⚑"
EDIT_MARK = "✎"
END_LABELS_UP_TO = 12  # more recordings: only the one in focus or under the pointer is named at its end
HOVER_PIXELS = 6  # how near the pointer a curve must be to count as under it
LABEL_PIXELS = 11  # a line of the curve-end names
FOCUS_OUTLINE = pg.mkPen((25, 25, 25, 210), width=5.5)
LABEL_ROOM = 0.05  # of the time axis, right of the curves, for their names
MIN_DEGREES_SPAN = 2.0  # a flat channel is shown on at least this range, not on a thousandth of a degree


class ChannelPlots(QWidget):
    channelSelected = Signal(str)  # the user picked a channel here
    frameChanged = Signal(int)  # the user dragged the time cursor
    recordingClicked = Signal(int)  # a recording's curve or legend entry was clicked (its index)
    focusChosen = Signal(int)  # the recording bar: a recording index, or recording_bar.NO_FOCUS
    soloToggled = Signal(bool)
    excludeRequested = Signal(int)  # leave this recording out of the average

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
        self.end_labels: list[pg.TextItem] = []
        self.focus: int | None = None
        self.solo = False
        self.hovered: int | None = None
        self._data = None  # the ChannelPlotData drawn
        self._labels_fit = True

        self.joint_box = QComboBox()
        self.joint_box.setMinimumContentsLength(9)
        self.joint_box.setSizeAdjustPolicy(QComboBox.AdjustToMinimumContentsLengthWithIcon)
        self.axis_box = QComboBox()
        self.axis_box.addItems(["Rx", "Ry", "Rz"])
        self.title = QLabel("No group averaged yet")
        font = self.title.font()
        font.setBold(True)
        self.title.setFont(font)
        self.title.setTextInteractionFlags(Qt.TextSelectableByMouse)
        self.title.setSizePolicy(QSizePolicy.Ignored, QSizePolicy.Fixed)

        self.channel_list = QListWidget()
        self.channel_list.setMinimumWidth(100)
        self.channel_list.setMaximumWidth(170)
        self.channel_list.setToolTip(f"{FLAG_MARK} flagged, {EDIT_MARK} LCAC applied")

        self._build_plots()
        self._make_template_items()
        self._make_cursors()
        self._lay_out()

        self.joint_box.currentTextChanged.connect(self._picker_changed)
        self.axis_box.currentTextChanged.connect(self._picker_changed)
        self.channel_list.currentItemChanged.connect(self._list_changed)
        self.graphics.scene().sigMouseMoved.connect(self._pointer_moved)
        self.graphics.scene().sigMouseClicked.connect(self._scene_clicked)

    def _lay_out(self) -> None:
        """Title, pickers and the recording bar above; the channel list beside the plots (or their message)."""
        picker = QHBoxLayout()
        picker.addWidget(QLabel("Joint"))
        picker.addWidget(self.joint_box)
        picker.addWidget(QLabel("Axis"))
        picker.addWidget(self.axis_box)
        picker.addSpacing(16)
        self.recording_bar = RecordingBar()
        self.recording_bar.focusChosen.connect(self.focusChosen)
        self.recording_bar.soloToggled.connect(self.soloToggled)
        self.recording_bar.excludeRequested.connect(self.excludeRequested)
        picker.addWidget(self.recording_bar)
        picker.addStretch(1)
        self.message = QLabel("")
        self.message.setSizePolicy(
            QSizePolicy.Ignored, QSizePolicy.Ignored
        )  # its text never resizes the window's panes
        self.message.setAlignment(Qt.AlignCenter)
        self.message.setWordWrap(True)
        self.message.setStyleSheet(f"color: {HINT_TEXT}; font-size: 13pt; padding: 24px;")
        self.plot_stack = QStackedWidget()
        self.plot_stack.addWidget(self.graphics)
        self.plot_stack.addWidget(self.message)
        splitter = QSplitter(Qt.Horizontal)
        splitter.addWidget(self.channel_list)
        splitter.addWidget(self.plot_stack)
        splitter.setStretchFactor(1, 1)
        splitter.setSizes([135, 800])
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(self.title)
        layout.addLayout(picker)
        layout.addWidget(splitter, 1)

    # ------------------------------------------------------------------ items
    def _build_plots(self) -> None:
        """Three stacked plots on one time axis; legends in rows of their own above and below
        the plots, so they never hide a curve."""
        self.graphics = pg.GraphicsLayoutWidget()
        self.legend = pg.LegendItem(
            colCount=5, labelTextSize="8pt", verSpacing=-4, horSpacing=12, sampleType=LegendSample
        )
        self.graphics.addItem(self.legend, row=0, col=0)
        self.plots: dict[str, pg.PlotItem] = {}
        self.frame_axis = FrameAxis("top")
        for row, stage in enumerate(STAGES, start=1):
            plot = self.graphics.addPlot(row=row, col=0, axisItems={"top": self.frame_axis} if row == 1 else None)
            plot.setTitle(STAGE_TITLES[stage], size="8pt")
            # no grid: a pyqtgraph grid is drawn by the axis across the whole plot with alpha
            # blending, which on a software display doubles the cost of every repaint (~35 → 70 ms)
            degrees_axis(plot)
            plot.getAxis("left").setWidth(52)
            plot.getViewBox().setLimits(minYRange=MIN_DEGREES_SPAN)
            plot.getAxis("bottom").enableAutoSIPrefix(False)  # seconds stay seconds, never "(x0.001)"
            if stage != STAGES[-1]:
                plot.getAxis("bottom").setStyle(showValues=False)  # the shared time axis is labelled once, below
            plot.setMenuEnabled(True)
            if stage != STAGES[0]:
                plot.setXLink(self.plots[STAGES[0]])
            self.plots[stage] = plot
        self.plots["rescaled"].setLabel("bottom", "time (s)")
        self.plots["raw"].showAxis("top")
        self.plots["raw"].setLabel("top", "frame")
        self.template_legend = pg.LegendItem(
            colCount=6, labelTextSize="8pt", verSpacing=-4, horSpacing=12, sampleType=LegendSample
        )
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
        self._band_sample = pg.BarGraphItem(x=[0], height=[0], width=0, brush=pg.mkBrush(*la_color, 90))
        for method in method_keys():
            color = method_color(method)
            item = pg.PlotDataItem(pen=pg.mkPen(color, width=3.2))
            item.setZValue(20)
            plot.addItem(item)
            self.template_items[method] = item
            before = pg.PlotDataItem(pen=pg.mkPen(color, width=1.8, style=Qt.DashLine))
            before.setZValue(19)
            plot.addItem(before)
            self.before_items[method] = before
        for item in (*self.template_items.values(), *self.before_items.values()):
            item.setVisible(False)

    def _ensure_recording_items(self, result: GroupResult) -> None:
        """Create curve items only when the number of recordings changes; the legend names them."""
        count = len(result.recording_names)
        if len(self.recording_items["raw"]) != count:
            for stage in STAGES:
                for item in self.recording_items[stage]:
                    self.plots[stage].removeItem(item)
                self.recording_items[stage] = []
            for label in self.end_labels:
                self.plots["rescaled"].removeItem(label)
            for stage in STAGES:
                for k in range(count):
                    # thin source curves recede behind the templates; without antialiasing 30 of
                    # them repaint in half the time
                    item = pg.PlotDataItem(pen=recording_pen(k), antialias=False)
                    item.setZValue(10)
                    self.plots[stage].addItem(item)
                    self.recording_items[stage].append(item)
            self.end_labels = [end_label(self.plots["rescaled"], recording_label(k), k) for k in range(count)]
        self.legend.clear()
        for k, title in enumerate(recording_titles(result)):
            sample = LegendSample(self.recording_items["raw"][k], on_click=lambda k=k: self.recordingClicked.emit(k))
            self.legend.addItem(sample, title)

    # ------------------------------------------------------------------ data
    def set_result(self, result: GroupResult | None, channel: str | None = None) -> None:
        """Show a group's result (None clears); keeps the channel when the new group has it."""
        self._result = result
        self._fill_pickers()
        if result is None:
            self.show_message("No group averaged yet")
            return
        self.plot_stack.setCurrentWidget(self.graphics)
        self.frame_axis.frame_time = result.frame_time
        self.hovered = None
        self._ensure_recording_items(result)
        self.recording_bar.set_recordings(recording_titles(result))
        self.recording_bar.set_focus(self.focus, self.solo)
        self._channel = None
        self.show_channel(channel_to_show(result, channel or self._channel))
        end = max(result.frames - 1, 1) * result.frame_time
        self.plots["raw"].setXRange(
            0.0, end * (1.0 + LABEL_ROOM), padding=0.01
        )  # room for the names at the curves' ends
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
        data = self._data = channel_plot_data(self._result, channel)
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
            if curve is not None:
                item.setData(data.time, curve)
        if data.band is not None:
            self._band_low.setData(data.time, data.band[0])
            self._band_high.setData(data.time, data.band[1])
        self.band.setVisible(data.band is not None)
        fill_template_legend(self.template_legend, data, self.template_items, self._band_sample, self.before_items)
        self._place_end_labels()
        self._apply_pens()
        state = f"  {FLAG_MARK} flagged" if data.flagged else ""
        edits = [e for e in self._result.edits if channel in e.channels and e.targets]  # those that change templates
        if edits:
            state += f"  {EDIT_MARK} {edits[-1].describe()}"
        self.title.setText(f"{self._result.group_path} — {channel}{state}")
        self.title.setToolTip("\n".join(data.reasons) or "no automatic flag")
        self.set_frame(self._frame)

    def show_message(self, text: str) -> None:
        """No curves: why (not averaged yet, averaging, one recording, failed), in place of the plots."""
        if self._result is None and self.plot_stack.currentWidget() is self.message and self.message.text() == text:
            return  # already said: no relayout, no repaint (the 3D view beside repaints with the window)
        self._result, self._data = None, None
        self._clear_curves()
        self.legend.clear()
        self.template_legend.clear()
        self.recording_bar.set_recordings([])
        self.title.setText(text.split("\n", 1)[0])
        self.message.setText(text)
        self.plot_stack.setCurrentWidget(self.message)

    def _clear_curves(self) -> None:
        for stage in STAGES:
            for item in self.recording_items[stage]:
                item.setData([], [])
        for item in (*self.template_items.values(), *self.before_items.values()):
            item.setVisible(False)
        for label in self.end_labels:
            label.setVisible(False)
        self.band.setVisible(False)

    # ------------------------------------------------------------------ recordings in focus
    def set_focus(self, focus: int | None, solo: bool = False) -> None:
        """The view model's recording in focus (None: none) and whether it plays solo."""
        self.focus, self.solo = focus, bool(solo) and focus is not None
        self.recording_bar.set_focus(focus, self.solo)
        self._apply_pens()

    def _state_of(self, k: int) -> str:
        if k == self.focus:
            return "focus"
        if k == self.hovered:
            return "hover"
        return "dimmed" if self.focus is not None else "normal"

    def _apply_pens(self) -> None:
        count = len(self.recording_items["raw"])
        for k in range(count):
            state = self._state_of(k)
            visible = not self.solo or k == self.focus
            for stage in STAGES:
                item = self.recording_items[stage][k]
                item.setPen(recording_pen(k, state))
                item.setShadowPen(FOCUS_OUTLINE if state == "focus" else None)  # apart from a template of a like colour
                item.setVisible(visible)
                item.setZValue(15 if state in ("focus", "hover") else 10)
        named_all = count <= END_LABELS_UP_TO and not self.solo and self._labels_fit
        for k, label in enumerate(self.end_labels):
            label.setVisible(self._data is not None and (named_all or k in (self.focus, self.hovered)))
            label.setOpacity(0.35 if self._state_of(k) == "dimmed" else 1.0)

    def _place_end_labels(self) -> None:
        """Names at the curves' ends, spread to a line of text apart; when the plot is too low for
        all of them, only the recording in focus or under the pointer is named."""
        if self._data is None or not self.end_labels:
            return
        values = self._data.stages["rescaled"]
        pixels = max(self.plots["rescaled"].getViewBox().sceneBoundingRect().height(), 1.0)
        degrees_per_pixel = max(float(np.ptp(values)) if values.size else 0.0, MIN_DEGREES_SPAN) * 1.05 / pixels
        self._labels_fit = len(self.end_labels) * LABEL_PIXELS <= 0.9 * pixels
        for label, y in zip(self.end_labels, spread_labels(values[:, -1], LABEL_PIXELS * degrees_per_pixel)):
            label.setPos(float(self._data.time[-1]), float(y))

    def recording_at(self, scene_pos) -> tuple[str, int] | None:
        """(stage, recording) of the curve under a scene position, if one is within a few pixels."""
        if self._data is None:
            return None
        for stage, plot in self.plots.items():
            box = plot.getViewBox()
            if not box.sceneBoundingRect().contains(scene_pos):
                continue
            point = box.mapSceneToView(scene_pos)
            frame = frame_at_time(point.x(), self._result.frame_time, self._result.frames)
            values = self._data.stages[stage][:, frame].astype(float)
            if self.solo:
                values = np.where(np.arange(len(values)) == self.focus, values, np.inf)
            degrees_per_pixel = box.viewRange()[1][1] - box.viewRange()[1][0]
            degrees_per_pixel /= max(box.sceneBoundingRect().height(), 1.0)
            k = nearest_curve(values, point.y(), HOVER_PIXELS * degrees_per_pixel)
            return None if k is None else (stage, k)
        return None

    def _pointer_moved(self, scene_pos) -> None:
        found = self.recording_at(scene_pos)
        hovered = found[1] if found else None
        if hovered != self.hovered:
            self.hovered = hovered
            self._apply_pens()
            if hovered is not None:
                QToolTip.showText(
                    QCursor.pos() + QPoint(12, 12), recording_titles(self._result)[hovered], self.graphics
                )
            else:
                QToolTip.hideText()

    def _scene_clicked(self, event) -> None:
        if event.button() != Qt.LeftButton:
            return
        found = self.recording_at(event.scenePos())
        if found is not None:
            self.recordingClicked.emit(found[1])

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

"""Flagged channels: reasons, manual flag/unflag, resolved marks, LCAC, and the edits with Undo.

LCAC acts on what the pane says it will, and that is always the channel on screen: the list's
selection follows the channel shown in the plots (picking another channel anywhere drops a
selection that does not hold it), several rows are corrected together only when the channel on
screen is among them, and a selection never passes to another group by name. The reasons of
the channel on screen are shown whole below the list, each recording named in them a link that
brings that recording into focus.
"""

from __future__ import annotations

import re

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (
    QAbstractItemView,
    QComboBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QPushButton,
    QScrollArea,
    QSpinBox,
    QTreeWidget,
    QTreeWidgetItem,
    QVBoxLayout,
    QWidget,
)

from ..core.edits import resolution_of
from ..core.methods import paper_methods, short_label
from ..core.results import FlagChoice, GroupResult
from ..render.palette import HINT_TEXT, recording_color
from ..review.folding import TOOLTIP_CHARACTERS, shown_start

DEFAULT_COMPANION = ""  # the companion combo's data for "the default of each channel"
KIND_LABELS = {
    "residual_jump": "jump",
    "period_disagreement": "period",
    "outlier": "outlier",
    "manual": "by hand",
}
RESOLVED_MARK = "✓"
RECORDING_IN_REASON = re.compile(r"\bX(\d+)\b")


def lcac_target_choices() -> list[tuple[str, tuple[str, ...]]]:
    """The paper templates together ("LA and NA"), then each alone ("LA only")."""
    paper = paper_methods()
    together = (" and ".join(map(short_label, paper)), paper)
    return [together, *((f"{short_label(m)} only", (m,)) for m in paper)]


class FlagsPane(QWidget):
    channelSelected = Signal(str)
    # no None travels in a signal: PySide6 on Python 3.11 loses a reference to None on the way
    flagRequested = Signal(list, object)  # channels, the FlagChoice
    lcacRequested = Signal(list, str, tuple, int)  # channels, companion ("" = default), targets, median window
    undoRequested = Signal(int)  # position of the edit in result.edits
    redoRequested = Signal()
    resolveRequested = Signal(list, bool)  # channels, resolved (False: open again)
    recordingFocused = Signal(int)  # a recording named in a reason was clicked (its index)

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self._result: GroupResult | None = None
        self._current_channel: str | None = None
        self._default_companion = None  # callable(channel) -> str

        self.summary = QLabel("No group averaged")
        self.summary.setWordWrap(True)
        flag_row = self._build_flag_list()
        lcac_box = self._build_lcac_box()
        edit_row = self._build_edit_list()
        layout = QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.addWidget(self.summary)
        layout.addWidget(self.flag_list, 3)
        reasons_row = QHBoxLayout()
        reasons_row.addWidget(self.reasons_scroll, 1)
        reasons_row.addWidget(self.resolve_button, 0, Qt.AlignTop)
        layout.addLayout(reasons_row)
        layout.addLayout(flag_row)
        layout.addWidget(lcac_box)
        layout.addWidget(QLabel("Edits"))
        layout.addWidget(self.edit_list, 2)
        layout.addLayout(edit_row)

        self.flag_list.itemSelectionChanged.connect(self._selection_changed)
        self.flag_list.currentItemChanged.connect(self._current_changed)
        self.flag_button.clicked.connect(self._flag_current)
        self.unflag_button.clicked.connect(lambda: self._flag_selected(FlagChoice.UNFLAGGED))
        self.clear_button.clicked.connect(lambda: self._flag_selected(FlagChoice.AUTOMATIC))
        self.resolve_button.clicked.connect(self._resolve)
        self.reasons.linkActivated.connect(lambda link: self.recordingFocused.emit(int(link.split(":")[1])))
        self.apply_button.clicked.connect(self._apply)
        self.undo_last_button.clicked.connect(self._undo_last)
        self.redo_button.clicked.connect(self.redoRequested)
        self.set_result(None)

    def _build_flag_list(self) -> QHBoxLayout:
        self.flag_list = QTreeWidget()
        self.flag_list.setHeaderLabels(["Channel", "Why"])
        self.flag_list.setSelectionMode(QAbstractItemView.ExtendedSelection)
        self.flag_list.setRootIsDecorated(False)
        self.flag_list.setUniformRowHeights(True)
        self.flag_list.setWordWrap(False)
        self.flag_list.header().setSectionResizeMode(0, QHeaderView.ResizeToContents)
        self.flag_list.header().setStretchLastSection(True)
        self.flag_list.setMinimumHeight(120)
        self.reasons = QLabel("")
        self.reasons.setWordWrap(True)
        self.reasons.setTextFormat(Qt.RichText)
        self.reasons.setToolTip("why the channel on screen is flagged; click a recording to bring it into focus")
        self.reasons.setAlignment(Qt.AlignLeft | Qt.AlignTop)
        self.reasons_scroll = QScrollArea()  # long reasons scroll: the pane keeps its height on a small screen
        self.reasons_scroll.setWidget(self.reasons)
        self.reasons_scroll.setWidgetResizable(True)
        self.reasons_scroll.setFrameShape(QScrollArea.NoFrame)
        self.reasons_scroll.setMaximumHeight(92)
        self.reasons_scroll.setMinimumHeight(36)

        self.flag_button = QPushButton("Flag")
        self.flag_button.setToolTip("flag the channel shown in the plots by hand")
        self.unflag_button = QPushButton("Unflag")
        self.unflag_button.setToolTip("remove the selected channels from the flagged list (kept in the session)")
        self.clear_button = QPushButton("Auto")
        self.clear_button.setToolTip("forget the manual choice for the selected channels")
        self.resolve_button = QPushButton("Resolve")
        self.resolve_button.setToolTip("mark the flag of the channel on screen resolved, or open it again (R)")
        flag_row = QHBoxLayout()
        for button in (self.flag_button, self.unflag_button, self.clear_button):
            flag_row.addWidget(button)
        return flag_row

    def _build_lcac_box(self) -> QGroupBox:
        self.companion = QComboBox()
        self.companion.setToolTip("the other rotation channel of the joint that LCAC aligns with (docs/method.md §6)")
        self.targets = QComboBox()
        for label, targets in lcac_target_choices():
            self.targets.addItem(label, targets)
        self.median_window = QSpinBox(minimum=1, maximum=99, singleStep=2, value=5)
        self.apply_button = QPushButton("Apply LCAC")
        self.apply_button.setStyleSheet("font-weight: bold;")
        lcac_form = QFormLayout()
        lcac_form.addRow("Companion", self.companion)
        lcac_form.addRow("Target", self.targets)
        lcac_form.addRow("Median window", self.median_window)
        lcac_box = QGroupBox("Last-chance angle correction")
        self.lcac_target = QLabel("")
        self.lcac_target.setWordWrap(True)
        lcac_layout = QVBoxLayout(lcac_box)
        lcac_layout.addLayout(lcac_form)
        lcac_layout.addWidget(self.lcac_target)
        lcac_layout.addWidget(self.apply_button)
        return lcac_box

    def _build_edit_list(self) -> QHBoxLayout:
        self.edit_list = QListWidget()
        self.edit_list.setMinimumHeight(70)
        self.edit_list.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        self.edit_list.setToolTip("LCAC edits of this group, oldest first; each can be undone on its own")
        self.undo_last_button = QPushButton("Undo last")
        self.redo_button = QPushButton("Redo")
        edit_row = QHBoxLayout()
        edit_row.addWidget(self.undo_last_button)
        edit_row.addWidget(self.redo_button)
        return edit_row

    def set_default_companion(self, function) -> None:
        self._default_companion = function

    def set_median_window(self, window: int) -> None:
        """The LCAC median window offered, from the averaging parameters."""
        self.median_window.setValue(window)

    # ------------------------------------------------------------------ content
    def set_result(self, result: GroupResult | None, can_redo: bool = False) -> None:
        same_group = result is not None and self._result is not None and result.group_path == self._result.group_path
        selected = set(self.selected_channels()) if same_group else set()  # never carried into another group
        self._result = result
        self.flag_list.blockSignals(True)
        self.flag_list.clear()
        if result is None:
            self.summary.setText("No group averaged. Average it to see its flagged channels.")
        else:
            flagged = result.flagged_channels()
            self.summary.setText(
                f"{len(flagged)} of {len(result.channels)} channels flagged in {result.group_path}"
                + ("" if flagged else " — flag one by hand if the 3D view shows a problem")
            )
            for channel in flagged:
                reasons = [(KIND_LABELS.get(f.kind, f.kind), f.reason) for f in result.flags_of(channel)]
                if result.flag_choice(channel) is FlagChoice.FLAGGED:
                    reasons.append(("by hand", "flagged by hand"))
                short = ", ".join(dict.fromkeys(k for k, _ in reasons))
                resolved = resolution_of(result.edits, channel)
                mark = f"{RESOLVED_MARK} " if resolved else ""
                item = QTreeWidgetItem([mark + channel, short + ": " + reasons[0][1] if reasons else ""])
                if resolved:
                    item.setForeground(0, Qt.darkGray)
                    item.setForeground(1, Qt.darkGray)
                    reasons.append(
                        (
                            "resolved",
                            "resolved"
                            + (f": {shown_start(resolved.note, TOOLTIP_CHARACTERS)}" if resolved.note else ""),
                        )
                    )
                item.setData(0, Qt.UserRole, channel)
                item.setToolTip(1, "\n".join(r for _, r in reasons))
                item.setToolTip(0, "\n".join(r for _, r in reasons))
                self.flag_list.addTopLevelItem(item)
                if channel in selected:
                    item.setSelected(True)
        self.flag_list.blockSignals(False)
        self._fill_edits()
        self._update_buttons(can_redo)
        self._fill_companions()
        self._show_reasons()

    def _fill_edits(self) -> None:
        self.edit_list.clear()
        if self._result is None:
            return
        for position, record in enumerate(self._result.applied):
            edit = record.edit
            row = QWidget()
            label = QLabel(record.describe())
            label.setWordWrap(True)
            undo = QPushButton("Undo")
            undo.setToolTip(f"undo: {edit.describe()}")
            undo.setEnabled(not record.automatic)  # made by the parameters (LCAC: flagged)
            undo.clicked.connect(lambda _checked=False, i=position: self.undoRequested.emit(i))
            line = QHBoxLayout(row)
            line.setContentsMargins(4, 2, 4, 2)
            line.addWidget(label, 1)
            line.addWidget(undo)
            item = QListWidgetItem()
            item.setData(Qt.UserRole, edit.channels[0] if edit.channels else None)
            item.setSizeHint(row.sizeHint())
            self.edit_list.addItem(item)
            self.edit_list.setItemWidget(item, row)

    def _update_buttons(self, can_redo: bool) -> None:
        has = self._result is not None
        channels = self.lcac_channels() if has else []
        self.apply_button.setEnabled(bool(channels))
        if len(channels) == 1:
            self.apply_button.setText(f"Apply LCAC to {channels[0]}")
            self.apply_button.setMinimumWidth(0)
            self.lcac_target.setText(f"Changes <b>{channels[0]}</b>, the channel on screen.")
        elif channels:
            self.apply_button.setText(f"Apply LCAC to {len(channels)} channels")
            self.lcac_target.setText(f"Changes the {len(channels)} selected channels: <b>{', '.join(channels)}</b>.")
        else:
            self.apply_button.setText("Apply LCAC")
            self.lcac_target.setText("")
        self.resolve_button.setEnabled(
            has and self._current_channel in (self._result.flagged_channels() if has else [])
        )
        resolved = has and resolution_of(self._result.edits, self._current_channel or "") is not None
        self.resolve_button.setText("Reopen" if resolved else "Resolve")
        self.flag_button.setEnabled(has and self._current_channel is not None)
        self.unflag_button.setEnabled(has and bool(self.selected_channels()))
        self.clear_button.setEnabled(has and bool(self.selected_channels()))
        self.undo_last_button.setEnabled(has and bool(self._result.edits))
        self.redo_button.setEnabled(has and can_redo)

    def set_current_channel(self, channel: str | None) -> None:
        """The channel shown in the plots: the target of LCAC when nothing is selected here."""
        self._current_channel = channel
        self.flag_list.blockSignals(True)
        if channel not in self.selected_channels():
            self.flag_list.clearSelection()  # a selection the channel on screen is not in is dropped
            self.flag_list.setCurrentItem(None)
            for i in range(self.flag_list.topLevelItemCount()):
                item = self.flag_list.topLevelItem(i)
                if item.data(0, Qt.UserRole) == channel:
                    self.flag_list.setCurrentItem(item)
                    item.setSelected(True)
        self.flag_list.blockSignals(False)
        self._fill_companions()
        self._update_buttons(self.redo_button.isEnabled())
        self._show_reasons()

    def selected_channels(self) -> list[str]:
        return [item.data(0, Qt.UserRole) for item in self.flag_list.selectedItems()]

    def lcac_channels(self) -> list[str]:
        """What Apply LCAC changes: the selected rows when the channel on screen is one of them, else that channel."""
        if self._result is None or self._current_channel is None:
            return []
        selected = self.selected_channels()
        return selected if self._current_channel in selected else [self._current_channel]

    def select_channels(self, channels: list[str]) -> None:
        for i in range(self.flag_list.topLevelItemCount()):
            item = self.flag_list.topLevelItem(i)
            item.setSelected(item.data(0, Qt.UserRole) in channels)

    def _fill_companions(self) -> None:
        """Companion choices of the first channel to correct; "default" picks per channel."""
        self.companion.blockSignals(True)
        previous = self.companion.currentData()
        self.companion.clear()
        channels = self.lcac_channels()
        if self._result is not None and channels:
            first = channels[0]
            default = ""
            if self._default_companion is not None:
                try:
                    default = self._default_companion(first)
                except Exception:  # noqa: BLE001 - a joint without siblings: LCAC will say so
                    default = ""
            label = (
                f"default ({default})" if len(channels) == 1 and default else "default per channel (docs/method.md §6)"
            )
            self.companion.addItem(label, DEFAULT_COMPANION)
            joint = first.rsplit(".", 1)[0]
            skeleton = self._result.skeleton_template.skeleton
            for axis in ("Rx", "Ry", "Rz"):
                candidate = f"{joint}.{axis}"
                if candidate != first and candidate in skeleton.channel_names:
                    self.companion.addItem(candidate, candidate)
            index = self.companion.findData(previous)
            self.companion.setCurrentIndex(max(index, 0))
        self.companion.blockSignals(False)

    # ------------------------------------------------------------------ actions
    def _selection_changed(self) -> None:
        self._fill_companions()
        self._update_buttons(self.redo_button.isEnabled())

    def _current_changed(self, item, _previous) -> None:
        if item is not None:
            self.channelSelected.emit(item.data(0, Qt.UserRole))

    def _flag_current(self) -> None:
        if self._current_channel:
            self.flagRequested.emit([self._current_channel], FlagChoice.FLAGGED)

    def _flag_selected(self, choice: FlagChoice) -> None:
        channels = self.selected_channels()
        if channels:
            self.flagRequested.emit(channels, choice)

    def _apply(self) -> None:
        channels = self.lcac_channels()
        if not channels:
            return
        window = self.median_window.value()
        if window % 2 == 0:
            window += 1
        companion = self.companion.currentData() or DEFAULT_COMPANION
        self.lcacRequested.emit(channels, companion, tuple(self.targets.currentData()), window)

    def _resolve(self) -> None:
        channel = self._current_channel
        if self._result is not None and channel in self._result.flagged_channels():
            self.resolveRequested.emit([channel], resolution_of(self._result.edits, channel) is None)

    def _show_reasons(self) -> None:
        """The reasons of the channel on screen, whole, with the recordings they name as links."""
        channel, result = self._current_channel, self._result
        if result is None or channel not in result.flagged_channels():
            self.reasons.setText(
                f"<span style='color:{HINT_TEXT}'>{channel or ''} is not flagged</span>" if channel else ""
            )
            return
        lines = [f.reason for f in result.flags_of(channel)]
        if result.flag_choice(channel) is FlagChoice.FLAGGED:
            lines.append("flagged by hand")
        resolved = resolution_of(result.edits, channel)
        if resolved is not None:
            lines.append(
                f"{RESOLVED_MARK} resolved"
                + (f": {shown_start(resolved.note, TOOLTIP_CHARACTERS)}" if resolved.note else "")
            )
        count = len(result.recording_names)

        def link(match):
            k = int(match.group(1)) - 1
            if not 0 <= k < count:
                return match.group(0)
            return f"<a href='rec:{k}' style='color:{recording_color(k)}; font-weight:bold'>{match.group(0)}</a>"

        self.reasons.setText(
            "<br>".join(
                f"<b>{channel}</b>: " * (i == 0) + RECORDING_IN_REASON.sub(link, line) for i, line in enumerate(lines)
            )
        )

    def _undo_last(self) -> None:
        if self._result is not None and self._result.edits:
            self.undoRequested.emit(len(self._result.edits) - 1)

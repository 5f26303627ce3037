"""The technique tree: dataset → folders → groups → recordings, with counts, states and problems."""

from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import QHeaderView, QStyle, QTreeWidget, QTreeWidgetItem, QWidget

from ..render.palette import FLAGGED_COLOR, REVIEW_STATUS_COLORS, STATE_COLORS
from ..review.folding import TOOLTIP_CHARACTERS, shown_start
from ..review.workspace import GroupState, TreeNode, Workspace

NAME, SIZE, STATE, REVIEW = range(4)
PATH_ROLE = Qt.UserRole
KIND_ROLE = Qt.UserRole + 1


class TechniqueTree(QTreeWidget):
    groupActivated = Signal(str)  # a group (or one of its recordings) was clicked

    def __init__(self, workspace: Workspace, parent: QWidget | None = None):
        super().__init__(parent)
        self._workspace = workspace
        self.group_items: dict[str, QTreeWidgetItem] = {}
        self.setHeaderLabels(["Technique", "Size", "State", "Review"])
        self.setUniformRowHeights(True)
        self.setAlternatingRowColors(True)
        header = self.header()
        for column in (NAME, SIZE, STATE, REVIEW):
            header.setSectionResizeMode(column, QHeaderView.ResizeToContents)
        header.setStretchLastSection(False)
        self.setIndentation(14)
        self.currentItemChanged.connect(self._current_changed)
        style = self.style()
        self._icons = {
            "dataset": style.standardIcon(QStyle.SP_DriveHDIcon),
            "folder": style.standardIcon(QStyle.SP_DirIcon),
            "group": style.standardIcon(QStyle.SP_DirOpenIcon),
            "recording": style.standardIcon(QStyle.SP_FileIcon),
            "error": style.standardIcon(QStyle.SP_MessageBoxCritical),
            "warning": style.standardIcon(QStyle.SP_MessageBoxWarning),
        }

    def rebuild(self) -> None:
        self.blockSignals(True)
        self.clear()
        self.group_items.clear()
        tree = self._workspace.tree
        if tree is not None:
            top = self._add(None, tree)
            self.addTopLevelItem(top)
            top.setExpanded(True)
            for item in self._walk(top):
                if item.data(0, KIND_ROLE) == "folder":
                    item.setExpanded(True)
        self.blockSignals(False)
        for group in self.group_items:
            self.update_group(group)
        if self._workspace.current_group:
            self.select_group(self._workspace.current_group)

    def _walk(self, item: QTreeWidgetItem):
        yield item
        for i in range(item.childCount()):
            yield from self._walk(item.child(i))

    def _add(self, parent: QTreeWidgetItem | None, node: TreeNode) -> QTreeWidgetItem:
        item = QTreeWidgetItem(parent) if parent is not None else QTreeWidgetItem()
        item.setText(NAME, node.name)
        item.setData(0, PATH_ROLE, node.group or node.path)
        item.setData(0, KIND_ROLE, node.kind)
        icon = self._icons.get(node.kind, self._icons["folder"])
        tooltip = [node.path]
        if node.kind in ("dataset", "folder"):
            item.setText(SIZE, f"{node.recording_count} rec.")
            tooltip.append(f"{node.group_count} technique groups, {node.recording_count} recordings")
        elif node.kind == "group":
            size = f"{node.recording_count} rec."
            if node.broken_count:
                size += f" · {node.broken_count} broken"
            item.setText(SIZE, size)
            self.group_items[node.path] = item
        elif node.kind == "recording":
            item.setText(SIZE, f"{node.frames} frames")
        else:  # broken, or a folder not scanned
            item.setText(SIZE, "not scanned" if node.kind == "skipped" else "unreadable")
            item.setForeground(NAME, QBrush(QColor(FLAGGED_COLOR)))
            item.setForeground(SIZE, QBrush(QColor(FLAGGED_COLOR)))
        if node.errors:
            icon = self._icons["error"]
            tooltip += node.errors
        if node.warnings:
            if not node.errors:
                icon = self._icons["warning"]
            tooltip += node.warnings
        item.setIcon(NAME, icon)
        item.setToolTip(NAME, "\n".join(tooltip))
        item.setToolTip(SIZE, "\n".join(tooltip))
        for child in node.children:
            self._add(item, child)
        return item

    def update_group(self, group_path: str) -> None:
        """Refresh the state, edits and review columns of a group row."""
        item = self.group_items.get(group_path)
        if item is None:
            return
        workspace = self._workspace
        state = workspace.group_state(group_path)
        label = workspace.group_state_label(group_path)
        edits = workspace.edits(group_path)
        if edits:
            label += f" ✎{len(edits)}"
        item.setText(STATE, label)
        item.setForeground(STATE, QBrush(QColor(STATE_COLORS[state.value])))
        lines = [f"state: {label}"]
        if state is GroupState.ERROR:
            lines.append(workspace.group_error(group_path) or "")
        flagged = workspace.flagged_channels(group_path)
        if flagged:
            lines.append("flagged: " + ", ".join(flagged))
        lines += [edit.describe() for edit in edits]
        item.setToolTip(STATE, "\n".join(lines))
        if state is GroupState.ERROR:
            item.setIcon(NAME, self._icons["error"])
        status = workspace.status(group_path) if workspace.session else ""
        item.setText(REVIEW, status)
        item.setForeground(REVIEW, QBrush(QColor(REVIEW_STATUS_COLORS.get(status, REVIEW_STATUS_COLORS["to review"]))))
        note = workspace.note(group_path) if workspace.session else ""
        item.setToolTip(REVIEW, shown_start(note, TOOLTIP_CHARACTERS) or "no note")

    def select_group(self, group_path: str) -> None:
        item = self.group_items.get(group_path)
        if item is not None and self.currentItem() is not item:
            self.blockSignals(True)
            self.setCurrentItem(item)
            self.blockSignals(False)
            self.scrollToItem(item)

    def _current_changed(self, item: QTreeWidgetItem | None, _previous) -> None:
        if item is None:
            return
        if item.data(0, KIND_ROLE) in ("group", "recording", "broken"):
            self.groupActivated.emit(item.data(0, PATH_ROLE))

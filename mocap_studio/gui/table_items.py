"""Table parts of the metrics pane: column titles written bottom-up, numbers that sort by value."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QHeaderView, QTableWidgetItem


class VerticalHeader(QHeaderView):
    """Column titles written bottom-up, so 60 channel columns fit side by side."""

    def __init__(self, parent=None):
        super().__init__(Qt.Horizontal, parent)
        self.setSectionsClickable(False)

    def sizeHint(self):
        hint = super().sizeHint()
        model = self.model()
        if model is not None and model.columnCount():
            metrics = self.fontMetrics()
            longest = max(
                metrics.horizontalAdvance(str(model.headerData(c, Qt.Horizontal) or ""))
                for c in range(model.columnCount())
            )
            hint.setHeight(longest + 12)
        return hint

    def paintSection(self, painter, rect, index):
        text = str(self.model().headerData(index, Qt.Horizontal) or "")
        painter.save()
        painter.fillRect(rect, self.palette().button())
        painter.setPen(self.palette().mid().color())
        painter.drawLine(rect.topRight(), rect.bottomRight())
        painter.setPen(self.palette().buttonText().color())
        metrics = self.fontMetrics()
        painter.translate(rect.center().x() + metrics.ascent() / 2 - 1, rect.bottom() - 6)
        painter.rotate(-90)
        painter.drawText(0, 0, text)
        painter.restore()


class NumberItem(QTableWidgetItem):
    """Sorts by value, not by text."""

    def __init__(self, value: float | None, digits: int = 2):
        super().__init__("—" if value is None or not math.isfinite(value) else f"{value:.{digits}f}")
        self.value = value if value is not None and math.isfinite(value) else -math.inf
        self.setTextAlignment(Qt.AlignRight | Qt.AlignVCenter)

    def __lt__(self, other):
        if isinstance(other, NumberItem):
            return self.value < other.value
        return super().__lt__(other)

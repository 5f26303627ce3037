"""The log: what the workspace did and every error, with the time, so nothing fails silently."""

from __future__ import annotations

import html
import time

from PySide6.QtWidgets import QPlainTextEdit, QWidget

from ..render.palette import LOG_COLORS, TIMESTAMP_TEXT
from ..review.log import LogLevel


class LogPane(QPlainTextEdit):
    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self.setReadOnly(True)
        self.setMaximumBlockCount(5000)
        self.setLineWrapMode(QPlainTextEdit.NoWrap)
        self.entries: list[tuple[str, str]] = []  # (level, message) for tests and the smoke check

    def add(self, level: LogLevel, message: str) -> None:
        level = LogLevel(level)
        self.entries.append((level, message))
        stamp = time.strftime("%H:%M:%S")
        color = LOG_COLORS.get(level, LOG_COLORS[LogLevel.INFO])
        prefix = "" if level is LogLevel.INFO else f"{level.upper()}: "
        text = html.escape(prefix + message).replace("\n", "<br>")
        self.appendHtml(
            f'<span style="color:{TIMESTAMP_TEXT}">{stamp}</span> <span style="color:{color}">{text}</span>'
        )

    def errors(self) -> list[str]:
        return [m for level, m in self.entries if level is LogLevel.ERROR]

"""How much a line of the log matters: the workspace's log, the session's notices and the log pane."""

from __future__ import annotations

from enum import StrEnum


class LogLevel(StrEnum):
    DEBUG = "debug"  # a bug's traceback, for the developer
    INFO = "info"
    WARNING = "warning"
    ERROR = "error"

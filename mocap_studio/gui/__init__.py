"""The review workspace GUI (PySide6). Only imported when the window opens: the core never loads Qt."""

from .none_refcount_guard import protect as _protect_none

_protect_none()  # before any widget exists: see none_refcount_guard for the PySide6 bug it works around

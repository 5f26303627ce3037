"""The review workspace GUI (PySide6). Only imported when the window opens: the core never loads Qt.
Start-up work-arounds live in ``gui.runtime``."""

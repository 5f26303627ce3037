"""Start the review window: ``mocap-studio [PATH] [--demo] [--smoke-test OUT.png]``."""

from __future__ import annotations

import sys
import traceback
from pathlib import Path

from ..review.evented import cause_of
from ..review.log import LogLevel

APP_NAME = "MoCap Studio"
ORGANIZATION = "MoCapStudio"


def icon_path() -> Path | None:
    package = Path(__file__).resolve().parents[1]
    for candidate in (package.parent / "resources" / "icon.png", package / "resources" / "icon.png"):
        if candidate.is_file():
            return candidate
    return None


def application():
    """The QApplication, created once with the product's name and icon."""
    from PySide6.QtGui import QIcon
    from PySide6.QtWidgets import QApplication

    from . import runtime

    app = QApplication.instance()
    if app is None:
        app = QApplication(sys.argv[:1])
    runtime.start()
    app.setApplicationName(APP_NAME)
    app.setOrganizationName(ORGANIZATION)
    icon = icon_path()
    if icon is not None:
        app.setWindowIcon(QIcon(str(icon)))
    return app


def _install_excepthook(window) -> None:
    """An exception escaping a Qt slot goes to the log pane instead of ending the program."""
    previous = sys.excepthook

    def hook(kind, value, tb):
        try:
            cause = cause_of(value)  # what a model's observer raised, not the event that carried it
            window.show_message(f"Unexpected error: {type(cause).__name__}: {cause}")
            window.log_pane.add(LogLevel.DEBUG, "".join(traceback.format_exception(kind, value, tb)).rstrip())
        except Exception:  # noqa: BLE001 - the window may be gone already
            previous(kind, value, tb)

    sys.excepthook = hook


def run_gui(path: str | None = None, demo: bool = False, smoke_test: str | None = None) -> int:
    app = application()
    from .main_window import MainWindow

    if smoke_test:
        from .smoke_test import run_smoke_test

        return run_smoke_test(app, smoke_test, path=path, demo=demo)
    window = MainWindow()
    _install_excepthook(window)
    window.show()
    if demo:
        window.guarded(window.open_demo)
    elif path:
        window.guarded(lambda: window.open_dataset(path))
    return int(app.exec())

"""What the window reads and writes on disk: the recent datasets, a dropped folder, and the
exports (templates, report, PNG pictures, the session under another name)."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QBuffer, QByteArray, QIODevice, QSettings, Qt
from PySide6.QtWidgets import QApplication, QFileDialog, QWidget

from ..core.atomic import atomic_write_bytes, atomic_write_text
from ..core.errors import MocapInputError
from ..review.log import LogLevel
from .export_image import save_widget_png, widget_png_bytes

MAX_RECENT = 10


class RecentDatasets:
    """The datasets opened last, newest first, kept in the application's settings."""

    def __init__(self, settings: QSettings):
        self._settings = settings

    def paths(self) -> list[str]:
        value = self._settings.value("recent", [])
        if isinstance(value, str):
            value = [value]
        return [str(v) for v in (value or [])]

    def remember(self, path: Path) -> None:
        resolved = str(Path(path).resolve())
        recent = [resolved] + [p for p in self.paths() if p != resolved]
        self._settings.setValue("recent", recent[:MAX_RECENT])
        self._settings.sync()


def dropped_folder(event) -> Path | None:
    """The first local folder in a drag-and-drop event, if any."""
    mime = event.mimeData()
    if not mime.hasUrls():
        return None
    for url in mime.urls():
        if url.isLocalFile() and Path(url.toLocalFile()).is_dir():
            return Path(url.toLocalFile())
    return None


def save_window_png(window: QWidget, path: str | Path) -> Path:
    """The window as on screen; the screen grab includes the OpenGL 3D view, which a widget grab
    leaves black. Without a real screen (offscreen platform) the widget grab is used."""
    QApplication.processEvents()
    screen = window.screen()
    pixmap = screen.grabWindow(window.winId()) if screen is not None else None
    if pixmap is None or pixmap.isNull() or QApplication.platformName() in ("offscreen", "minimal"):
        data = widget_png_bytes(window)
    else:
        array = QByteArray()
        buffer = QBuffer(array)
        buffer.open(QIODevice.WriteOnly)
        pixmap.save(buffer, "PNG")
        buffer.close()
        data = bytes(array)
    atomic_write_bytes(path, data)
    return Path(path)


class WindowExports:
    """The File menu's exports of the main window: each has a command and a dialog in front of it."""

    def __init__(self, window):
        self._window = window
        self._workspace = window.workspace

    def templates(self, folder: str | Path, fmt: str) -> list[Path]:
        """The current group's templates into ``folder``/``group``."""
        group = self._workspace.current_group
        target = Path(folder) / ("" if group in (None, ".") else group)
        written = self._workspace.export_templates(target, fmt)
        self._window.statusBar().showMessage(f"wrote {len(written)} template(s) to {target}", 6000)
        return written

    def ask_templates(self, fmt: str) -> None:
        if self._workspace.result() is None:
            raise MocapInputError("average the group before exporting its templates")
        folder = QFileDialog.getExistingDirectory(self._window, f"Export the templates as {fmt.upper()} into")
        if folder:
            self.templates(folder, fmt)

    def ask_report(self) -> None:
        if self._workspace.result() is None:
            raise MocapInputError("average the group before exporting its report")
        name = (self._workspace.current_group or "group").replace("/", "_") + "_report.json"
        path, _ = QFileDialog.getSaveFileName(self._window, "Export the report", name, "JSON (*.json)")
        if path:
            self._workspace.export_report(path)

    def ask_review_report(self) -> None:
        """The printable review report of the dataset, as HTML or PDF."""
        if self._workspace.dataset is None:
            raise MocapInputError("open a dataset first")
        name = (Path(self._workspace.dataset.root).name or "dataset") + "_review.html"
        path, _ = QFileDialog.getSaveFileName(self._window, "Review report", name, "HTML (*.html);;PDF (*.pdf)")
        if path:
            self.review_report(path)

    def review_report(self, path: str | Path) -> Path:
        """Write the report of what the window shows now (the averaged groups; no averaging)."""
        from ..render.report_still import review_report_text
        from .report_pdf import html_to_pdf

        path = Path(path)
        if path.suffix.lower() not in (".html", ".htm", ".pdf"):
            path = path.with_suffix(".html")
        QApplication.setOverrideCursor(Qt.WaitCursor)
        try:
            text = review_report_text(self._workspace, on_problem=lambda m: self._workspace.log(m, LogLevel.WARNING))
            html_to_pdf(text, path) if path.suffix.lower() == ".pdf" else atomic_write_text(path, text)
        finally:
            QApplication.restoreOverrideCursor()
        self._workspace.log(f"wrote the review report {path}")
        return path

    def png(self, what: str, path: str | Path) -> Path:
        """ "plots", "metrics" or "window" as a PNG picture."""
        window = self._window
        if what == "plots":
            window.plots.save_png(path)
        elif what == "metrics":
            save_widget_png(window.metrics_pane, path)
        else:
            save_window_png(window, path)
        window.log(f"wrote {path}")
        return Path(path)

    def ask_png(self, what: str) -> None:
        path, _ = QFileDialog.getSaveFileName(self._window, "Save as PNG", f"{what}.png", "PNG image (*.png)")
        if path:
            self.png(what, path)

    def ask_session(self) -> None:
        session = self._workspace.session
        if session is None:
            raise MocapInputError("open a dataset first")
        path, _ = QFileDialog.getSaveFileName(
            self._window, "Save the review session", str(session.path or ""), "Session (*.json)"
        )
        if path:
            self._workspace.save_session(path)

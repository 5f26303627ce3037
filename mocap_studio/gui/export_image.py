"""PNG snapshots of widgets, written atomically."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QBuffer, QByteArray, QIODevice
from PySide6.QtWidgets import QWidget

from ..core.atomic import atomic_write_bytes
from ..core.errors import MocapInputError


def widget_png_bytes(widget: QWidget) -> bytes:
    pixmap = widget.grab()
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.WriteOnly)
    if not pixmap.save(buffer, "PNG"):
        raise MocapInputError("could not encode the picture as PNG")
    buffer.close()
    return bytes(data)


def save_widget_png(widget: QWidget, path: str | Path) -> Path:
    path = Path(path)
    try:
        atomic_write_bytes(path, widget_png_bytes(widget))
    except OSError as exc:
        raise MocapInputError(f"cannot write: {exc.strerror or exc}", path) from None
    return path

"""PNG snapshots of widgets, written atomically."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from PySide6.QtCore import QBuffer, QByteArray, QIODevice
from PySide6.QtWidgets import QWidget

from ..core.atomic import atomic_write_bytes
from ..core.errors import MocapInputError

if TYPE_CHECKING:
    from PySide6.QtGui import QImage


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


def grab_with_views(widget: QWidget, views) -> QImage:
    """``widget`` as an image with each 3D view painted in: a plain widget grab cannot read an
    OpenGL surface. ``views``: (the view's widget, a function giving its (H, W, 3+) pixels)."""
    import numpy as np
    from PySide6.QtGui import QImage, QPainter

    image = widget.grab().toImage()
    ratio = image.devicePixelRatio() or 1.0
    painter = QPainter(image)
    for view, pixels_of in views:
        if not view.isVisible():
            continue
        pixels = np.ascontiguousarray(np.asarray(pixels_of())[..., :3])
        h, w = pixels.shape[:2]
        rendered = QImage(pixels.data, w, h, 3 * w, QImage.Format_RGB888).copy()
        corner = view.mapTo(widget, view.rect().topLeft())
        painter.drawImage(
            int(corner.x() * ratio),
            int(corner.y() * ratio),
            rendered.scaled(int(view.width() * ratio), int(view.height() * ratio)),
        )
    painter.end()
    return image

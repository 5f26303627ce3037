"""The review report printed to PDF by Qt: its rich-text engine lays out the report's HTML
(tables, headings, the embedded pictures, registered as the document's image resources because
it does not read ``data:`` URIs itself) on A4 pages. Needs a Qt application (off screen will do)."""

from __future__ import annotations

import base64
import re
from pathlib import Path

from ..core.atomic import atomic_write_bytes

DATA_URI = re.compile(r"src='(data:image/png;base64,([A-Za-z0-9+/=]+))'")
PAGE_WIDTH_PX = 900  # the pictures are scaled to the text width of an A4 page at this layout width


def html_to_pdf(text: str, out: str | Path) -> Path:
    from PySide6.QtCore import QBuffer, QByteArray, QIODevice, QMarginsF, QUrl
    from PySide6.QtGui import QImage, QPageLayout, QPageSize, QPdfWriter, QTextDocument
    from PySide6.QtWidgets import QApplication

    app = QApplication.instance() or QApplication(["mocap-studio-report", "-platform", "offscreen"])  # noqa: F841
    document = QTextDocument()
    images = {}
    for number, match in enumerate(DATA_URI.finditer(text)):
        name = f"image{number}.png"
        image = QImage.fromData(base64.b64decode(match.group(2)), "PNG")
        images[match.group(1)] = (name, image)
        document.addResource(QTextDocument.ImageResource, QUrl(name), image)
    for uri, (name, image) in images.items():
        width = min(image.width(), PAGE_WIDTH_PX)
        text = text.replace(f"src='{uri}'", f"src='{name}' width='{width}'")
    document.setHtml(text)
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.WriteOnly)
    writer = QPdfWriter(buffer)
    writer.setPageLayout(QPageLayout(QPageSize(QPageSize.A4), QPageLayout.Portrait, QMarginsF(15, 15, 15, 15)))
    writer.setResolution(110)
    document.setPageSize(writer.pageLayout().paintRectPixels(writer.resolution()).size().toSizeF())
    document.print_(writer)
    del writer  # ends the PDF in the buffer
    buffer.close()
    atomic_write_bytes(out, bytes(data))  # the file appears complete, or not at all
    return Path(out)

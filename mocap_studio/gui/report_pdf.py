"""The review report printed to PDF by Qt: its rich-text engine lays out the report's HTML
(tables, headings, the embedded pictures, registered as the document's image resources because
it does not read ``data:`` URIs itself) on A4 pages. Needs a Qt application (off screen will do).

Printable means: every picture within the margins, at the size its PNG says (a heatmap made for
the page prints its labels at the size they were drawn, ``core/figures.py``), else shrunk to the
text width; and no heading left alone at the foot of a page (Qt's engine knows no
``page-break-after: avoid``: such a heading is moved to the next page and the layout redone)."""

from __future__ import annotations

import base64
import re
from pathlib import Path

from ..core.atomic import atomic_write_bytes

DATA_URI = re.compile(r"src='(data:image/png;base64,([A-Za-z0-9+/=]+))'")
HEADING = re.compile(r"<h[1-6]\b")  # in the order Qt makes their heading blocks
RESOLUTION_DPI = 110  # the layout's pixels per inch on paper
MARGIN_MM = 15
INCH_PER_METRE = 39.3701


def html_to_pdf(text: str, out: str | Path) -> Path:
    from PySide6.QtCore import QBuffer, QByteArray, QIODevice, QMarginsF, QUrl
    from PySide6.QtGui import QImage, QPageLayout, QPageSize, QPdfWriter, QTextDocument
    from PySide6.QtWidgets import QApplication

    app = QApplication.instance() or QApplication(["mocap-studio-report", "-platform", "offscreen"])  # noqa: F841
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.WriteOnly)
    writer = QPdfWriter(buffer)
    margins = QMarginsF(MARGIN_MM, MARGIN_MM, MARGIN_MM, MARGIN_MM)
    writer.setPageLayout(QPageLayout(QPageSize(QPageSize.A4), QPageLayout.Portrait, margins))
    writer.setResolution(RESOLUTION_DPI)
    page = writer.pageLayout().paintRectPixels(writer.resolution()).size().toSizeF()

    document = QTextDocument()
    text_width = page.width() - 2 * document.documentMargin()
    images = {}
    for number, match in enumerate(DATA_URI.finditer(text)):
        name = f"image{number}.png"
        image = QImage.fromData(base64.b64decode(match.group(2)), "PNG")
        images[match.group(1)] = (name, image)
        document.addResource(QTextDocument.ImageResource, QUrl(name), image)
    for uri, (name, image) in images.items():
        width = int(min(printed_width(image), text_width))
        text = text.replace(f"src='{uri}'", f"src='{name}' width='{width}'")
    document.setPageSize(page)
    keep_headings_with_their_content(document, text)
    document.print_(writer)
    del writer  # ends the PDF in the buffer
    buffer.close()
    atomic_write_bytes(out, bytes(data))  # the file appears complete, or not at all
    return Path(out)


def printed_width(image) -> float:
    """The picture's width in layout pixels at the resolution its PNG gives (96 dpi without one)."""
    dots_per_inch = image.dotsPerMeterX() / INCH_PER_METRE or 96.0
    return image.width() * RESOLUTION_DPI / dots_per_inch


def keep_headings_with_their_content(document, text: str) -> str:
    """``text`` with a page break before every heading that would stand at the foot of a page,
    its content on the next; set on ``document`` (whose page size is set). The first such heading
    is moved and the whole layout redone, since each move shifts what follows; a heading moved
    once stays where it went (what follows it may be taller than a page)."""
    height = document.pageSize().height()
    tags = list(HEADING.finditer(text))
    moved: set[int] = set()
    while True:
        document.setHtml(text)
        layout = document.documentLayout()
        number, block, stranded = -1, document.begin(), None
        while block.isValid() and stranded is None:
            following = block.next()
            if block.blockFormat().headingLevel() > 0:
                number += 1
                late = following.isValid() and _page_of(layout, following, height) > _page_of(layout, block, height)
                if late and number not in moved and number < len(tags):
                    stranded = number
            block = following
        if stranded is None:
            return text
        moved.add(stranded)
        tags = list(HEADING.finditer(text))
        tag = tags[stranded]
        text = text[: tag.end()] + " style='page-break-before: always'" + text[tag.end() :]


def _page_of(layout, block, page_height: float) -> int:
    """The page a block's first line is printed on."""
    top = layout.blockBoundingRect(block).top()
    lines = block.layout()
    if lines is not None and lines.lineCount():
        top += lines.lineAt(0).y()
    return int(top // page_height)

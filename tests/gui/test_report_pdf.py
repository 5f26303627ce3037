"""The printed review report: pictures within the margins at the size their PNG gives, and no
heading left at the foot of a page with its content on the next."""

from __future__ import annotations

import base64
import io
import re

import numpy as np
import pytest

from mocap_studio.gui import report_pdf


@pytest.fixture(scope="module")
def app():
    from PySide6.QtWidgets import QApplication

    return QApplication.instance() or QApplication(["test", "-platform", "offscreen"])


def png(width: int, height: int, dpi: int | None = None) -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.full((height, width, 3), 90, np.uint8)).save(
        buffer, "PNG", **({"dpi": (dpi, dpi)} if dpi else {})
    )
    return buffer.getvalue()


def test_a_picture_prints_at_its_resolution_and_never_wider_than_the_text(app):
    from PySide6.QtGui import QImage

    drawn_at_200 = QImage.fromData(png(1380, 100, dpi=200), "PNG")
    assert report_pdf.printed_width(drawn_at_200) == pytest.approx(1380 * report_pdf.RESOLUTION_DPI / 200, rel=1e-3)
    plain = QImage.fromData(png(1000, 100), "PNG")  # no resolution: 96 dpi, as a browser takes it
    assert report_pdf.printed_width(plain) == pytest.approx(1000 * report_pdf.RESOLUTION_DPI / 96, rel=1e-2)


def page_of_heading_and_next(document, heading: str) -> tuple[int, int]:
    layout, height = document.documentLayout(), document.pageSize().height()
    block = document.begin()
    while block.isValid() and block.text() != heading:
        block = block.next()
    return report_pdf._page_of(layout, block, height), report_pdf._page_of(layout, block.next(), height)


def test_a_heading_goes_to_the_page_of_its_picture(app):
    from PySide6.QtCore import QSizeF, QUrl
    from PySide6.QtGui import QImage, QTextDocument

    document = QTextDocument()
    document.setPageSize(QSizeF(600, 800))
    document.addResource(QTextDocument.ImageResource, QUrl("pic.png"), QImage.fromData(png(400, 300), "PNG"))
    for lines in range(10, 60):  # as many lines as leave the heading, not its picture, on the first page
        text = "<p>line</p>" * lines + "<h3>Still</h3><div><img src='pic.png'></div><p>after</p>"
        document.setHtml(text)
        if page_of_heading_and_next(document, "Still") == (0, 1):
            break
    else:
        pytest.fail("no layout strands the heading")
    fixed = report_pdf.keep_headings_with_their_content(document, text)
    assert "<h3 style='page-break-before: always'>" in fixed
    assert page_of_heading_and_next(document, "Still") == (1, 1)


def test_the_pdf_is_a4_with_every_heading_and_picture(app, tmp_path):
    # 3.45 × 1.5 in: five fit one page; shrunk to the text width only, they would take two
    picture = base64.b64encode(png(1380, 600, dpi=400)).decode("ascii")
    sections = "".join(
        f"<h2>Group {k}</h2><p>note</p><div><img src='data:image/png;base64,{picture}'></div>" for k in range(5)
    )
    out = report_pdf.html_to_pdf(f"<html><body><h1>Report</h1>{sections}</body></html>", tmp_path / "r.pdf")
    data = out.read_bytes()
    pages = re.findall(rb"/MediaBox \[([^\]]*)\]", data)
    assert data.startswith(b"%PDF") and len(pages) == 1
    assert {tuple(round(float(v)) for v in page.split()) for page in pages} == {(0, 0, 595, 842)}  # A4 in points

"""Draw the application icon: a figure in a front kick over two fainter repetitions of it.

The fainter figures stand for the recordings being averaged, the bright one for the template.
Writes ``resources/mocap-studio.svg``, ``resources/icons/<N>x<N>/mocap-studio.png`` for every
size the desktop entry installs, ``resources/icon.png`` (256 px) and the in-package copy
``mocap_studio/resources/icon.png`` that the running window sets as its icon.

Run from the repository root: ``python packaging/make_icon.py``. PNGs are rendered from the SVG
with Qt's SVG renderer so every size shows the same drawing.
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ICON_SIZES = (256, 128, 64, 48, 32)
CANVAS = 256

# joints of a left-leg front kick on a 256×256 canvas (y grows downwards)
FIGURE_JOINTS = {
    "head": (112, 52),
    "neck": (116, 78),
    "hips": (122, 146),
    "l_shoulder": (104, 86),
    "l_elbow": (84, 116),
    "l_hand": (96, 140),
    "r_shoulder": (128, 84),
    "r_elbow": (150, 104),
    "r_hand": (140, 128),
    "l_knee": (160, 132),
    "l_foot": (206, 104),
    "r_knee": (116, 190),
    "r_foot": (110, 230),
}
FIGURE_BONES = (
    ("neck", "hips"),
    ("neck", "l_shoulder"),
    ("l_shoulder", "l_elbow"),
    ("l_elbow", "l_hand"),
    ("neck", "r_shoulder"),
    ("r_shoulder", "r_elbow"),
    ("r_elbow", "r_hand"),
    ("hips", "l_knee"),
    ("l_knee", "l_foot"),
    ("hips", "r_knee"),
    ("r_knee", "r_foot"),
)

BACKGROUND_TOP = "#1d3557"
BACKGROUND_BOTTOM = "#0b1626"
REPETITION_COLOUR = "#7fb3d5"
TEMPLATE_COLOUR = "#ffb703"
MARKER_COLOUR = "#ffffff"


def _rotated(point: tuple[float, float], degrees: float, pivot: tuple[float, float]) -> tuple[float, float]:
    angle = math.radians(degrees)
    x, y = point[0] - pivot[0], point[1] - pivot[1]
    return (pivot[0] + x * math.cos(angle) - y * math.sin(angle), pivot[1] + x * math.sin(angle) + y * math.cos(angle))


def _repetition(kick_offset_degrees: float, shift_x: float) -> dict[str, tuple[float, float]]:
    """The figure with the kicking leg lifted a little more or less, as a repetition differs."""
    joints = {name: (x + shift_x, y) for name, (x, y) in FIGURE_JOINTS.items()}
    hips = joints["hips"]
    for name in ("l_knee", "l_foot"):
        joints[name] = _rotated(joints[name], kick_offset_degrees, hips)
    return joints


def _figure_svg(joints, colour: str, bone_width: float, opacity: float, markers: bool) -> str:
    parts = [f'<g stroke="{colour}" stroke-width="{bone_width:g}" stroke-linecap="round" opacity="{opacity:g}">']
    for a, b in FIGURE_BONES:
        (x1, y1), (x2, y2) = joints[a], joints[b]
        parts.append(f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}"/>')
    parts.append("</g>")
    hx, hy = joints["head"]
    parts.append(f'<circle cx="{hx:.1f}" cy="{hy:.1f}" r="17" fill="{colour}" opacity="{opacity:g}"/>')
    if markers:
        parts.append(f'<g fill="{MARKER_COLOUR}">')
        for name, (x, y) in joints.items():
            if name != "head":
                parts.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="6.5"/>')
        parts.append("</g>")
    return "\n".join(parts)


def icon_svg() -> str:
    repetitions = [_repetition(-16, -6), _repetition(14, 6)]
    body = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{CANVAS}" height="{CANVAS}" viewBox="0 0 {CANVAS} {CANVAS}">',
        "<title>MoCap Studio</title>",
        '<defs><linearGradient id="bg" x1="0" y1="0" x2="0" y2="1">'
        f'<stop offset="0" stop-color="{BACKGROUND_TOP}"/><stop offset="1" stop-color="{BACKGROUND_BOTTOM}"/>'
        "</linearGradient></defs>",
        f'<rect x="8" y="8" width="{CANVAS - 16}" height="{CANVAS - 16}" rx="44" ry="44" fill="url(#bg)"/>',
    ]
    for joints in repetitions:
        body.append(_figure_svg(joints, REPETITION_COLOUR, 13, 0.45, markers=False))
    body.append(_figure_svg(FIGURE_JOINTS, TEMPLATE_COLOUR, 16, 1.0, markers=True))
    body.append("</svg>")
    return "\n".join(body) + "\n"


def render_png(svg_text: str, size: int) -> bytes:
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    from PySide6.QtCore import QBuffer, QByteArray, QIODevice, Qt
    from PySide6.QtGui import QGuiApplication, QImage, QPainter
    from PySide6.QtSvg import QSvgRenderer

    _app = QGuiApplication.instance() or QGuiApplication(sys.argv[:1])
    renderer = QSvgRenderer(QByteArray(svg_text.encode("utf-8")))
    if not renderer.isValid():
        raise RuntimeError("the icon SVG does not parse")
    image = QImage(size, size, QImage.Format_ARGB32)
    image.fill(Qt.transparent)
    painter = QPainter(image)
    painter.setRenderHint(QPainter.Antialiasing)
    renderer.render(painter)
    painter.end()
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.WriteOnly)
    image.save(buffer, "PNG")
    buffer.close()
    return bytes(data)


def main() -> int:
    sys.path.insert(0, str(REPO))
    from mocap_studio.core.atomic import atomic_write_bytes, atomic_write_text

    svg_text = icon_svg()
    resources = REPO / "resources"
    atomic_write_text(resources / "mocap-studio.svg", svg_text)
    for size in ICON_SIZES:
        png = render_png(svg_text, size)
        atomic_write_bytes(resources / "icons" / f"{size}x{size}" / "mocap-studio.png", png)
        if size == 256:
            atomic_write_bytes(resources / "icon.png", png)
            atomic_write_bytes(REPO / "mocap_studio" / "resources" / "icon.png", png)
            atomic_write_text(REPO / "mocap_studio" / "resources" / "icon.svg", svg_text)
    print(f"icon written: {resources}/mocap-studio.svg and PNGs at {', '.join(map(str, ICON_SIZES))} px")
    return 0


if __name__ == "__main__":
    sys.exit(main())

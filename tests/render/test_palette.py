"""The one palette: recordings and methods stay apart for readers with the common colour-vision
deficiencies, every view takes its colours from it, and the helpers convert exactly."""

from __future__ import annotations

import itertools
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mocap_studio.core.methods import method_keys, methods
from mocap_studio.render import palette

# Machado, Oliveira & Fernandes (2009), severity 1.0, on linear RGB
SIMULATIONS = {
    "normal": np.eye(3),
    "deuteranopia": np.array(
        [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413], [-0.011820, 0.042940, 0.968881]]
    ),
    "protanopia": np.array(
        [[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216], [-0.003882, -0.048116, 1.051998]]
    ),
    "tritanopia": np.array(
        [[1.255528, -0.076749, -0.178779], [-0.078411, 0.930809, 0.147602], [0.004733, 0.691367, 0.303900]]
    ),
}
MIN_DELTA_E = 15.0  # CIE76; about 2.3 is a just noticeable difference


def lab(hex_colors, simulation):
    rgb = np.array([[int(c[i : i + 2], 16) / 255 for i in (1, 3, 5)] for c in hex_colors])
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    linear = np.clip(linear @ simulation.T, 0.0, 1.0)
    xyz = linear @ np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]).T
    xyz /= np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.stack([116 * f[:, 1] - 16, 500 * (f[:, 0] - f[:, 1]), 200 * (f[:, 1] - f[:, 2])], axis=1)


@pytest.mark.parametrize("simulation", list(SIMULATIONS))
@pytest.mark.parametrize(
    "colors", [palette.RECORDING_COLORS, tuple(m.colour for m in methods())], ids=["recordings", "methods"]
)
def test_every_pair_stays_distinguishable(colors, simulation):
    points = lab(colors, SIMULATIONS[simulation])
    closest = min(np.linalg.norm(points[i] - points[j]) for i, j in itertools.combinations(range(len(colors)), 2))
    assert closest > MIN_DELTA_E


def test_each_averaging_method_has_its_own_colour_and_recordings_cycle():
    assert [palette.method_color(m) for m in method_keys()] == [m.colour for m in methods()]
    assert len({m.colour for m in methods()}) == len(methods()) == 4
    assert palette.method_color("something-new") == palette.UNKNOWN_METHOD_COLOR
    nine = len(palette.RECORDING_COLORS)
    assert palette.recording_colors(nine + 2) == list(palette.RECORDING_COLORS) + list(palette.RECORDING_COLORS[:2])


def test_conversions():
    assert palette.rgb255("#D55E00") == (213, 94, 0)
    assert palette.rgb("#FF0080") == (1.0, 0.0, 128 / 255)
    with pytest.raises(ValueError):
        palette.rgb255("red")
    colors = palette.deviation_colors([0.0, 5.0, 10.0, np.nan], (0.0, 10.0))
    assert np.allclose(colors[3], palette.rgb(palette.NO_VALUE_COLOR))
    assert np.allclose(colors[0], palette.colormap_rgb(palette.DEVIATION_COLORMAP, [0.0])[0])
    assert np.allclose(colors[2], palette.colormap_rgb(palette.DEVIATION_COLORMAP, [1.0])[0])


def test_the_views_write_no_colour_of_their_own():
    """Every hex colour and every matplotlib colormap a view or the renderer names is the palette's."""
    package = Path(palette.__file__).resolve().parents[1]
    files = [*package.glob("gui/*.py"), *package.glob("render/*.py"), *package.glob("review/*.py")]
    named = re.compile(r"#[0-9A-Fa-f]{6}\b|\bcmap=\"|colormaps\[\"")
    allowed = {"render/palette.py", "gui/parameters_pane.py"}  # the latter is reworked with the parameter schema
    offenders = []
    for path in files:
        rel = path.relative_to(package).as_posix()
        if rel in allowed:
            continue
        code = "\n".join(line.split("  #")[0] for line in path.read_text().splitlines())  # comments may name colours
        offenders += [f"{rel}: {m.group()}" for m in named.finditer(code)]
    assert offenders == []


def test_the_palette_loads_no_qt_or_vtk():
    code = (
        "import sys, mocap_studio.render.palette; print([m for m in ('PySide6', 'vtk', 'pyvista') if m in sys.modules])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_ten_recordings_get_ten_colours_and_thirty_get_thirty_distinct_looks():
    assert len(set(palette.recording_colors(10))) == 10  # a session's ten repetitions
    looks = {(palette.recording_color(k), palette.recording_line_style(k)) for k in range(30)}
    assert len(looks) == 30
    assert palette.recording_line_style(0) == "solid" and palette.recording_line_style(10) == "dash"

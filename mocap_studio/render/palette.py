"""Every colour the views draw with, in one place and free of Qt and VTK.

Recordings X1..XK take Paul Tol's *muted* qualitative scheme and black: ten colours that stay
apart under the common colour-vision deficiencies (a group of ten repetitions, the usual session,
gets ten different ones); beyond ten the colours come round again with a dashed, then a dotted
line (``recording_line_style``), and the names on the curves tell them apart. Each
averaging method carries its own colour (``core/methods``: from the Okabe–Ito set, LA warm and NA
cool), the same in the channel plots, the 3D view, the compare view and the legends. Continuous values use perceptually
uniform colormaps (matplotlib names), data states a few fixed status colours.

Colours are ``#rrggbb`` strings; ``rgb`` and ``rgb255`` give the tuples VTK and Qt take.
"""

from __future__ import annotations

from ..core.methods import get_method, is_method

# Paul Tol, "muted" (https://personal.sron.nl/~pault/#sec:qualitative), in his order
RECORDING_COLORS = (
    "#CC6677",
    "#332288",
    "#DDCC77",
    "#117733",
    "#88CCEE",
    "#882255",
    "#44AA99",
    "#999933",
    "#AA4499",
    "#000000",
)
RECORDING_LINE_STYLES = ("solid", "dash", "dot")  # the 1st, 2nd and 3rd round of the colours
UNKNOWN_METHOD_COLOR = "#F0E442"  # Okabe–Ito yellow: a method this palette does not know yet
SOURCE_3D_COLOR = "#B8C2CC"  # the 3D view's source skeletons: thin and half transparent behind the templates
STUDENT_COLOR = "#C8CDD4"  # the compare view's recording, whose joints carry the deviation colours
RANKED_JOINT_COLORS = ("#56B4E9", "#009E73", "#E69F00")  # compare view: the three joints that deviate most
MEAN_CURVE_COLOR = "#FFFFFF"  # compare view: the mean deviation of the joint angles
HIGHLIGHT_COLOR = "#E74C3C"  # a selected joint's curve, the largest deviations

DEVIATION_COLORMAP = "plasma"  # joint deviation in degrees (3D view, compare view)
METRIC_COLORMAP = "viridis"  # RMSD / DTWn heatmaps
CONFUSION_COLORMAP = "Blues"  # the recognition confusion matrix
NO_VALUE_COLOR = "#8C8C8C"  # End Sites and joints without a measured value

FLAGGED_COLOR = "#BE1428"  # a flagged channel, a failed group, "needs work"
STATE_COLORS = {
    "not averaged": "#6E6E6E",
    "running": "#1E64C8",
    "averaged": "#14823C",
    "flagged": "#C85A00",
    "stale": "#967800",
    "error": FLAGGED_COLOR,
}
REVIEW_STATUS_COLORS = {"approved": "#14823C", "needs work": FLAGGED_COLOR, "to review": "#6E6E6E"}
LOG_COLORS = {"info": "#202020", "warning": "#9A6B00", "error": "#C0141E", "debug": "#707070"}
# the session strip above the review (read-only beside another window, a broken file): background, text
BANNER_COLORS = {
    "read-only": ("#FDE9B0", "#3A2C00"),
    "warning": ("#FDF0C8", "#3A2C00"),
    "error": ("#F8D0D0", "#4A0000"),
}

# the printable review report
REPORT_LINES = "#B4B4B4"  # table rules
REPORT_SHADE = "#EEEEEE"  # table headings
REPORT_NOTE_BACKGROUND = "#F6F6F0"

# the windows' furniture
CURSOR_COLOR = "#282828"  # the channel plots' time cursor
CURSOR_HOVER_COLOR = "#FF8C00"
DARK_TEXT = "#1B1F24"  # on light cells of a heatmap
BEST_CELL_BACKGROUND = "#CFE8D4"  # the lowest error of a row of the 3D metrics table
HINT_TEXT = "#6C757D"
TIMESTAMP_TEXT = "#808080"
MESSAGE_BACKGROUND = "#2B3036"  # where a 3D view cannot start
OUTLINE_COLOR = "#101214"  # around the compare view's joint dots

# the 3D scenes' room: a dark gradient, a floor with a grid, light text
BACKGROUND_BOTTOM = "#1C2026"
BACKGROUND_TOP = "#3B434D"
BACKGROUND_FLAT = "#2A3038"  # one colour instead of the gradient where a full-window gradient costs a software renderer a third of a frame
FLOOR_COLOR = "#262B31"
GRID_COLOR = "#5B6570"
TEXT_COLOR = "#E6E9ED"
TEXT_BACKGROUND = "#14171C"
DEVIATION_BONE_COLOR = "#D1D6DB"  # template bones while the joints show deviation colours


def rgb(color: str) -> tuple[float, float, float]:
    """``"#rrggbb"`` as three floats in [0, 1] (VTK)."""
    r, g, b = rgb255(color)
    return r / 255, g / 255, b / 255


def rgb255(color: str) -> tuple[int, int, int]:
    """``"#rrggbb"`` as three integers in [0, 255] (Qt, pyqtgraph)."""
    text = color.lstrip("#")
    if len(text) != 6:
        raise ValueError(f"a colour is #rrggbb, got {color!r}")
    return int(text[0:2], 16), int(text[2:4], 16), int(text[4:6], 16)


def text_on_dark(color: str, luminance: float = 0.3) -> tuple[float, float, float]:
    """``color`` as VTK text on the 3D views' dark room: mixed with white until its relative
    luminance (WCAG's) reaches ``luminance``, so NA-rot's deep blue label still reads."""
    base = rgb(color)

    def lum(c):
        linear = [v / 12.92 if v <= 0.03928 else ((v + 0.055) / 1.055) ** 2.4 for v in c]
        return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]

    for step in range(11):
        mixed = tuple(v + (1.0 - v) * step / 10 for v in base)
        if lum(mixed) >= luminance:
            return mixed
    return (1.0, 1.0, 1.0)


def recording_color(index: int) -> str:
    """The colour of recording X(index + 1), the same in every view."""
    return RECORDING_COLORS[index % len(RECORDING_COLORS)]


def recording_colors(count: int) -> list[str]:
    return [recording_color(k) for k in range(count)]


def recording_line_style(index: int) -> str:
    """Solid for X1..X10, dashed for X11..X20, dotted for X21..X30, then solid again."""
    return RECORDING_LINE_STYLES[(index // len(RECORDING_COLORS)) % len(RECORDING_LINE_STYLES)]


def method_color(method: str) -> str:
    """The method's own colour (``AveragingMethod.colour``)."""
    return get_method(method).colour if is_method(method) else UNKNOWN_METHOD_COLOR


def colormap_rgb(name: str, fractions) -> list[tuple[float, float, float]]:
    """Colours of a matplotlib colormap at ``fractions`` in [0, 1] (only the colormap is loaded,
    not pyplot or a backend)."""
    from matplotlib import colormaps

    cmap = colormaps[name]
    return [tuple(float(c) for c in cmap(float(f))[:3]) for f in fractions]


def deviation_colors(values, limits: tuple[float, float], colormap: str = DEVIATION_COLORMAP):
    """(P, 3) RGB in [0, 1] for deviation values on ``limits``; NaN (End Sites) gets NO_VALUE_COLOR."""
    import numpy as np
    from matplotlib import colormaps

    values = np.asarray(values, dtype=np.float64)
    low, high = limits
    scaled = np.clip((values - low) / max(high - low, 1e-12), 0.0, 1.0)
    colors = colormaps[colormap](np.nan_to_num(scaled))[:, :3]
    colors[~np.isfinite(values)] = rgb(NO_VALUE_COLOR)
    return colors

"""What the channel plots draw, computed without Qt: colours, time axis, stages, templates, band.

The widgets only copy these arrays into existing curve items, so everything a plot shows can be
checked in a unit test against the GroupResult it came from.
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass, field

import numpy as np

from ..core.results import GroupResult
from .scene import TEMPLATE_COLORS as SCENE_TEMPLATE_COLORS

STAGES = ("raw", "corrected", "rescaled")
STAGE_TITLES = {
    "raw": "Raw (resampled, wrapped)",
    "corrected": "After angle correction (Alg. 2)",
    "rescaled": "After rescaling (Alg. 3) + templates",
}
# the same colours as the 3D view, so LA and NA read the same everywhere (scene's are 0–1 floats)
TEMPLATE_COLORS = {m: tuple(int(round(255 * c)) for c in rgb) for m, rgb in SCENE_TEMPLATE_COLORS.items()}
BAND_SD = 2.0  # the LA band is ±2 smoothed standard deviations (≈ 95 %)


def recording_label(index: int) -> str:
    return f"X{index + 1}"


def recording_colors(count: int) -> list[tuple[int, int, int]]:
    """Distinct, equally bright hues for X1..XK (none close to the templates' red and black)."""
    colors = []
    for k in range(count):
        hue = (0.08 + 0.84 * k / max(count, 1)) % 1.0  # leave out the reds around hue 0
        lightness = 0.45 if k % 2 == 0 else 0.58
        r, g, b = colorsys.hls_to_rgb(hue, lightness, 0.75)
        colors.append((int(r * 255), int(g * 255), int(b * 255)))
    return colors


@dataclass
class ChannelPlotData:
    channel: str
    time: np.ndarray  # (L,) seconds on the group's shared axis
    stages: dict[str, np.ndarray]  # stage -> (K, L)
    templates: dict[str, np.ndarray]  # method -> (L,) as displayed (with LCAC edits)
    before_edit: dict[str, np.ndarray] = field(default_factory=dict)  # method -> (L,) template before LCAC
    band: tuple[np.ndarray, np.ndarray] | None = None  # LA ± BAND_SD sd
    labels: list[str] = field(default_factory=list)
    flagged: bool = False
    reasons: list[str] = field(default_factory=list)


def channel_plot_data(result: GroupResult, channel: str) -> ChannelPlotData:
    stages = result.stages[channel]
    time = np.arange(result.frames) * result.frame_time
    templates = {m: np.asarray(result.curves[m][channel]) for m in result.methods}
    edited = {t for e in result.edits if channel in e.channels for t in e.targets}
    unedited = getattr(result, "unedited_curves", None) or {}
    before = {m: np.asarray(unedited[m][channel]) for m in edited if m in unedited}
    band = None
    if "la" in templates and channel in result.la_variance:
        sd = np.sqrt(np.maximum(np.asarray(result.la_variance[channel]), 0.0))
        # after an LCAC edit of LA the band belongs to the curve it replaced; it stays around that one
        centre = before.get("la", templates["la"])
        band = (centre - BAND_SD * sd, centre + BAND_SD * sd)
    return ChannelPlotData(
        channel=channel,
        time=time,
        stages={"raw": stages.raw, "corrected": stages.corrected, "rescaled": stages.rescaled},
        templates=templates,
        before_edit=before,
        band=band,
        labels=[recording_label(k) for k in range(stages.raw.shape[0])],
        flagged=channel in result.flagged_channels(),
        reasons=[f.reason for f in result.flags_of(channel)],
    )


def frame_at_time(seconds: float, frame_time: float, frames: int) -> int:
    """The frame a time cursor at ``seconds`` points to, clamped into the axis."""
    if frames <= 0:
        return 0
    return int(min(frames - 1, max(0, round(seconds / frame_time))))

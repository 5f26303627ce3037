"""What the channel plots draw, computed without Qt: time axis, stages, templates, band, flags.

The widgets only copy these arrays into existing curve items, so everything a plot shows can be
checked in a unit test against the GroupResult it came from.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.flagging import recording_label
from ..core.methods import methods
from ..core.results import GroupResult

STAGES = ("raw", "corrected", "rescaled")
STAGE_TITLES = {
    "raw": "Raw (resampled, wrapped)",
    "corrected": "After angle correction (Alg. 2)",
    "rescaled": "After rescaling (Alg. 3) + templates",
}
BAND_SD = 2.0  # the LA band is ±2 smoothed standard deviations (≈ 95 %)


@dataclass
class ChannelPlotData:
    channel: str
    time: np.ndarray  # (L,) seconds on the group's shared axis
    stages: dict[str, np.ndarray]  # stage -> (K, L)
    templates: dict[str, np.ndarray]  # method -> (L,) as displayed (with LCAC edits)
    before_edit: dict[str, np.ndarray] = field(default_factory=dict)  # method -> (L,) template before LCAC
    band: tuple[np.ndarray, np.ndarray] | None = None  # LA ± BAND_SD sd
    flagged: bool = False
    reasons: list[str] = field(default_factory=list)


def channel_plot_data(result: GroupResult, channel: str) -> ChannelPlotData:
    stages = result.stages[channel]
    time = np.arange(result.frames) * result.frame_time
    templates = {m: np.asarray(result.curves[m][channel]) for m in result.methods}
    templates.update(rotation_template_curves(result, channel, templates))
    edited = {t for e in result.edits if channel in e.channels for t in e.targets}
    unedited = result.unedited_curves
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
        flagged=channel in result.flagged_channels(),
        reasons=[f.reason for f in result.flags_of(channel)],
    )


def rotation_template_curves(result: GroupResult, channel: str, shown: dict) -> dict[str, np.ndarray]:
    """The Euler channel of every rotation-space template the result computed but was not asked
    for (docs/method.md §12, for the 3D flag rule), a whole number of turns from the paper template it
    stands beside (the same angle, drawn where the eye compares it)."""
    out = {}
    for paper, method in ((m.key, m.twin) for m in methods() if m.paper):
        if method in shown or method not in (getattr(result, "rotation_motion", None) or {}):
            continue
        curve = np.asarray(result.template_curve(method, channel), dtype=np.float64)
        reference = shown.get(paper, np.asarray(result.stages[channel].rescaled).mean(axis=0))
        out[method] = curve - 360.0 * np.round(np.mean(curve - reference) / 360.0)
    return out


def frame_at_time(seconds: float, frame_time: float, frames: int) -> int:
    """The frame a time cursor at ``seconds`` points to, clamped into the axis."""
    if frames <= 0:
        return 0
    return int(min(frames - 1, max(0, round(seconds / frame_time))))


def channel_of_joint(result: GroupResult, joint: str) -> str | None:
    """The first averaged channel of ``joint`` (a 3D figure's joint opens on it), or None."""
    return next((c for c in result.channels if c.rsplit(".", 1)[0] == joint), None)


def channel_to_show(result: GroupResult, wanted: str | None) -> str:
    """The channel a group's plots open on: the one chosen before if the group has it, else its
    first flagged channel, else its first channel."""
    if wanted in result.channels:
        return wanted
    flagged = result.flagged_channels()
    return flagged[0] if flagged else result.channels[0]


def recording_titles(result: GroupResult) -> list[str]:
    """ "X3 kick_03" per recording: the number the reasons and the 3D labels use, and the file."""
    return [f"{recording_label(k)} {Path(name).stem}" for k, name in enumerate(result.recording_names)]


def nearest_curve(values: np.ndarray, value: float, tolerance: float) -> int | None:
    """The row of ``values`` (one value per curve at the pointer's time) nearest ``value``, if within ``tolerance``."""
    if len(values) == 0:
        return None
    distance = np.abs(np.asarray(values, dtype=np.float64) - value)
    best = int(np.argmin(distance))
    return best if distance[best] <= tolerance else None


def spread_labels(positions, gap: float) -> np.ndarray:
    """Label heights near ``positions`` that stay at least ``gap`` apart (in the input's order):
    sorted, pushed up where they crowd, then the block shifted back to keep the mean in place."""
    positions = np.asarray(positions, dtype=np.float64)
    order = np.argsort(positions, kind="stable")
    placed = positions[order].copy()
    for i in range(1, len(placed)):
        placed[i] = max(placed[i], placed[i - 1] + gap)
    placed -= placed.mean() - positions.mean() if len(placed) else 0.0
    spread = np.empty_like(placed)
    spread[order] = placed
    return spread

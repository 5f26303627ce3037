"""LCAC as an edit: replace a template channel by its last-chance correction (docs/method.md §6).

The algorithm itself is ``core/lcac.py`` (arrays in, a curve out); this module chooses its
inputs from a result (the companion, the reference, the LA variance option) and puts its curve in
the templates, shown in the period of the rescaled recordings.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..angles import correct
from ..channels import joint_of, sibling_rotation_channels
from ..errors import GroupError
from ..lcac import companion_by_sine_variance, last_chance_correction
from ..methods import paper_methods, short_label
from ..metrics import channel_metrics
from ..parameters import parameter_field
from ..results import GroupResult
from .base import Edit, edit_kind


@edit_kind
@dataclass(frozen=True)
class LcacEdit(Edit):
    kind = "lcac"
    channel: str
    companion: str
    targets: tuple[str, ...] = field()  # the methods whose template channel it replaces (field():
    # no default, although Edit.targets has one)
    median_window: int

    def __post_init__(self):
        object.__setattr__(self, "targets", tuple(self.targets))
        object.__setattr__(self, "median_window", _odd_window(self.median_window))
        if not self.targets or any(t not in paper_methods() for t in self.targets):
            raise ValueError(f"LCAC targets must be among {', '.join(paper_methods())}, got {list(self.targets)}")

    @classmethod
    def on(
        cls,
        result: GroupResult,
        channel: str,
        *,
        companion: str | None = None,
        targets: tuple[str, ...] | None = None,
        median_window: int | None = None,
    ) -> LcacEdit:
        """The edit of a channel with docs/method.md §6's defaults filled in: the companion whose sine varies
        most, every paper template computed (LA, NA), the parameters' median window."""
        targets = tuple(t for t in (targets or result.methods) if t in result.methods and t in paper_methods())
        if not targets:
            raise GroupError("LCAC needs a target template (LA or NA) that was computed", result.group_path)
        return cls(
            channel=channel,
            companion=companion or default_companion(result, channel),
            targets=targets,
            median_window=median_window or result.parameters.median_window,
        )

    @property
    def channels(self) -> tuple[str, ...]:
        return (self.channel,)

    def problem(self, result: GroupResult) -> str | None:
        if not any(t in result.curves for t in self.targets):
            return f"none of the templates {'+'.join(map(short_label, self.targets))} was computed"
        if self.companion == self.channel or self.companion not in companion_candidates(result, self.channel):
            return f"the companion {self.companion} is not another rotation channel of {joint_of(self.channel)}"
        return None

    def apply(self, result: GroupResult) -> None:
        curve, metrics = result.memo(
            ("lcac", self.channel, self.companion, self.median_window), lambda: self._compute(result)
        )
        for method in self.targets:
            if method in result.curves:
                result.curves[method][self.channel] = curve
                result.metrics[method][self.channel] = metrics

    def _compute(self, result: GroupResult):
        corrected = last_chance_correction(
            result.stages[self.channel].raw,
            raw_channel(result, self.companion),
            reference=result.parameters.reference,
            median_window=self.median_window,
            shared_variance=result.parameters.shared_variance,
        )
        curve = _display_curve(corrected, result, self.channel)
        return curve, channel_metrics(curve, result.stages[self.channel].rescaled)

    def describe(self) -> str:
        return f"LCAC on {self.channel} (companion {self.companion}, {'+'.join(map(short_label, self.targets))})"


def _odd_window(value) -> int:
    """The median window as the parameter bounds it (a hand-edited 10⁹ + 1 would average for
    minutes, then run out of memory): an odd whole number from 1 to the parameter's maximum."""
    highest = int(parameter_field("median_window").option.maximum)
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not number or not 1 <= value <= highest or value != int(value) or int(value) % 2 == 0:
        shown = f"{value:g}" if number else repr(value)[:40]
        raise ValueError(f"median window must be an odd number from 1 to {highest}, got {shown}")
    return int(value)


def companion_candidates(result: GroupResult, channel: str) -> list[str]:
    return sibling_rotation_channels(result.skeleton_template.skeleton, channel)


def raw_channel(result: GroupResult, channel: str) -> np.ndarray:
    """(K, L) resampled, unprocessed values of any channel."""
    column = result.skeleton_template.skeleton.channel_index(channel)
    return np.stack([s.motion[:, column] for s in result.sources])


def default_companion(result: GroupResult, channel: str) -> str:
    candidates = companion_candidates(result, channel)
    if not candidates:
        raise GroupError(
            f"{channel}: its joint has no other rotation channel to serve as LCAC companion", result.group_path
        )
    return companion_by_sine_variance({c: raw_channel(result, c) for c in candidates})


def _display_curve(curve: np.ndarray, result: GroupResult, channel: str) -> np.ndarray:
    """Unwrap by Alg. 2, then put it in the period of the rescaled recordings for plotting."""
    unwrapped = correct(curve, result.parameters.correction_tolerance)
    level = np.median(result.stages[channel].rescaled)
    return unwrapped + 360.0 * np.round((level - np.median(unwrapped)) / 360.0)

"""The cutter's settings, each with its unit and why it has its default (docs/method.md, Cutting takes into repetitions)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

__all__ = ["CutParameters"]


@dataclass(frozen=True)
class CutParameters:
    search_rate: float = 25.0  # Hz: the rate the repetitions are searched at (boundaries settle at the take's own)
    shortest_take: float = 2.0  # s: a shorter take is refused
    shortest_repetition: float = 0.3  # s: no period below this is looked for
    longest_repetition: float = 10.0  # s: nor above this, without a template
    speed_smoothing: float = 0.04  # s: standard deviation of the Gaussian over the whole-body speed
    settle_radius: float = 0.15  # s: a boundary settles at the slowest frame this close to the search's
    rest_flatness: float = 0.1  # settling in a rest: frames this close to the slowest (× the window's range) are the rest, cut in its middle
    still_level: float = 0.02  # a take moving less than this fraction of the body's size is still
    structure_level: float = 0.6  # the self-similarity dip a repeated movement must reach (1 = unrelated frames)
    rest_level: float = 0.3  # a dip of the cycle's speed below this fraction of its range is a rest
    filler_level: float = (
        0.5  # a frame further than this (× unrelated frames' distance²) from the template is no repetition's
    )
    template_level: float = 0.55  # an occurrence of a given template: RMS distance ÷ the template's extent, at most
    passes: int = 3  # refinements of the template found in the take

    def to_json(self) -> dict:
        return asdict(self)

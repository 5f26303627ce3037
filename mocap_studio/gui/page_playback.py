"""Space and the arrows act on the page on top: the review's 3D playback, or the compare view's
(its own tab, or the one under the recognition results); on the metrics page nothing moves."""

from __future__ import annotations

from ..review.view_state import Page


def visible_playback(window):
    """The ``Playback`` of the page the user sees, or None."""
    if window.view.page is Page.REVIEW:
        return window.view.playback
    compare_of_page = {
        Page.COMPARE: window.compare_view,
        Page.RECOGNITION: getattr(window.recognition_view, "compare_view", None),
    }
    view = compare_of_page.get(window.view.page)
    return view.playback if view is not None else None


def toggle_play(window) -> None:
    playback = visible_playback(window)
    viewer = window.viewer
    if playback is window.view.playback and not (
        viewer is not None and viewer.available() and viewer.result is not None
    ):
        return  # nothing plays on the review page without a 3D scene
    if playback is not None:
        playback.toggle()


def step(window, frames: int) -> None:
    playback = visible_playback(window)
    if playback is not None:
        playback.step(frames)

"""The reviewer's commands beyond the panes' own buttons: the recording in focus (from a curve,
the legend, a flag reason or the recording bar), leaving a recording out of the average with a
reason, the triage keys (next and previous flagged channel, a flag resolved, the review status)
and what the plots say when there is nothing to draw.

Like the panes, this holds no state: it sends commands to the workspace and its view model and
lets their events bring the window up to date.
"""

from __future__ import annotations

from PySide6.QtWidgets import QInputDialog, QLineEdit

from ..core.edits import ExcludeRecordingEdit, ResolveFlagEdit, resolution_of
from ..core.errors import MocapInputError
from ..review.log import LogLevel
from ..review.session import ReviewStatus
from ..review.workspace import GroupState
from .observe import observe
from .recording_bar import NO_FOCUS


def ask_text(parent, title: str, label: str) -> str | None:
    """One line from the user, None when cancelled (tests replace this)."""
    text, accepted = QInputDialog.getText(parent, title, label, QLineEdit.Normal, "")
    return text if accepted else None


class ReviewCommands:
    def __init__(self, window):
        self.window = window
        w, view, g = window, window.view, window.guarded
        w.plots.recordingClicked.connect(lambda k: g(lambda: self.toggle_focus(k)))
        w.plots.focusChosen.connect(lambda k: g(lambda: view.focus_recording(None if k == NO_FOCUS else k)))
        w.plots.soloToggled.connect(lambda solo: g(lambda: view.set_solo(solo)))
        w.plots.excludeRequested.connect(lambda k: g(lambda: self.exclude_recording(k)))
        w.flags_pane.recordingFocused.connect(lambda k: g(lambda: view.focus_recording(k)))
        w.flags_pane.resolveRequested.connect(lambda channels, resolved: g(lambda: self.resolve(channels, resolved)))
        observe(w, view.events.focus, lambda _focus: w.plots.set_focus(view.focus, view.solo))
        observe(w, view.events.solo, lambda _solo: w.plots.set_focus(view.focus, view.solo))
        w.warm_up.changed.connect(self._preparing_changed)
        w.warm_up.progressed.connect(w.welcome.set_progress)

    def clear_review(self, dataset) -> None:
        """Another dataset: its message in place of the plots, an empty 3D view; an empty folder says so."""
        window = self.window
        window.plots.show_message(nothing_to_draw(window.workspace, None))
        if window.viewer is not None:
            window.guarded(lambda: window.viewer.show_result(None))
        if not dataset.groups:
            window.show_message(nothing_to_draw(window.workspace, None).replace("\n", " "), LogLevel.INFO)

    def _preparing_changed(self, preparing: bool) -> None:
        window = self.window
        window.welcome.set_preparing(preparing)
        if window.workspace.result() is None and window.workspace.dataset is not None:
            window.plots.show_message(nothing_to_draw(window.workspace, window.view.group, preparing))

    # ----------------------------------------------------------------- recordings
    def toggle_focus(self, index: int) -> None:
        """A click on a recording focuses it; a click on the recording in focus lets it go."""
        view = self.window.view
        view.focus_recording(None if view.focus == index else index)

    def toggle_solo(self) -> None:
        view = self.window.view
        if view.focus is None:
            raise MocapInputError("click a recording's curve (or choose one above the plots) to play it solo")
        view.set_solo(not view.solo)

    def exclude_recording(self, index: int) -> None:
        """Leave recording X(index + 1) out of the group's average, asking why; the group is averaged again."""
        workspace = self.window.workspace
        result = workspace.result()
        if result is None or not 0 <= index < len(result.recording_names):
            raise MocapInputError("average the group before leaving a recording out")
        if len(result.recording_names) <= 2:
            raise MocapInputError("a group needs two recordings to average: none can be left out")
        name = result.recording_names[index]
        reason = ask_text(self.window, "Leave a recording out", f"Why leave {name} (X{index + 1}) out of the average?")
        if reason is None:
            return
        self.window.view.focus_recording(None)  # its index means another recording from now on
        workspace.add_edits([ExcludeRecordingEdit(name, reason)])
        if workspace.result() is None:
            self.window.controller.request([workspace.current_group])

    # ----------------------------------------------------------------- triage
    def resolve(self, channels: list[str], resolved: bool) -> None:
        self.window.workspace.add_edits([ResolveFlagEdit(c, resolved) for c in channels])

    def toggle_resolved(self) -> None:
        """R: the flag of the channel on screen resolved, or open again."""
        workspace, channel = self.window.workspace, self.window.view.channel
        if channel not in workspace.flagged_channels():
            raise MocapInputError(f"{channel or 'no channel'} is not flagged in this group")
        self.resolve([channel], resolution_of(workspace.edits(), channel) is None)

    def next_flagged(self, step: int = 1) -> None:
        """N / Shift+N: the next (previous) flagged channel of the group; past its last, the first
        of the next group that has flags (every averaged group's flags are known, from the cache too)."""
        workspace, view = self.window.workspace, self.window.view
        stops = [(g, c) for g in workspace.group_paths() for c in workspace.flagged_channels(g)]
        if not stops:
            raise MocapInputError("no flagged channel in the averaged groups")
        here = (view.group, view.channel)
        if here in stops:
            target = stops[(stops.index(here) + step) % len(stops)]
        else:  # from a channel that is not flagged: the nearest one in that direction
            order = {g: i for i, g in enumerate(workspace.group_paths())}
            channels = workspace.result().channels if workspace.result() else []
            position = (order.get(view.group, 0), channels.index(view.channel) if view.channel in channels else -1)
            keyed = [(order[g], workspace.result(g).channels.index(c)) for g, c in stops]
            after = [i for i, k in enumerate(keyed) if (k > position if step > 0 else k < position)]
            target = stops[(after[0] if step > 0 else after[-1]) if after else (0 if step > 0 else -1)]
        view.select_group(target[0])
        view.select_channel(target[1])

    def set_status(self, status: ReviewStatus) -> None:
        workspace = self.window.workspace
        if workspace.current_group is None:
            raise MocapInputError("select a technique group first")
        workspace.set_status(status)
        self.window.statusBar().showMessage(f"{workspace.current_group}: {status}", 4000)


STATUS_KEYS = {ReviewStatus.TO_REVIEW: "T", ReviewStatus.APPROVED: "A", ReviewStatus.NEEDS_WORK: "W"}


def nothing_to_draw(workspace, group: str | None, preparing: bool = False) -> str:
    """What the plots say in place of curves for a group without a result."""
    if workspace.dataset is None:
        return "Open a dataset folder to begin."
    if not workspace.dataset.groups:
        return (
            f"{workspace.dataset.root} holds no BVH recordings.\n"
            "Every folder holding .bvh files is a technique group: open the folder above them."
        )
    if group is None:
        return "Choose a technique group in the tree."
    readable = len(workspace.group(group).recordings)
    state = workspace.group_state(group)
    if readable < 2:
        return (
            f"{group} has {readable} readable recording{'s' if readable != 1 else ''}: "
            "averaging needs at least two repetitions of the technique."
        )
    if state is GroupState.RUNNING:
        return f"Averaging {group}…" + ("\nPreparing the averaging engine (first run only)." if preparing else "")
    if state is GroupState.ERROR:
        return f"{group} could not be averaged:\n{workspace.group_error(group)}"
    return f"{group} is not averaged yet: Averaging ▸ Average this group (Ctrl+R)."

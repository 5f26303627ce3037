"""The review model behind the main window, free of Qt so it is tested without a screen.

It owns the open dataset and its tree (``tree.py``), the averaging parameters, the results
(cached per group, parameter set and the edits that change what is averaged), the edits of every
group with undo and redo (``core/edits``), the review status and note of every group, and the
session file that keeps all of that (``session.py``). The GUI calls its commands and listens to
its ``events`` (:class:`WorkspaceEvents`, typed psygnal signals); it holds no algorithm: the engine
averages (``averaging_jobs.py`` runs it off the GUI thread), the edits apply themselves.
Dataset-wide metrics and exports are in ``dataset_metrics.py`` and ``export.py``. What the
window shows (current group and channel, frame, camera, ...) is its ``view``
(``view_state.py``), kept in the session's ``ui`` part.
"""

from __future__ import annotations

from enum import Enum
from pathlib import Path

import numpy as np
from psygnal import Signal, SignalGroup

from ..core.dataset import Dataset, TechniqueGroup, scan_dataset
from ..core.edits import (
    Edit,
    EditHistory,
    FlagEdit,
    LcacEdit,
    apply_edit,
    apply_edits,
    companion_candidates,
    default_companion,
    flag_choice_in,
)
from ..core.errors import MocapInputError, printable
from ..core.group_input import GroupInput
from ..core.methods import paper_methods
from ..core.parameters import AveragingParameters
from ..core.results import FlagChoice, GroupResult
from ..recognition.compare_scene import CompareScene
from ..recognition.comparison_template import ComparisonPair
from . import dataset_metrics, export
from .averaging_jobs import AveragingJob, describe_exception, result_key, run_job
from .compare_model import CompareModel
from .evented import choose
from .log import LogLevel
from .playback import Playback
from .recognition_model import RecognitionModel
from .result_cache import ResultCache, session_cache_folder
from .session import DEFAULT_STATUS, ReviewStatus, Session
from .tree import TreeNode, build_tree
from .view_state import Page, ReviewView
from .workspace_session import WorkspaceSession

__all__ = ["AveragingJob", "GroupState", "TreeNode", "Workspace", "WorkspaceEvents", "describe_exception"]


class WorkspaceEvents(SignalGroup):
    """What a workspace announces besides its view's fields."""

    dataset_opened = Signal(Dataset)
    group_changed = Signal(str)  # the group whose state, result, flags or edits changed
    parameters_changed = Signal(AveragingParameters)
    review_changed = Signal(str)  # the group whose review status or note changed
    progress = Signal(str, int, int, str)  # group, done, total, message
    log = Signal(LogLevel, str)  # level, message
    session_saved = Signal(Path)
    session_notice = Signal(LogLevel, str)  # what the window should show, not only log
    read_only_changed = Signal(object)  # why the window may not edit (str), None once it may


class GroupState(str, Enum):
    NOT_AVERAGED = "not averaged"
    RUNNING = "running"
    AVERAGED = "averaged"
    FLAGGED = "flagged"
    STALE = "stale"  # averaged with other parameters (or edits of its input); re-run on request
    ERROR = "error"


class Workspace(WorkspaceSession):
    def __init__(self):
        self.events = WorkspaceEvents()
        self.dataset: Dataset | None = None
        self.tree: TreeNode | None = None
        self.session: Session | None = None
        self.session_notices = []  # what the window should show about the session (workspace_session)
        self.autosave = True
        self._results: dict[tuple[str, tuple], GroupResult] = {}
        self._running: set[str] = set()
        self._errors: dict[str, str] = {}
        self._cache: ResultCache | None = None  # results on disk beside the session
        self.view = ReviewView()
        self.compare = CompareModel()
        self.recognition = RecognitionModel()
        self.recognition.show_pairs_with(self._show_pair)

    @property
    def current_group(self) -> str | None:
        return self.view.group

    @property
    def current_channel(self) -> str | None:
        return self.view.channel

    # ----------------------------------------------------------------- plumbing
    def log(self, message: str, level: LogLevel = LogLevel.INFO) -> None:
        self.events.log.emit(LogLevel(level), message)

    def _require_session(self) -> Session:
        if self.session is None:
            raise MocapInputError("no dataset is open")
        return self.session

    # ----------------------------------------------------------------- dataset
    def open_dataset(self, path: str | Path) -> Dataset:
        path = Path(path).expanduser()
        dataset = scan_dataset(path)
        session = self._open_session(dataset)
        self.dataset = dataset
        self.tree = build_tree(dataset)
        self.session = session
        self._results.clear()
        self._running.clear()
        self._errors.clear()
        self.view.close()
        self._cache = ResultCache(lambda: session_cache_folder(session))
        restored = [g.path for g in dataset.groups if self._restore_cached(g.path) is not None]
        broken = sum(len(g.errors) for g in dataset.groups)
        recordings = sum(len(g.recordings) for g in dataset.groups)
        self.log(f"opened {printable(dataset.root)}: {len(dataset.groups)} technique groups, {recordings} recordings")
        for group in dataset.groups:
            for error in group.errors:
                self.log(error.describe(), LogLevel.ERROR)
            for warning in group.warnings:
                self.log(warning, LogLevel.WARNING)
        if broken:
            self.log(f"{broken} file(s) could not be used; they are listed in the tree", LogLevel.WARNING)
        self._report_session()
        if restored:
            self.log(f"{len(restored)} averaged group(s) shown from {self._cache.folder}, without averaging again")
        self.compare.open_dataset(dataset.root)
        self.recognition.open_dataset(dataset.root)
        self.events.dataset_opened.emit(dataset)
        self.view.open(self.group_paths(), session.ui, self._save)
        return dataset

    def _show_pair(self, pair: ComparisonPair, scene: CompareScene) -> None:
        """A recording the Recognition page chose, beside its template on the Compare page."""
        self.compare.show(
            scene, template_name=pair.template_name, recording_name=pair.recording_name, method=pair.method
        )
        self.view.set_page(Page.COMPARE)

    def playback_on_top(self) -> Playback | None:
        """The playback of the page on top (Space and the arrows act on it); None on a page without one."""
        return {Page.REVIEW: self.view.playback, Page.COMPARE: self.compare.playback}.get(self.view.page)

    def group_paths(self) -> list[str]:
        return [g.path for g in self.dataset.groups] if self.dataset else []

    def group(self, group_path: str | None = None) -> TechniqueGroup:
        if self.dataset is None:
            raise MocapInputError("no dataset is open")
        return self.dataset.group(group_path or self.current_group)

    # ----------------------------------------------------------------- parameters
    @property
    def parameters(self) -> AveragingParameters:
        return self.session.parameters if self.session else AveragingParameters()

    def set_parameters(self, parameters: AveragingParameters) -> None:
        session = self._require_session()
        if parameters == session.parameters:
            return
        self._require_writable()
        session.parameters = parameters
        for review in session.groups.values():
            review.history.undone.clear()  # undone edits belong to the results of the old parameters
        # a cached result of the new parameter set gets the edits made since it was computed
        for group_path in self.group_paths():
            result = self.result(group_path) or self._restore_cached(group_path)
            made = [r.edit for r in result.applied if not r.automatic] if result is not None else None
            if made is not None and made != self.history(group_path).edits:
                self._replay(group_path, result)
        self._save()
        self.events.parameters_changed.emit(parameters)
        for group_path in self.group_paths():
            self.events.group_changed.emit(group_path)

    # ----------------------------------------------------------------- results and states
    def result(self, group_path: str | None = None) -> GroupResult | None:
        """The group's result for the current parameters and edits, or None."""
        group_path = group_path or self.current_group
        if group_path is None:
            return None
        return self._results.get((group_path, self._key(group_path)))

    def _key(self, group_path: str) -> tuple:
        return result_key(self.parameters, self.history(group_path).edits)

    def latest_result(self, group_path: str | None = None) -> GroupResult | None:
        """The current result, else one computed with other parameters (shown as stale)."""
        group_path = group_path or self.current_group
        current = self.result(group_path)
        if current is not None:
            return current
        for (path, _), result in reversed(list(self._results.items())):
            if path == group_path:
                return result
        return None

    def group_state(self, group_path: str) -> GroupState:
        if group_path in self._running:
            return GroupState.RUNNING
        if group_path in self._errors:
            return GroupState.ERROR
        result = self.result(group_path)
        if result is not None:
            return GroupState.FLAGGED if result.flagged_channels() else GroupState.AVERAGED
        if self.latest_result(group_path) is not None:
            return GroupState.STALE
        return GroupState.NOT_AVERAGED

    def group_state_label(self, group_path: str) -> str:
        state = self.group_state(group_path)
        if state is GroupState.FLAGGED:
            return f"flagged {len(self.result(group_path).flagged_channels())}"
        if state is GroupState.ERROR:
            return "error"
        return state.value

    def group_error(self, group_path: str) -> str | None:
        return self._errors.get(group_path)

    def groups_to_average(self) -> list[str]:
        """Groups without a result for the current parameters that can be averaged."""
        return (
            [
                g.path
                for g in self.dataset.groups
                if self.result(g.path) is None and g.path not in self._running and len(g.recordings) >= 2
            ]
            if self.dataset
            else []
        )

    # ----------------------------------------------------------------- averaging
    def averaging_job(self, group_path: str) -> AveragingJob:
        session = self._require_session()
        # a group with unreadable files is averaged from its readable recordings (the tree lists the rest)
        group_input = GroupInput.from_group(self.group(group_path))
        return AveragingJob(group_input, session.parameters, tuple(self.history(group_path).edits), self._cache)

    def _restore_cached(self, group_path: str) -> GroupResult | None:
        """The group's result for the current parameters and input edits from the disk cache, with
        the session's edits replayed on it; None when there is none (or it is out of date)."""
        if self._cache is None or len(self.group(group_path).recordings) < 2:
            return None
        job = self.averaging_job(group_path)
        result = self._cache.load(job.input, job.parameters, job.edits)
        if result is not None:
            self._results[(group_path, job.key)] = result
            self._replay(group_path, result)
        return result

    @staticmethod
    def run_job(job: AveragingJob, progress=None, cancel=None) -> GroupResult:
        """Average with the job's edits; safe on a worker thread (touches only the job)."""
        return run_job(job, progress=progress, cancel=cancel)

    def begin_averaging(self, group_path: str) -> None:
        self._running.add(group_path)
        self._errors.pop(group_path, None)
        self.events.group_changed.emit(group_path)

    def report_progress(self, group_path: str, done: int, total: int, message: str = "") -> None:
        self.events.progress.emit(group_path, done, total, message)

    def finish_averaging(self, job: AveragingJob, result: GroupResult) -> GroupResult:
        group_path = job.group_path
        self._running.discard(group_path)
        self.history(group_path).undone.clear()  # undone edits belonged to the previous result
        self._results[(group_path, job.key)] = result
        for warning in result.warnings:
            self.log(f"{group_path}: {warning}", LogLevel.WARNING)
        if job.key == self._key(group_path) and list(job.edits) != self.history(group_path).edits:
            self._replay(group_path, result)  # edits made while the job ran are not in its result yet
        edits = sum(not r.automatic for r in result.applied)
        self.log(
            f"averaged {group_path}: {len(result.recording_names)} recordings, {result.frames} frames, "
            f"{len(result.channels)} channels, {len(result.flagged_channels())} flagged, {edits} edit(s)"
        )
        self.events.group_changed.emit(group_path)
        return result

    def fail_averaging(self, group_path: str, message: str) -> None:
        self._running.discard(group_path)
        self._errors[group_path] = message
        self.log(f"{group_path}: averaging failed: {message}", LogLevel.ERROR)
        self.events.group_changed.emit(group_path)

    def cancel_averaging(self, group_path: str) -> None:
        self._running.discard(group_path)
        self.log(f"{group_path}: averaging cancelled")
        self.events.group_changed.emit(group_path)

    def average_now(self, group_path: str | None = None, progress=None, cancel=None) -> GroupResult:
        """Average on the calling thread (tests, the smoke mode); failures are recorded and re-raised."""
        group_path = group_path or self.current_group
        job = self.averaging_job(group_path)
        self.begin_averaging(group_path)
        try:
            result = self.run_job(job, progress=progress, cancel=cancel)
        except Exception as exc:
            self.fail_averaging(group_path, describe_exception(exc))
            raise
        return self.finish_averaging(job, result)

    # ----------------------------------------------------------------- edits and flags
    def history(self, group_path: str | None = None) -> EditHistory:
        """The group's edits with undo and redo (kept in the session)."""
        review = self.session.groups.get(group_path or self.current_group) if self.session else None
        return review.history if review is not None else EditHistory()

    def edits(self, group_path: str | None = None) -> list[Edit]:
        """The edits in place on the group's current result (the automatic ones first)."""
        result = self.result(group_path)
        return result.edits if result is not None else []

    def add_edits(self, edits: list[Edit], group_path: str | None = None) -> list[Edit]:
        """Make edits on the group, one undoable step each: applied to its current result (an
        error when one cannot be) and kept in the session."""
        group_path = group_path or self.current_group
        history = self._require_writable().review(group_path).history
        try:
            for edit in edits:
                result = self.result(group_path)
                if result is not None and not edit.acts_before_averaging:
                    line = apply_edit(result, edit).describe()
                else:  # it takes effect when the group is averaged (again)
                    line = edit.describe()
                history.push(edit)
                self.log(f"{group_path}: {line}")
        finally:  # the edits made before one failed are kept
            self._edits_changed(group_path)
        return list(edits)

    def undo_edit(self, edit: Edit | None = None, group_path: str | None = None) -> Edit | None:
        """Undo one edit (the last one when None); the group's result is rebuilt without it."""
        group_path = group_path or self.current_group
        self._require_writable()
        result = self._require_result(group_path)
        if edit is None:
            made = [r.edit for r in result.applied if not r.automatic]
            if not made:
                return None
            edit = made[-1]
        if edit not in self.history(group_path).edits:
            raise MocapInputError(f"{edit.describe()} comes from the averaging parameters (LCAC: flagged)")
        self.history(group_path).undo(edit)
        self.log(f"{group_path}: undid {edit.describe()}")
        self._edits_changed(group_path, replay=True)
        return edit

    def redo(self, group_path: str | None = None) -> Edit | None:
        """Make the last undone edit again."""
        group_path = group_path or self.current_group
        self._require_writable()
        self._require_result(group_path)
        edit = self.history(group_path).redo()
        if edit is None:
            return None
        self._edits_changed(group_path, replay=True)
        records = [r for r in self.result(group_path).applied if r.edit == edit] if self.result(group_path) else []
        self.log(f"{group_path}: redid {records[-1].describe() if records else edit.describe()}")
        return edit

    def _edits_changed(self, group_path: str, replay: bool = False) -> None:
        result = self.result(group_path) or self._restore_cached(group_path)  # a recording left out or back in
        if replay and result is not None:
            self._replay(group_path, result)
        self._save()
        self.events.group_changed.emit(group_path)

    def can_undo(self, group_path: str | None = None) -> bool:
        result = self.result(group_path)
        return result is not None and any(not r.automatic for r in result.applied)

    def can_redo(self, group_path: str | None = None) -> bool:
        return bool(self.history(group_path).undone) and self.result(group_path) is not None

    def _replay(self, group_path: str, result: GroupResult) -> None:
        for problem in apply_edits(result, self.history(group_path).edits):
            self.log(f"{group_path}: {problem}", LogLevel.WARNING)

    def _require_result(self, group_path: str | None) -> GroupResult:
        result = self.result(group_path)
        if result is None:
            raise MocapInputError(f"{group_path or self.current_group} is not averaged with the current parameters")
        return result

    def flagged_channels(self, group_path: str | None = None) -> list[str]:
        result = self.result(group_path)
        return result.flagged_channels() if result is not None else []

    def set_manual_flag(self, channel: str, flagged: bool | None, group_path: str | None = None) -> None:
        """True flags by hand, False unflags (hides an automatic flag), None leaves it to the rules."""
        self.set_flag_choice(channel, FlagChoice.from_bool(flagged), group_path)

    def set_flag_choice(self, channel: str, choice: FlagChoice, group_path: str | None = None) -> None:
        """The expert's choice for the channel's flag, one undoable edit when it changes."""
        choice = FlagChoice(choice)
        if flag_choice_in(self.history(group_path).edits, channel) is not choice:
            self.add_edits([FlagEdit(channel, choice)], group_path)

    def default_companion(self, channel: str, group_path: str | None = None) -> str:
        return default_companion(self._require_result(group_path), channel)

    def apply_lcac(
        self,
        channels: list[str] | str,
        *,
        companion: str | None = None,
        targets: tuple[str, ...] | None = None,
        median_window: int | None = None,
        group_path: str | None = None,
    ) -> list[LcacEdit]:
        """LCAC on each channel (a companion that is not the channel's sibling: the default of
        docs/method.md §6); one undoable edit each."""
        result = self._require_result(group_path)
        channels = [channels] if isinstance(channels, str) else list(channels)
        targets = targets or paper_methods()
        if not any(t in result.methods for t in targets):
            raise MocapInputError("choose LA, NA or both as the target of LCAC")
        edits = []
        for channel in channels:
            chosen = companion if companion in companion_candidates(result, channel) else None
            edits.append(LcacEdit.on(result, channel, companion=chosen, targets=targets, median_window=median_window))
        return self.add_edits(edits, group_path)

    # ----------------------------------------------------------------- review status and notes
    def status(self, group_path: str | None = None) -> str:
        session = self._require_session()
        group_path = group_path or self.current_group
        review = session.groups.get(group_path)
        return review.status if review else DEFAULT_STATUS

    def set_status(self, status: str, group_path: str | None = None) -> None:
        status = choose(ReviewStatus, status, "status")
        group_path = group_path or self.current_group
        review = self._require_session().review(group_path)
        if review.status == status:
            return
        self._require_writable()
        review.status = status
        self._save()
        self.log(f"{group_path}: marked {status}")
        self.events.review_changed.emit(group_path)

    def note(self, group_path: str | None = None) -> str:
        review = self._require_session().groups.get(group_path or self.current_group)
        return review.note if review else ""

    def set_note(self, text: str, group_path: str | None = None) -> None:
        group_path = group_path or self.current_group
        review = self._require_session().review(group_path)
        if review.note == text:
            return
        self._require_writable()
        review.note = text
        self._save()
        self.events.review_changed.emit(group_path)

    # ----------------------------------------------------------------- dataset-wide metrics and export
    def _current_results(self) -> dict[str, GroupResult]:
        return {g: r for g in self.group_paths() if (r := self.result(g)) is not None}

    def metric_matrix(self, metric: str, method: str) -> tuple[list[str], list[str], np.ndarray]:
        """Techniques × channels of one metric and method over the averaged groups (tree order)."""
        return dataset_metrics.metric_matrix(self._current_results(), metric, method)

    def table1(self) -> dict[str, dict | None]:
        return dataset_metrics.dataset_table1(self._current_results())

    def joint_matrix(self, template: str, figure: str) -> tuple[list[str], list[str], np.ndarray]:
        """Techniques × joints of one 3D figure ("mpjpe_aligned", "mpjpe_plain", "geodesic_aligned",
        "geodesic_plain") of one template ("la" … "na-rot", "medoid") over the averaged groups."""
        return dataset_metrics.joint_matrix(self._current_results(), template, figure)

    def summary_3d(self) -> dict[str, dict[str, dict | None]]:
        """Per template and 3D figure, Table 1's statistics over the averaged groups × joints."""
        return dataset_metrics.dataset_summary_3d(self._current_results())

    def export_templates(self, folder: str | Path, fmt: str = "bvh", group_path: str | None = None) -> list[Path]:
        """Write the group's templates (with its edits) as template_<method>.<fmt>; atomic."""
        group_path = group_path or self.current_group
        written = export.export_templates(self._require_result(group_path), folder, fmt)
        self.log(f"{group_path}: wrote {', '.join(str(p) for p in written)}")
        return written

    def export_report(self, path: str | Path, group_path: str | None = None) -> Path:
        """The group's report JSON (the same shape as ``mocap-studio average`` writes)."""
        group_path = group_path or self.current_group
        path = export.export_report(
            self._require_result(group_path),
            path,
            root=str(self.dataset.root),
            errors=[e.to_json() for e in self.group(group_path).errors],
            review={"status": self.status(group_path), "note": self.note(group_path)},
        )
        self.log(f"{group_path}: wrote the report {path}")
        return path

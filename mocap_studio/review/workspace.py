"""The review model behind the main window, free of Qt so it is tested without a screen.

It owns the open dataset and its tree, the averaging parameters, the results (cached per group
and parameter set), the flags, the LCAC edits with undo and redo, the review status and note of
every group, and the session file that keeps all of that. The GUI calls its commands and
listens to its events (plain callbacks ``callback(event, **data)``); it holds no algorithm, the
engine (``mocap_studio.core.engine``) does the averaging and the LCAC.

Averaging is split so that it can run on a worker thread: ``averaging_job`` snapshots what the
engine needs, ``run_job`` touches nothing of the workspace, and ``finish_averaging`` installs the
result back on the thread that owns the workspace.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Callable

import numpy as np

from ..core.channels import sibling_rotation_channels
from ..core.dataset import Dataset, TechniqueGroup, scan_dataset
from ..core.errors import MocapInputError
from ..core.results import METHODS, AveragingParameters, GroupResult, LcacEdit
from .session import REVIEW_STATUSES, EditRecipe, Session, open_session

Observer = Callable[..., None]

# events a workspace emits (the keyword data each carries in brackets)
DATASET_OPENED = "dataset_opened"  # (dataset)
GROUP_CHANGED = "group_changed"  # (group) state, result, flags or edits of a group changed
CURRENT_GROUP = "current_group"  # (group)
CURRENT_CHANNEL = "current_channel"  # (channel)
PARAMETERS_CHANGED = "parameters_changed"  # (parameters)
REVIEW_CHANGED = "review_changed"  # (group) status or note
PROGRESS = "progress"  # (group, done, total, message)
LOG = "log"  # (level, message)
SESSION_SAVED = "session_saved"  # (path)


class GroupState(str, Enum):
    NOT_AVERAGED = "not averaged"
    RUNNING = "running"
    AVERAGED = "averaged"
    FLAGGED = "flagged"
    STALE = "stale"  # averaged with other parameters; re-run on request
    ERROR = "error"


@dataclass
class TreeNode:
    """One row of the technique tree."""

    kind: str  # "dataset" | "folder" | "group" | "recording" | "broken"
    name: str
    path: str  # dataset-relative: folder or group path, or file path for recordings
    children: list["TreeNode"] = field(default_factory=list)
    frames: int | None = None  # recordings: frame count
    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    group: str | None = None  # the group path this row belongs to (recordings and groups)

    def walk(self):
        yield self
        for child in self.children:
            yield from child.walk()

    @property
    def recording_count(self) -> int:
        return sum(1 for n in self.walk() if n.kind == "recording")

    @property
    def broken_count(self) -> int:
        return sum(1 for n in self.walk() if n.kind == "broken")

    @property
    def group_count(self) -> int:
        return sum(1 for n in self.walk() if n.kind == "group")


def build_tree(dataset: Dataset) -> TreeNode:
    """Dataset → folders → technique groups → recordings; unreadable files stay in as "broken"."""
    root = TreeNode(kind="dataset", name=dataset.root.name or str(dataset.root), path=".")
    folders: dict[str, TreeNode] = {".": root}
    for group in dataset.groups:
        parts = [] if group.path == "." else group.path.split("/")
        parent = root
        for depth in range(len(parts) - 1):
            folder_path = "/".join(parts[: depth + 1])
            if folder_path not in folders:
                node = TreeNode(kind="folder", name=parts[depth], path=folder_path)
                parent.children.append(node)
                folders[folder_path] = node
            parent = folders[folder_path]
        group_node = TreeNode(
            kind="group",
            name=group.name,
            path=group.path,
            group=group.path,
            warnings=list(group.warnings),
            errors=[e.describe() for e in group.errors],
        )
        parent.children.append(group_node)
        errors_by_file = {}
        for error in group.errors:
            errors_by_file.setdefault(error.file, []).append(error.describe())
        readable = {group.relative(r.source): r for r in group.recordings if r.source is not None}
        for file in group.files:
            rel = group.relative(file)
            if rel in readable:
                recording = readable[rel]
                node = TreeNode(
                    kind="recording",
                    name=file.name,
                    path=rel,
                    frames=recording.frames,
                    warnings=list(recording.warnings) + [w for w in group.warnings if w.startswith(rel + " ")],
                    group=group.path,
                )
            else:
                node = TreeNode(
                    kind="broken",
                    name=file.name,
                    path=rel,
                    errors=errors_by_file.get(rel, ["could not be read"]),
                    group=group.path,
                )
            group_node.children.append(node)
    return root


@dataclass(frozen=True)
class AveragingJob:
    """Everything the engine needs for one group, snapshotted so a worker thread can run it."""

    group: TechniqueGroup
    parameters: AveragingParameters
    recipes: tuple[EditRecipe, ...]
    manual_flags: frozenset[str]
    manual_unflags: frozenset[str]

    @property
    def group_path(self) -> str:
        return self.group.path


@dataclass
class JobOutcome:
    result: GroupResult
    skipped: list[str]  # saved edits that could not be re-applied, with the reason


class Workspace:
    def __init__(self, engine=None):
        self._engine = engine
        self._observers: list[Observer] = []
        self.dataset: Dataset | None = None
        self.tree: TreeNode | None = None
        self.session: Session | None = None
        self.autosave = True
        self._results: dict[tuple[str, tuple], GroupResult] = {}
        self._running: set[str] = set()
        self._errors: dict[str, str] = {}
        self._redo: dict[str, list[LcacEdit]] = {}  # per group: undone edits, last undone last
        self.current_group: str | None = None
        self.current_channel: str | None = None

    # ----------------------------------------------------------------- plumbing
    @property
    def engine(self):
        if self._engine is None:
            self._engine = importlib.import_module("mocap_studio.core.engine")
        return self._engine

    def subscribe(self, observer: Observer) -> Callable[[], None]:
        self._observers.append(observer)
        return lambda: self._observers.remove(observer) if observer in self._observers else None

    def _emit(self, event: str, **data) -> None:
        for observer in list(self._observers):
            observer(event, **data)

    def log(self, message: str, level: str = "info") -> None:
        self._emit(LOG, level=level, message=message)

    def _require_session(self) -> Session:
        if self.session is None:
            raise MocapInputError("no dataset is open")
        return self.session

    # ----------------------------------------------------------------- dataset
    def open_dataset(self, path: str | Path) -> Dataset:
        path = Path(path).expanduser()
        dataset = scan_dataset(path)
        session, problem = open_session(path)
        self.dataset = dataset
        self.tree = build_tree(dataset)
        self.session = session
        self._results.clear()
        self._running.clear()
        self._errors.clear()
        self._redo.clear()
        self.current_group = None
        self.current_channel = None
        broken = sum(len(g.errors) for g in dataset.groups)
        recordings = sum(len(g.recordings) for g in dataset.groups)
        self.log(f"opened {dataset.root}: {len(dataset.groups)} technique groups, {recordings} recordings")
        for group in dataset.groups:
            for error in group.errors:
                self.log(error.describe(), "error")
            for warning in group.warnings:
                self.log(warning, "warning")
        if broken:
            self.log(f"{broken} file(s) could not be used; they are listed in the tree", "warning")
        if problem:
            self.log(f"the saved session could not be read and was left untouched: {problem}", "error")
        elif session.path is not None:
            self.log(f"restored the review session from {session.path}")
        self._emit(DATASET_OPENED, dataset=dataset)
        ui = session.ui
        if ui.get("group") in self.group_paths():
            self.select_group(ui["group"], remember=False)
            if ui.get("channel"):
                self.current_channel = ui["channel"]
        return dataset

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
        session.parameters = parameters
        self._redo.clear()  # undone edits belong to the results of the old parameters
        # a cached result of the new parameter set gets the edits and flags made since it was computed
        for (group_path, key), result in self._results.items():
            if key == parameters.key():
                self._sync_review(group_path, result)
        self._save()
        self._emit(PARAMETERS_CHANGED, parameters=parameters)
        for group_path in self.group_paths():
            self._emit(GROUP_CHANGED, group=group_path)

    # ----------------------------------------------------------------- results and states
    def result(self, group_path: str | None = None) -> GroupResult | None:
        """The group's result for the current parameters, or None."""
        group_path = group_path or self.current_group
        if group_path is None:
            return None
        return self._results.get((group_path, self.parameters.key()))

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
        return [
            g.path
            for g in self.dataset.groups
            if self.result(g.path) is None and g.path not in self._running and len(g.recordings) >= 2
        ] if self.dataset else []

    # ----------------------------------------------------------------- averaging
    def averaging_job(self, group_path: str) -> AveragingJob:
        session = self._require_session()
        review = session.review(group_path) if group_path in session.groups else None
        return AveragingJob(
            group=self.group(group_path),
            parameters=session.parameters,
            recipes=tuple(review.edits) if review else (),
            manual_flags=frozenset(review.manual_flags) if review else frozenset(),
            manual_unflags=frozenset(review.manual_unflags) if review else frozenset(),
        )

    def run_job(self, job: AveragingJob, progress=None, cancel=None) -> JobOutcome:
        """Average and re-apply the saved review; safe on a worker thread (touches only the job)."""
        engine = self.engine
        # a group with unreadable files is averaged from its readable recordings (the tree lists the rest)
        source = job.group if not job.group.errors else list(job.group.recordings)
        result = engine.average_group(
            source, job.parameters, group_path=job.group_path, progress=progress, cancel=cancel
        )
        if job.group.errors:
            result.warnings.append(
                f"averaged {len(job.group.recordings)} readable recordings; left out: "
                + ", ".join(e.file for e in job.group.errors)
            )
        for channel in job.manual_flags & set(result.channels):
            engine.set_manual_flag(result, channel, True)
        for channel in job.manual_unflags & set(result.channels):
            engine.set_manual_flag(result, channel, False)
        skipped = []
        for recipe in job.recipes:
            try:
                self._apply_recipe(result, recipe)
            except (KeyError, ValueError, MocapInputError) as exc:
                skipped.append(f"LCAC on {recipe.channel} was not re-applied: {exc}")
        return JobOutcome(result=result, skipped=skipped)

    def _apply_recipe(self, result: GroupResult, recipe: EditRecipe) -> LcacEdit:
        if recipe.channel not in result.channels:
            raise KeyError(f"{recipe.channel} is not averaged with the channel set {result.parameters.channel_set!r}")
        targets = tuple(t for t in recipe.targets if t in result.methods)
        if not targets:
            raise ValueError(f"none of the methods {', '.join(recipe.targets)} was computed")
        return self.engine.apply_lcac(
            result, recipe.channel, companion=recipe.companion, targets=targets, median_window=recipe.median_window
        )

    def begin_averaging(self, group_path: str) -> None:
        self._running.add(group_path)
        self._errors.pop(group_path, None)
        self._emit(GROUP_CHANGED, group=group_path)

    def report_progress(self, group_path: str, done: int, total: int, message: str = "") -> None:
        self._emit(PROGRESS, group=group_path, done=done, total=total, message=message)

    def finish_averaging(self, job: AveragingJob, outcome: JobOutcome) -> GroupResult:
        group_path = job.group_path
        self._running.discard(group_path)
        result = outcome.result
        self._redo.pop(group_path, None)  # undone edits belonged to the previous result
        self._results[(group_path, job.parameters.key())] = result
        if job.parameters == self.parameters:
            # edits or flags made while the job ran are in the session, not yet in the result
            self._sync_review(group_path, result)
        for message in outcome.skipped:
            self.log(f"{group_path}: {message}", "warning")
        for warning in result.warnings:
            self.log(f"{group_path}: {warning}", "warning")
        flagged = len(result.flagged_channels())
        self.log(
            f"averaged {group_path}: {len(result.recording_names)} recordings, {result.frames} frames, "
            f"{len(result.channels)} channels, {flagged} flagged, {len(result.edits)} LCAC edit(s)"
        )
        self._emit(GROUP_CHANGED, group=group_path)
        return result

    def fail_averaging(self, group_path: str, message: str) -> None:
        self._running.discard(group_path)
        self._errors[group_path] = message
        self.log(f"{group_path}: averaging failed: {message}", "error")
        self._emit(GROUP_CHANGED, group=group_path)

    def cancel_averaging(self, group_path: str) -> None:
        self._running.discard(group_path)
        self.log(f"{group_path}: averaging cancelled")
        self._emit(GROUP_CHANGED, group=group_path)

    def average_now(self, group_path: str | None = None, progress=None, cancel=None) -> GroupResult:
        """Average on the calling thread (tests, the smoke mode); failures are recorded and re-raised."""
        group_path = group_path or self.current_group
        job = self.averaging_job(group_path)
        self.begin_averaging(group_path)
        try:
            outcome = self.run_job(job, progress=progress, cancel=cancel)
        except Exception as exc:
            self.fail_averaging(group_path, describe_exception(exc))
            raise
        return self.finish_averaging(job, outcome)

    # ----------------------------------------------------------------- selection
    def select_group(self, group_path: str | None, remember: bool = True) -> None:
        if group_path is not None and group_path not in self.group_paths():
            raise KeyError(f"no technique group {group_path!r}")
        if group_path == self.current_group:
            return
        self.current_group = group_path
        if remember:
            self.set_ui("group", group_path)
        self._emit(CURRENT_GROUP, group=group_path)

    def select_channel(self, channel: str | None) -> None:
        if channel == self.current_channel:
            return
        self.current_channel = channel
        self.set_ui("channel", channel)
        self._emit(CURRENT_CHANNEL, channel=channel)

    def set_ui(self, key: str, value) -> None:
        if self.session is None or self.session.ui.get(key) == value:
            return
        self.session.ui[key] = value
        self._save()

    # ----------------------------------------------------------------- flags
    def flagged_channels(self, group_path: str | None = None) -> list[str]:
        result = self.result(group_path)
        return result.flagged_channels() if result is not None else []

    def set_manual_flag(self, channel: str, flagged: bool | None, group_path: str | None = None) -> None:
        """True flags by hand, False unflags (hides an automatic flag), None clears the choice."""
        group_path = group_path or self.current_group
        review = self._require_session().review(group_path)
        review.manual_flags.discard(channel)
        review.manual_unflags.discard(channel)
        if flagged is True:
            review.manual_flags.add(channel)
        elif flagged is False:
            review.manual_unflags.add(channel)
        result = self.result(group_path)
        if result is not None and channel in result.channels:
            self.engine.set_manual_flag(result, channel, flagged)
        self._save()
        word = {True: "flagged", False: "unflagged", None: "cleared the manual flag of"}[flagged]
        self.log(f"{group_path}: {word} {channel}")
        self._emit(GROUP_CHANGED, group=group_path)

    # ----------------------------------------------------------------- LCAC
    def companion_choices(self, channel: str, group_path: str | None = None) -> list[str]:
        skeleton = self.group(group_path).recordings[0].skeleton
        return sibling_rotation_channels(skeleton, channel)

    def default_companion(self, channel: str, group_path: str | None = None) -> str:
        result = self._require_result(group_path)
        return self.engine.default_companion(result, channel)

    def _require_result(self, group_path: str | None) -> GroupResult:
        result = self.result(group_path)
        if result is None:
            raise MocapInputError(f"{group_path or self.current_group} is not averaged with the current parameters")
        return result

    def edits(self, group_path: str | None = None) -> list[LcacEdit]:
        result = self.result(group_path)
        return list(result.edits) if result is not None else []

    def apply_lcac(
        self,
        channels: list[str] | str,
        *,
        companion: str | None = None,
        targets: tuple[str, ...] = METHODS,
        median_window: int | None = None,
        group_path: str | None = None,
    ) -> list[LcacEdit]:
        """LCAC on each channel (companion None: the default per channel); one undoable edit each."""
        group_path = group_path or self.current_group
        result = self._require_result(group_path)
        channels = [channels] if isinstance(channels, str) else list(channels)
        targets = tuple(t for t in targets if t in result.methods)
        if not targets:
            raise MocapInputError("choose LA, NA or both as the target of LCAC")
        window = median_window or self.parameters.median_window
        made = []
        for channel in channels:
            chosen = companion if companion in self.companion_choices(channel, group_path) else None
            chosen = chosen or self.engine.default_companion(result, channel)
            recipe = EditRecipe(channel=channel, companion=chosen, targets=targets, median_window=window)
            made.append(self._apply_recipe(result, recipe))
            self._require_session().review(group_path).edits.append(recipe)
            self.log(
                f"{group_path}: LCAC on {channel} (companion {chosen}, {'+'.join(t.upper() for t in targets)})"
                + _metrics_change(made[-1])
            )
        self._redo[group_path] = []
        self._save()
        self._emit(GROUP_CHANGED, group=group_path)
        return made

    def undo_edit(self, edit: LcacEdit | None = None, group_path: str | None = None) -> LcacEdit | None:
        """Undo one edit (the last one when None); the channel falls back to its remaining edits."""
        group_path = group_path or self.current_group
        result = self._require_result(group_path)
        if not result.edits:
            return None
        edit = edit if edit is not None else result.edits[-1]
        self.engine.undo_lcac(result, edit)
        _remove_last(self._require_session().review(group_path).edits, recipe_of(edit))
        self._redo.setdefault(group_path, []).append(edit)
        self.log(f"{group_path}: undid LCAC on {edit.channel}")
        self._save()
        self._emit(GROUP_CHANGED, group=group_path)
        return edit

    def can_undo(self, group_path: str | None = None) -> bool:
        result = self.result(group_path)
        return bool(result is not None and result.edits)

    def can_redo(self, group_path: str | None = None) -> bool:
        return bool(self._redo.get(group_path or self.current_group)) and self.result(group_path) is not None

    def redo(self, group_path: str | None = None) -> LcacEdit | None:
        """Apply the last undone edit again, exactly as it was computed."""
        group_path = group_path or self.current_group
        stack = self._redo.get(group_path) or []
        if not stack:
            return None
        result = self._require_result(group_path)
        edit = stack.pop()
        self.engine.redo_lcac(result, edit)
        self._require_session().review(group_path).edits.append(recipe_of(edit))
        self.log(f"{group_path}: redid LCAC on {edit.channel}" + _metrics_change(edit))
        self._save()
        self._emit(GROUP_CHANGED, group=group_path)
        return edit

    def _sync_review(self, group_path: str, result: GroupResult) -> None:
        """Make a cached result carry the session's flags and edits of its group."""
        review = self.session.groups.get(group_path) if self.session else None
        if review is None:
            wanted_edits, flags, unflags = [], set(), set()
        else:
            wanted_edits, flags, unflags = review.edits, review.manual_flags, review.manual_unflags
        for channel in result.channels:
            choice = True if channel in flags else False if channel in unflags else None
            current = True if channel in result.manual_flags else False if channel in result.manual_unflags else None
            if choice != current:
                self.engine.set_manual_flag(result, channel, choice)
        applied = [recipe_of(e) for e in result.edits]
        applicable = [r for r in wanted_edits if r.channel in result.channels]
        common = 0
        while common < min(len(applied), len(applicable)) and applied[common] == applicable[common]:
            common += 1
        for edit in reversed(result.edits[common:]):
            self.engine.undo_lcac(result, edit)
        for recipe in applicable[common:]:
            try:
                self._apply_recipe(result, recipe)
            except (KeyError, ValueError, MocapInputError) as exc:
                self.log(f"{group_path}: LCAC on {recipe.channel} was not re-applied: {exc}", "warning")

    # ----------------------------------------------------------------- review status and notes
    def status(self, group_path: str | None = None) -> str:
        session = self._require_session()
        group_path = group_path or self.current_group
        review = session.groups.get(group_path)
        return review.status if review else REVIEW_STATUSES[0]

    def set_status(self, status: str, group_path: str | None = None) -> None:
        if status not in REVIEW_STATUSES:
            raise ValueError(f"status must be one of {', '.join(REVIEW_STATUSES)}")
        group_path = group_path or self.current_group
        review = self._require_session().review(group_path)
        if review.status == status:
            return
        review.status = status
        self._save()
        self.log(f"{group_path}: marked {status}")
        self._emit(REVIEW_CHANGED, group=group_path)

    def note(self, group_path: str | None = None) -> str:
        review = self._require_session().groups.get(group_path or self.current_group)
        return review.note if review else ""

    def set_note(self, text: str, group_path: str | None = None) -> None:
        group_path = group_path or self.current_group
        review = self._require_session().review(group_path)
        if review.note == text:
            return
        review.note = text
        self._save()
        self._emit(REVIEW_CHANGED, group=group_path)

    # ----------------------------------------------------------------- dataset-wide metrics
    def metric_matrix(self, metric: str, method: str) -> tuple[list[str], list[str], np.ndarray]:
        """Techniques × channels of one metric ("rmsd" | "dtwn") and method over the averaged
        groups (Figs. 11–14); NaN where a group lacks the channel. Rows follow the tree order."""
        rows, channels = [], []
        for group_path in self.group_paths():
            result = self.result(group_path)
            if result is None or method not in result.metrics:
                continue
            rows.append(group_path)
            channels.extend(c for c in result.channels if c not in channels)
        matrix = np.full((len(rows), len(channels)), np.nan)
        column = {c: j for j, c in enumerate(channels)}
        for i, group_path in enumerate(rows):
            for channel, metrics in self.result(group_path).metrics[method].items():
                matrix[i, column[channel]] = getattr(metrics, metric)
        return rows, channels, matrix

    def table1(self) -> dict[str, dict | None]:
        """Table 1 over every averaged group × channel cell."""
        from ..core.metrics import table1

        cells = {}
        for metric in ("rmsd", "dtwn"):
            for method in METHODS:
                _, _, matrix = self.metric_matrix(metric, method)
                cells[f"{metric}_{method}"] = [v for v in matrix.ravel() if math.isfinite(v)]
        return table1(cells)

    # ----------------------------------------------------------------- export
    def export_templates(self, folder: str | Path, fmt: str = "bvh", group_path: str | None = None) -> list[Path]:
        """Write the group's templates (with its LCAC edits) as template_<method>.<fmt>; atomic."""
        from ..core.bvh import write_bvh
        from ..core.csvio import write_csv

        writers = {"bvh": write_bvh, "csv": write_csv}
        if fmt not in writers:
            raise MocapInputError(f"export format must be bvh or csv, not {fmt!r}")
        group_path = group_path or self.current_group
        result = self._require_result(group_path)
        folder = Path(folder)
        written = []
        for method in result.methods:
            path = folder / f"template_{method}.{fmt}"
            try:
                writers[fmt](result.template(method), path)
            except OSError as exc:
                raise MocapInputError(f"cannot write: {exc.strerror or exc}", path) from None
            written.append(path)
        self.log(f"{group_path}: wrote {', '.join(str(p) for p in written)}")
        return written

    def export_report(self, path: str | Path, group_path: str | None = None) -> Path:
        """The group's report JSON (the same shape as ``mocap-studio average`` writes)."""
        from ..core.report import build_report, group_report, write_report

        group_path = group_path or self.current_group
        result = self._require_result(group_path)
        errors = [e.to_json() for e in self.group(group_path).errors]
        method = "both" if len(result.methods) == 2 else result.methods[0]
        report = build_report(
            str(self.dataset.root), method, result.parameters.channel_set, [group_report(result, errors)], dict(result.timings)
        )
        report["review"] = {"status": self.status(group_path), "note": self.note(group_path)}
        path = Path(path)
        try:
            write_report(report, path)
        except OSError as exc:
            raise MocapInputError(f"cannot write: {exc.strerror or exc}", path) from None
        self.log(f"{group_path}: wrote the report {path}")
        return path

    # ----------------------------------------------------------------- session
    def _save(self) -> None:
        if self.autosave and self.session is not None:
            self.save_session()

    def save_session(self, path: str | Path | None = None) -> Path:
        session = self._require_session()
        try:
            saved = session.save(path)
        except OSError as exc:
            self.log(f"could not save the session: {exc}", "error")
            raise MocapInputError(f"could not save the session: {exc.strerror or exc}", path or session.path) from None
        self._emit(SESSION_SAVED, path=saved)
        return saved


def recipe_of(edit: LcacEdit) -> EditRecipe:
    return EditRecipe(
        channel=edit.channel, companion=edit.companion, targets=tuple(edit.targets), median_window=edit.median_window
    )


def _remove_last(recipes: list[EditRecipe], recipe: EditRecipe) -> None:
    for i in range(len(recipes) - 1, -1, -1):
        if recipes[i] == recipe:
            del recipes[i]
            return


def _metrics_change(edit: LcacEdit) -> str:
    parts = []
    for method in edit.targets:
        before, after = edit.metrics_before.get(method), edit.metrics_after.get(method)
        if before is not None and after is not None:
            parts.append(f"{method.upper()} RMSD {before.rmsd:.2f}° → {after.rmsd:.2f}°")
    return (": " + ", ".join(parts)) if parts else ""


def describe_exception(exc: BaseException) -> str:
    """One line for the user: the input error as the readers word it, anything else with its type."""
    if isinstance(exc, MocapInputError):
        return exc.describe()
    return f"{type(exc).__name__}: {exc}"

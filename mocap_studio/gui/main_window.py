"""The review workspace window: tree, channel plots, 3D viewer, flags, parameters, metrics, log.

The window holds no algorithm and no view state of its own: it lays the panes out and connects
them to the two Qt-free models, the :class:`Workspace` (dataset, results, edits, session) and its
``view`` (:class:`ReviewView`: group, channel, frame, camera, templates, ...). Panes send
commands to the models; the models' events bring every pane up to date. Averaging runs as
worker jobs of the :class:`AveragingController`. Every command goes through ``guarded`` so bad
input or a failing job ends as a message and a log line, never as a crash.
"""

from __future__ import annotations

import traceback
from pathlib import Path

from PySide6.QtCore import QSettings, Qt, QTimer
from PySide6.QtWidgets import (
    QDockWidget,
    QLabel,
    QMainWindow,
    QMessageBox,
    QSplitter,
    QStackedWidget,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import MocapInputError
from ..core.results import FlagChoice
from ..review.evented import cause_of
from ..review.log import LogLevel
from ..review.plot_data import channel_of_joint, channel_to_show
from ..review.view_state import Page
from ..review.workspace import GroupState, Workspace, describe_exception
from . import runtime, window_layout
from .averaging_queue import AveragingController
from .averaging_status import AveragingStatus, EngineWarmUp
from .channel_plots import ChannelPlots
from .close_guard import CloseGuard
from .flags_pane import FlagsPane
from .gl_canvas import keep_opengl_to_itself
from .log_pane import LogPane
from .metrics_pane import MetricsPane
from .observe import observe
from .parameters_pane import ParametersPane
from .review_commands import ReviewCommands, nothing_to_draw
from .review_notes_pane import ReviewNotesPane
from .session_banner import SessionBanner
from .technique_tree import TechniqueTree
from .welcome_pane import WelcomePane
from .window_files import RecentDatasets, WindowExports, dropped_folder
from .window_menus import build_menus, fill_recent_menu

WINDOW_TITLE = "MoCap Studio"


def _viewer(window):
    from .viewer3d import SkeletonViewer  # pyvista and VTK load with the view that needs them

    return SkeletonViewer(window.view)


def _recognition_view(window):
    from .recognition_view import RecognitionView

    return RecognitionView(window.workspace.recognition)


def _compare_view(window):
    from .compare_view import CompareView

    return CompareView(window.workspace.compare)


VIEW_MAKERS = {"viewer3d": _viewer, "recognition_view": _recognition_view, "compare_view": _compare_view}
OPTIONAL_VIEWS = tuple(VIEW_MAKERS)


def make_settings() -> QSettings:
    return QSettings("MoCapStudio", "MoCap Studio")


class MainWindow(QMainWindow):
    def __init__(
        self,
        workspace: Workspace | None = None,
        settings: QSettings | None = None,
        *,
        auto_average: bool = True,
        optional_views: tuple[str, ...] = OPTIONAL_VIEWS,
    ):
        super().__init__()
        runtime.start()
        self.workspace = workspace or Workspace()
        self.view = self.workspace.view
        self.settings = settings or make_settings()
        self.recent = RecentDatasets(self.settings)
        self.auto_average = auto_average  # selecting a group that was never averaged averages it
        self.quiet = False  # no message boxes (tests, smoke mode): messages still go to the log
        self.last_message: str | None = None
        self._shown_result = None
        self.setWindowTitle(WINDOW_TITLE)
        self.setAcceptDrops(True)
        self.resize(*window_layout.initial_size(self))

        self.log_pane = LogPane()
        self.controller = AveragingController(self.workspace, self)
        self._build_central(optional_views)
        self._build_docks()
        self.warm_up = EngineWarmUp(self)
        self.averaging_status = AveragingStatus(self.controller, self.statusBar(), self.warm_up)
        self.exports = WindowExports(self)
        self.review_commands = ReviewCommands(self)
        self.close_guard = CloseGuard(self)
        self.actions_ = build_menus(self)
        self._connect_panes()
        self._observe_models()
        self._dataset_refresh = QTimer(self, singleShot=True, interval=150)
        self._dataset_refresh.timeout.connect(self.metrics_pane.refresh_dataset)
        self._restore_layout()
        self._recent_changed()
        self._update_actions()
        problem = runtime.freeze_long_lived()
        if problem:
            self.log(f"the averaging engine could not be loaded: {problem}", LogLevel.ERROR)

    # ================================================================== construction
    def _build_central(self, optional_views) -> None:
        self.welcome = WelcomePane()
        self.plots = ChannelPlots()
        self.viewer, problem = self._optional(optional_views, "viewer3d")
        self.review_splitter = QSplitter(Qt.Vertical)
        self.review_splitter.addWidget(self.plots)
        if self.viewer is not None:
            self.review_splitter.addWidget(self.viewer)
        elif problem:
            note = QLabel(f"The 3D viewer is not available:\n{problem}")
            note.setWordWrap(True)
            note.setAlignment(Qt.AlignCenter)
            self.review_splitter.addWidget(note)
        self.stack = QStackedWidget()
        self.stack.addWidget(self.welcome)
        self.stack.addWidget(self.review_splitter)
        self.metrics_pane = MetricsPane()
        self.tabs = QTabWidget()
        self.tabs.addTab(self.stack, "Review")
        self.tabs.addTab(self.metrics_pane, "Metrics")
        self.recognition_view, _ = self._optional(optional_views, "recognition_view")
        self.compare_view, _ = self._optional(optional_views, "compare_view")
        for view, title in ((self.recognition_view, "Recognition"), (self.compare_view, "Compare")):
            if view is not None:
                keep_opengl_to_itself(view)  # in no scroll area: a native window in one is never painted again
                self.tabs.addTab(view, title)
        self.session_banner = SessionBanner(self.workspace)
        central = QWidget()
        layout = QVBoxLayout(central)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.session_banner)
        layout.addWidget(self.tabs, 1)
        self.setCentralWidget(central)

    def _optional(self, wanted, name: str):
        """(a view that may be left out (``optional_views``) or fail to build, why it failed);
        the rest of the window works without it."""
        if name not in wanted:
            return None, None
        try:
            return VIEW_MAKERS[name](self), None
        except Exception as exc:  # noqa: BLE001
            self.log(f"{name} could not be created: {describe_exception(exc)}", LogLevel.WARNING)
            return None, describe_exception(exc)

    def _dock(self, title: str, widget: QWidget, area, name: str, scroll: bool = False) -> QDockWidget:
        dock = QDockWidget(title, self)
        dock.setObjectName(name)
        dock.setWidget(window_layout.scrolling(widget) if scroll else widget)  # a form taller than the dock scrolls
        self.addDockWidget(area, dock)
        return dock

    def _build_docks(self) -> None:
        self.tree = TechniqueTree(self.workspace)
        self.flags_pane = FlagsPane()
        self.flags_pane.set_default_companion(lambda channel: self.workspace.default_companion(channel))
        self.parameters_pane = ParametersPane()
        self.notes_pane = ReviewNotesPane()
        workspace = self.workspace
        self.metrics_pane.set_sources(
            workspace.metric_matrix, workspace.table1, workspace.joint_matrix, workspace.summary_3d
        )
        # left column: what to look at (tree) above what to fix (flags, with the review note and the
        # parameters as tabs); the log is a strip at the bottom, so the plots and the 3D view below
        # them get the whole width of the window
        self.tree_dock = self._dock("Techniques", self.tree, Qt.LeftDockWidgetArea, "techniques")
        self.flags_dock = self._dock("Flagged channels", self.flags_pane, Qt.LeftDockWidgetArea, "flags", scroll=True)
        self.notes_dock = self._dock("Review", self.notes_pane, Qt.LeftDockWidgetArea, "review", scroll=True)
        self.parameters_dock = self._dock(
            "Parameters", self.parameters_pane, Qt.LeftDockWidgetArea, "parameters", scroll=True
        )
        self.tabifyDockWidget(self.flags_dock, self.notes_dock)
        self.tabifyDockWidget(self.notes_dock, self.parameters_dock)
        self.flags_dock.raise_()
        self.log_dock = self._dock("Log", self.log_pane, Qt.BottomDockWidgetArea, "log")
        self.tree.setMinimumWidth(window_layout.LEFT_COLUMN_MINIMUM)

    def setVisible(self, visible: bool) -> None:
        if visible and not self._layout_restored and not getattr(self, "_sized", False):
            self._sized = True
            window_layout.place_log(self)
            QTimer.singleShot(0, self, lambda: window_layout.arrange_docks(self))
            QTimer.singleShot(
                200, self, lambda: window_layout.arrange_docks(self)
            )  # again once the window manager has sized it
        super().setVisible(visible)

    def _connect_panes(self) -> None:
        """What the panes ask for, as commands to the models."""
        g, view, workspace = self.guarded, self.view, self.workspace
        self.welcome.openFolderRequested.connect(lambda: g(self.open_folder_dialog))
        self.welcome.openDemoRequested.connect(lambda: g(self.open_demo))
        self.welcome.openPathRequested.connect(lambda path: g(lambda: self.open_dataset(path)))
        self.tree.groupActivated.connect(lambda group: g(lambda: view.select_group(group)))
        self.plots.channelSelected.connect(lambda channel: g(lambda: view.select_channel(channel)))
        self.plots.frameChanged.connect(lambda frame: g(lambda: view.playback.set_frame(frame)))
        self.flags_pane.channelSelected.connect(lambda channel: g(lambda: view.select_channel(channel)))
        self.flags_pane.flagRequested.connect(lambda channels, flag: g(lambda: self.set_flags(channels, flag)))
        self.flags_pane.lcacRequested.connect(
            lambda channels, companion, targets, window: g(
                lambda: self.apply_lcac(channels, companion=companion or None, targets=targets, median_window=window)
            )
        )
        self.flags_pane.undoRequested.connect(lambda index: g(lambda: workspace.undo_edit(workspace.edits()[index])))
        self.flags_pane.redoRequested.connect(lambda: g(self.redo))
        self.parameters_pane.parametersApplied.connect(lambda p: g(lambda: workspace.set_parameters(p)))
        self.parameters_pane.rerunRequested.connect(
            lambda every: g(self.average_all if every else self.average_current)
        )
        self.notes_pane.statusChosen.connect(lambda group, status: g(lambda: workspace.set_status(status, group)))
        self.notes_pane.noteEdited.connect(lambda group, text: g(lambda: workspace.set_note(text, group)))
        self.session_banner.takeOverRequested.connect(lambda: g(self.take_over_session))
        self.session_banner.readOnlyChanged.connect(self.notes_pane.set_read_only)
        self.metrics_pane.cellActivated.connect(lambda group, channel: g(lambda: self.open_cell(group, channel)))
        self.metrics_pane.jointActivated.connect(lambda group, joint: g(lambda: self.open_joint(group, joint)))
        self.metrics_pane.averageAllRequested.connect(lambda: g(self.average_all))
        self.controller.busy_changed.connect(lambda _busy: self._update_actions())
        self.controller.group_failed.connect(lambda group, message: self.show_message(f"{group}: {message}"))
        self.tabs.currentChanged.connect(
            lambda _index: g(lambda: view.set_page(self._page_of(self.tabs.currentWidget())))
        )
        if self.viewer is not None:
            self.viewer.sceneFailed.connect(
                lambda message: self.show_message(f"the 3D scene could not be made: {message}")
            )

    def _observe_models(self) -> None:
        """What the panes show, from the models' events."""
        events = self.workspace.events
        self._stop_observing = [
            observe(self, events.dataset_opened, self._dataset_opened),
            observe(self, events.group_changed, self._group_changed),
            observe(self, events.parameters_changed, self._parameters_changed),
            observe(self, events.review_changed, self._review_changed),
            observe(self, events.log, lambda level, message: self.log(message, level)),
            observe(
                self, events.session_saved, lambda path: self.statusBar().showMessage(f"session saved to {path}", 3000)
            ),
            observe(self, events.session_notice, self._session_notice),
        ]
        observe(self, self.view.events.group, lambda group: self.guarded(lambda: self._group_selected(group)))
        observe(self, self.view.events.channel, self._channel_selected)
        observe(self, self.view.events.page, self._page_chosen)
        observe(self, self.view.playback.events.frame, self.plots.set_frame)

    def _page_chosen(self, page: str) -> None:
        widget = self._pages().get(page)
        if widget is not None:
            self.tabs.setCurrentWidget(widget)

    def _pages(self) -> dict:
        pages = {
            Page.REVIEW: self.stack,
            Page.METRICS: self.metrics_pane,
            Page.RECOGNITION: self.recognition_view,
            Page.COMPARE: self.compare_view,
        }
        return {name: widget for name, widget in pages.items() if widget is not None}

    def _page_of(self, widget) -> str:
        return next(name for name, page in self._pages().items() if page is widget)

    # ================================================================== guarded commands
    def guarded(self, command):
        try:
            return command()
        except Exception as raised:  # noqa: BLE001 - a bug must not take the expert's work down
            exc = cause_of(raised)  # what a model's observer raised, not the event that carried it
            if isinstance(exc, MocapInputError):
                self.show_message(exc.describe())
            else:
                self.log(traceback.format_exc().rstrip(), LogLevel.DEBUG)
                self.show_message(f"Unexpected error: {describe_exception(exc)}")
        return None

    def show_message(self, text: str, level: LogLevel = LogLevel.ERROR) -> None:
        self.last_message = text
        self.log(text, level)
        self.statusBar().showMessage(text, 10000)
        if not self.quiet:
            box = QMessageBox(
                QMessageBox.Warning if level == LogLevel.ERROR else QMessageBox.Information,
                WINDOW_TITLE,
                text,
                parent=self,
            )
            box.setAttribute(Qt.WA_DeleteOnClose)
            box.open()  # not modal to the application: the window stays usable

    def log(self, message: str, level: LogLevel = LogLevel.INFO) -> None:
        self.log_pane.add(level, message)

    # ================================================================== dataset
    def open_dataset(self, path: str | Path) -> None:
        path = Path(path).expanduser()
        if not path.is_dir():
            raise MocapInputError("not a folder", path)
        self.notes_pane.flush()
        self.controller.cancel()
        self.workspace.open_dataset(path)

    def take_over_session(self) -> None:
        if not self.workspace.take_over():
            self.show_message("the session is still open in the other window: close it there first", LogLevel.INFO)

    def open_demo(self) -> None:
        from ..core.demo_data import ensure_demo_dataset

        self.open_dataset(ensure_demo_dataset())

    def open_folder_dialog(self) -> None:
        from PySide6.QtWidgets import QFileDialog

        recent = self.recent.paths()
        folder = QFileDialog.getExistingDirectory(
            self, "Open a dataset folder", recent[0] if recent else str(Path.home())
        )
        if folder:
            self.open_dataset(folder)

    def _recent_changed(self) -> None:
        self.welcome.set_recent(self.recent.paths())
        fill_recent_menu(self, self.actions_, self.recent.paths())

    def dragEnterEvent(self, event):
        if dropped_folder(event) is not None:
            event.acceptProposedAction()
        else:
            event.ignore()

    def dropEvent(self, event):
        folder = dropped_folder(event)
        if folder is not None:
            event.acceptProposedAction()
            self.guarded(lambda: self.open_dataset(folder))

    # ================================================================== review commands
    def open_cell(self, group: str, channel: str) -> None:
        """A metrics cell: that group and channel on the review page."""
        self.view.set_page(Page.REVIEW)
        self.view.select_group(group)
        self.view.select_channel(channel)

    def open_joint(self, group: str, joint: str) -> None:
        """A 3D metrics cell: that group on the review page, on the joint's first channel."""
        result = self.workspace.latest_result(group)
        channel = channel_of_joint(result, joint) if result is not None else None
        self.open_cell(group, channel if channel is not None else self.view.channel)

    def average_current(self) -> None:
        group = self.view.group
        if group is None:
            raise MocapInputError("select a technique group in the tree first")
        self.controller.request([group])

    def average_all(self) -> None:
        if self.workspace.dataset is None:
            raise MocapInputError("open a dataset first")
        groups = self.workspace.groups_to_average()
        if not groups:
            self.statusBar().showMessage("every group is averaged with the current parameters", 5000)
            return
        self.controller.request(groups)

    def set_flags(self, channels: list[str], choice: FlagChoice) -> None:
        for channel in channels:
            self.workspace.set_flag_choice(channel, choice)

    def apply_lcac(self, channels, *, companion=None, targets=None, median_window=None):
        edits = self.workspace.apply_lcac(channels, companion=companion, targets=targets, median_window=median_window)
        self.statusBar().showMessage(f"LCAC applied to {', '.join(e.channel for e in edits)}", 5000)
        return edits

    def undo_last(self) -> None:
        if not self.workspace.can_undo():
            self.statusBar().showMessage("no LCAC edit to undo in this group", 4000)
            return
        self.workspace.undo_edit()

    def redo(self) -> None:
        if not self.workspace.can_redo():
            self.statusBar().showMessage("nothing to redo", 4000)
            return
        self.workspace.redo()

    def toggle_play(self) -> None:
        """Space: play or pause the page on top (on the review page only once a 3D scene is there)."""
        playback, viewer = self.workspace.playback_on_top(), self.viewer
        if playback is self.view.playback and not (viewer is not None and viewer.available() and viewer.result):
            return
        if playback is not None:
            playback.toggle()

    def step(self, frames: int) -> None:
        """The arrows: a frame back or on, on the page on top."""
        playback = self.workspace.playback_on_top()
        if playback is not None:
            playback.step(frames)

    # ================================================================== model events
    def _session_notice(self, level: str, message: str) -> None:
        if level == "error":  # a failed save replaces the last "session saved" at once
            self.statusBar().showMessage(message, 10000)

    def _dataset_opened(self, dataset) -> None:
        self._shown_result = None
        self.review_commands.clear_review(dataset)  # nothing of the dataset before stays on screen
        self.tree.rebuild()
        self.stack.setCurrentWidget(self.review_splitter)
        self.setWindowTitle(f"{WINDOW_TITLE} — {dataset.root}")
        self.parameters_pane.set_parameters(self.workspace.parameters)
        self.recent.remember(dataset.root)
        self._recent_changed()
        self._dataset_refresh.start()

    def _group_selected(self, group: str | None) -> None:
        if group is not None:
            self.tree.select_group(group)
        self._show_current_group()
        self._update_stale()
        workspace = self.workspace
        if (
            group is not None
            and self.auto_average
            and workspace.group_state(group) is GroupState.NOT_AVERAGED
            and len(workspace.group(group).recordings) >= 2
        ):
            self.controller.request([group])

    def _channel_selected(self, channel: str | None) -> None:
        if channel is not None:
            self.plots.show_channel(channel)
        self.flags_pane.set_current_channel(channel)

    def _group_changed(self, group: str) -> None:
        self.tree.update_group(group)
        if group == self.view.group:
            self._show_current_group()
        self._dataset_refresh.start()
        self._update_stale()
        self._update_actions()

    def _parameters_changed(self, parameters) -> None:
        self.parameters_pane.set_parameters(parameters)
        self.flags_pane.set_median_window(parameters.median_window)

    def _review_changed(self, group: str) -> None:
        self.tree.update_group(group)
        if group == self.view.group:
            self.notes_pane.set_review(group, self.workspace.status(group), self.workspace.note(group))

    def _show_current_group(self) -> None:
        """Bring every pane to the current group's result (or its stale one)."""
        workspace, view = self.workspace, self.view
        group = view.group
        result = workspace.latest_result(group) if group else None
        if result is None:
            self.plots.show_message(nothing_to_draw(workspace, group, self.averaging_status.preparing))
        else:
            view.select_channel(channel_to_show(result, view.channel))  # the group may lack the one chosen before
        if result is not self._shown_result:
            self._shown_result = result
            if result is not None:
                self.plots.set_result(result, view.channel)
            view.playback.set_time_axis(result.frames if result else 0, result.frame_time if result else 0.01)
            if self.viewer is not None:
                # building the 3D scene takes a while: let the plots appear first
                QTimer.singleShot(0, self, lambda r=result: self._show_in_viewer(r))
        else:
            self.plots.refresh()
            if self.viewer is not None and result is not None:
                self.guarded(self.viewer.refresh_templates)
        self.flags_pane.set_result(result, workspace.can_redo(group) if group else False)
        self.flags_pane.set_current_channel(view.channel)
        self.metrics_pane.set_result(result)
        if group is not None and workspace.session is not None:
            self.notes_pane.set_review(group, workspace.status(group), workspace.note(group))
        else:
            self.notes_pane.set_review(None, None, "")
        self._update_actions()

    def _show_in_viewer(self, result) -> None:
        if result is self._shown_result and self.viewer is not None:  # else another group was chosen meanwhile
            self.guarded(lambda: self.viewer.show_result(result))

    def _update_stale(self) -> None:
        if self.workspace.dataset is None:
            return
        states = [self.workspace.group_state(g) for g in self.workspace.group_paths()]
        current = self.view.group
        self.parameters_pane.show_stale(
            sum(s is GroupState.STALE for s in states),
            current is not None and self.workspace.group_state(current) is GroupState.STALE,
        )

    def _update_actions(self) -> None:
        a, workspace = self.actions_, self.workspace
        has_dataset = workspace.dataset is not None
        has_result = workspace.result() is not None
        for action in (a.export_bvh, a.export_csv, a.export_report):
            action.setEnabled(has_result)
        a.export_plots.setEnabled(self._shown_result is not None)
        a.average.setEnabled(has_dataset and self.view.group is not None)
        a.average_all.setEnabled(has_dataset)
        a.cancel.setEnabled(self.controller.busy)
        a.save_session.setEnabled(has_dataset)
        a.undo.setEnabled(has_result and workspace.can_undo())
        a.redo.setEnabled(has_result and workspace.can_redo())

    # ================================================================== window state
    def _restore_layout(self) -> None:
        geometry = self.settings.value("geometry")
        state = self.settings.value("windowState")
        splitter = self.settings.value("reviewSplitter")
        if geometry is not None:
            self.restoreGeometry(geometry)
        self._layout_restored = state is not None and bool(self.restoreState(state))
        if splitter is not None:
            self.review_splitter.restoreState(splitter)

    def save_layout(self) -> None:
        self.settings.setValue("geometry", self.saveGeometry())
        self.settings.setValue("windowState", self.saveState())
        self.settings.setValue("reviewSplitter", self.review_splitter.saveState())
        self.settings.sync()

    def closeEvent(self, event):
        self.notes_pane.flush()
        if not self.close_guard.may_close():  # nowhere to save an edit: the window asks first
            event.ignore()
            return
        self.save_layout()
        self.workspace.close_session()  # the lock: another window may edit the dataset now
        # the worker threads must stop before the widgets go, or Qt aborts the process
        for view in (self.viewer, self.recognition_view, self.compare_view):
            if view is not None:
                self.guarded(view.shutdown)
        self.controller.shutdown()
        for stop in self._stop_observing:
            stop()
        super().closeEvent(event)

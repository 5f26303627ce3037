"""The review workspace window: tree, channel plots, 3D viewer, flags, parameters, metrics, log.

The window holds no algorithm. It shows the :class:`Workspace` and sends it commands; the
workspace answers with events that this window turns into updates of its panes. Averaging runs
on the :class:`AveragingController`'s thread. Every command goes through ``_guarded`` so bad
input or a failing job ends as a message and a log line, never as a crash.
"""

from __future__ import annotations

import sys
import traceback
from pathlib import Path

from PySide6.QtCore import QSettings, Qt, QTimer
from PySide6.QtGui import QAction, QKeySequence, QShortcut
from PySide6.QtWidgets import (
    QApplication,
    QDockWidget,
    QFileDialog,
    QLabel,
    QMainWindow,
    QMessageBox,
    QProgressBar,
    QPushButton,
    QSplitter,
    QStackedWidget,
    QTabWidget,
    QWidget,
)

from ..core.errors import MocapInputError
from ..review import workspace as events
from ..review.workspace import GroupState, Workspace, describe_exception
from .averaging_worker import AveragingController
from .channel_plots import ChannelPlots
from .export_image import save_widget_png
from .flags_pane import FlagsPane
from .gui_thread_gc import collect_on_gui_thread, freeze_long_lived
from .log_pane import LogPane
from .metrics_pane import MetricsPane
from .parameters_pane import ParametersPane
from .review_notes_pane import ReviewNotesPane
from .technique_tree import TechniqueTree
from .welcome_pane import WelcomePane

MAX_RECENT = 10
WINDOW_TITLE = "MoCap Studio"
# The engine's Python parts (BFGS in LA's thread pool) compete with the GUI thread for the GIL;
# with CPython's default 5 ms switch interval and several hungry threads the GUI thread waited
# up to ~250 ms for a repaint on a real group, with 0.5 ms the largest gap stays well under 100 ms.
GUI_SWITCH_INTERVAL_S = 0.0005
PROGRESS_INTERVAL_MS = 250


def make_settings() -> QSettings:
    return QSettings("MoCapStudio", "MoCap Studio")


def _import_engine_now(log) -> None:
    """Load the engine (numba, SciPy) with the window rather than at the first averaging, so its
    modules are frozen out of garbage collection with the rest of what lives all along."""
    try:
        import mocap_studio.core.engine  # noqa: F401
    except Exception as exc:  # noqa: BLE001 - averaging will report it where it matters
        log(f"the averaging engine could not be loaded: {describe_exception(exc)}", "error")


def _optional_widget(module_name: str, class_name: str, log):
    """A widget from another part of the GUI that may not be installed yet (or may fail)."""
    import importlib

    try:
        module = importlib.import_module(f"mocap_studio.gui.{module_name}")
        return getattr(module, class_name)(parent=None), None
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.endswith(module_name):
            return None, None
        log(f"{class_name} could not be loaded: {exc}", "warning")
        return None, str(exc)
    except Exception as exc:  # noqa: BLE001 - the rest of the window works without it
        log(f"{class_name} could not be created: {describe_exception(exc)}", "warning")
        return None, describe_exception(exc)


def keep_opengl_to_itself(widget: QWidget) -> None:
    """Give a pane that holds an OpenGL widget (a 3D view) a native window of its own.

    A QOpenGLWidget anywhere in a window of plain widgets, even on a hidden tab, makes Qt compose
    the whole window through OpenGL on every repaint: 15-80 ms per progress-bar step under Mesa,
    long enough to stall the GUI thread. In a native child window only that pane composes so.
    """
    widget.setAttribute(Qt.WA_DontCreateNativeAncestors)
    widget.setAttribute(Qt.WA_NativeWindow)


class MainWindow(QMainWindow):
    def __init__(
        self,
        workspace: Workspace | None = None,
        settings: QSettings | None = None,
        *,
        auto_average: bool = True,
        optional_views: tuple[str, ...] = ("viewer3d", "recognition_view", "compare_view"),
    ):
        super().__init__()
        collect_on_gui_thread()
        sys.setswitchinterval(min(sys.getswitchinterval(), GUI_SWITCH_INTERVAL_S))
        self._optional_views = optional_views
        self.workspace = workspace or Workspace()
        self.settings = settings or make_settings()
        self.auto_average = auto_average  # selecting a group that was never averaged averages it
        self.quiet = False  # no message boxes (tests, smoke mode): messages still go to the log
        self.last_message: str | None = None
        self._shown_result = None
        self._viewer_result = None
        self._frame = 0
        self.setWindowTitle(WINDOW_TITLE)
        self.setAcceptDrops(True)
        screen = QApplication.primaryScreen()
        room = screen.availableGeometry() if screen is not None else None
        self.resize(min(1800, room.width() if room else 1800), min(1100, room.height() - 40 if room else 1100))

        self.log_pane = LogPane()
        self.controller = AveragingController(self.workspace, self)
        self._build_central()
        self._build_docks()
        self._build_status_bar()
        self._build_actions()
        self._connect()
        self._unsubscribe = self.workspace.subscribe(self._on_event)
        self._dataset_refresh = QTimer(self, singleShot=True, interval=150)
        self._dataset_refresh.timeout.connect(self.metrics_pane.refresh_dataset)
        self._restore_layout()
        self.welcome.set_recent(self.recent_datasets())
        self._update_actions()
        _import_engine_now(self._log)
        freeze_long_lived()

    # ================================================================== construction
    def _build_central(self) -> None:
        self.welcome = WelcomePane()
        self.plots = ChannelPlots()
        self.viewer, viewer_problem = self._optional("viewer3d", "SkeletonViewer")
        self.review_splitter = QSplitter(Qt.Vertical)
        self.review_splitter.addWidget(self.plots)
        if self.viewer is not None:
            self.review_splitter.addWidget(self.viewer)
        elif viewer_problem:
            note = QLabel(f"The 3D viewer is not available:\n{viewer_problem}")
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
        self.recognition_view, _ = self._optional("recognition_view", "RecognitionView")
        self.compare_view, _ = self._optional("compare_view", "CompareView")
        for view, title in ((self.recognition_view, "Recognition"), (self.compare_view, "Compare")):
            if view is not None:
                keep_opengl_to_itself(view)
                self.tabs.addTab(view, title)
        self.setCentralWidget(self.tabs)

    def _optional(self, module_name: str, class_name: str):
        if module_name not in self._optional_views:
            return None, None
        return _optional_widget(module_name, class_name, self._log)

    def _dock(self, title: str, widget: QWidget, area, name: str) -> QDockWidget:
        dock = QDockWidget(title, self)
        dock.setObjectName(name)
        dock.setWidget(widget)
        self.addDockWidget(area, dock)
        return dock

    def _build_docks(self) -> None:
        self.tree = TechniqueTree(self.workspace)
        self.flags_pane = FlagsPane()
        self.flags_pane.set_default_companion(lambda channel: self.workspace.default_companion(channel))
        self.parameters_pane = ParametersPane()
        self.notes_pane = ReviewNotesPane()
        self.metrics_pane.set_sources(self.workspace.metric_matrix, self._table1)
        # left column: what to look at (tree) above what to fix (flags, with the review note and the
        # parameters as tabs); the log is a strip at the bottom, so the plots and the 3D view below
        # them get the whole width of the window
        self.tree_dock = self._dock("Techniques", self.tree, Qt.LeftDockWidgetArea, "techniques")
        self.flags_dock = self._dock("Flagged channels", self.flags_pane, Qt.LeftDockWidgetArea, "flags")
        self.notes_dock = self._dock("Review", self.notes_pane, Qt.LeftDockWidgetArea, "review")
        self.parameters_dock = self._dock("Parameters", self.parameters_pane, Qt.LeftDockWidgetArea, "parameters")
        self.tabifyDockWidget(self.flags_dock, self.notes_dock)
        self.tabifyDockWidget(self.notes_dock, self.parameters_dock)
        self.flags_dock.raise_()
        self.log_dock = self._dock("Log", self.log_pane, Qt.BottomDockWidgetArea, "log")
        self.tree.setMinimumWidth(220)
        self.flags_pane.setMinimumWidth(280)

    def _default_dock_sizes(self) -> None:
        """First start (no saved layout): room for the tree and the flags, the rest for the plots."""
        self.resizeDocks([self.tree_dock], [380], Qt.Horizontal)
        self.resizeDocks([self.tree_dock, self.flags_dock], [300, 600], Qt.Vertical)
        self.resizeDocks([self.log_dock], [90], Qt.Vertical)
        if self.viewer is not None:
            height = self.review_splitter.height() or 900
            self.review_splitter.setSizes([int(height * 0.62), int(height * 0.38)])

    def showEvent(self, event):
        super().showEvent(event)
        if not self._layout_restored and not getattr(self, "_sized", False):
            self._sized = True
            QTimer.singleShot(0, self._default_dock_sizes)
            QTimer.singleShot(200, self._default_dock_sizes)  # again once the window manager has sized it

    def _build_status_bar(self) -> None:
        self.progress = QProgressBar()
        self.progress.setMaximumWidth(320)
        self.progress.setTextVisible(True)
        self.progress.setVisible(False)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setVisible(False)
        self.progress_label = QLabel("")
        self._pending_progress = None
        self._progress_timer = QTimer(self, singleShot=True, interval=PROGRESS_INTERVAL_MS)
        self._progress_timer.timeout.connect(self._show_progress)
        bar = self.statusBar()
        bar.addPermanentWidget(self.progress_label)
        bar.addPermanentWidget(self.progress)
        bar.addPermanentWidget(self.cancel_button)

    def _action(self, text: str, slot, shortcut=None, tip: str | None = None) -> QAction:
        action = QAction(text, self)
        if shortcut is not None:
            action.setShortcut(QKeySequence(shortcut))
        if tip:
            action.setStatusTip(tip)
        action.triggered.connect(lambda _checked=False: self._guarded(slot))
        return action

    def _build_actions(self) -> None:
        menu = self.menuBar()
        file_menu = menu.addMenu("&File")
        self.open_action = self._action("&Open folder…", self.open_folder_dialog, QKeySequence.Open)
        self.demo_action = self._action("Open &demo dataset", self.open_demo)
        self.recent_menu = file_menu.addMenu("Open &recent")
        file_menu.insertAction(self.recent_menu.menuAction(), self.open_action)
        file_menu.insertAction(self.recent_menu.menuAction(), self.demo_action)
        file_menu.addSeparator()
        self.save_session_action = self._action("Save session &as…", self.save_session_dialog)
        file_menu.addAction(self.save_session_action)
        file_menu.addSeparator()
        self.export_bvh_action = self._action("&Export templates as BVH…", lambda: self.export_templates_dialog("bvh"), "Ctrl+E")
        self.export_csv_action = self._action("Export templates as CSV…", lambda: self.export_templates_dialog("csv"))
        self.export_report_action = self._action("Export report JSON…", self.export_report_dialog)
        self.export_plots_action = self._action("Export plots as PNG…", lambda: self.export_png_dialog("plots"))
        self.export_heatmap_action = self._action("Export metrics pane as PNG…", lambda: self.export_png_dialog("metrics"))
        self.export_window_action = self._action("Export window as PNG…", lambda: self.export_png_dialog("window"))
        for action in (self.export_bvh_action, self.export_csv_action, self.export_report_action,
                       self.export_plots_action, self.export_heatmap_action, self.export_window_action):  # fmt: skip
            file_menu.addAction(action)
        file_menu.addSeparator()
        file_menu.addAction(self._action("&Quit", self.close, QKeySequence.Quit))

        edit_menu = menu.addMenu("&Edit")
        self.undo_action = self._action("&Undo LCAC edit", self.undo_last, QKeySequence.Undo)
        self.redo_action = self._action("&Redo LCAC edit", self.redo, QKeySequence.Redo)
        edit_menu.addAction(self.undo_action)
        edit_menu.addAction(self.redo_action)

        averaging_menu = menu.addMenu("&Averaging")
        self.average_action = self._action("Average this &group", self.average_current, "Ctrl+R")
        self.average_all_action = self._action("Average &all groups", self.average_all, "Ctrl+Shift+R")
        self.cancel_action = self._action("&Cancel averaging", self.controller.cancel)
        for action in (self.average_action, self.average_all_action, self.cancel_action):
            averaging_menu.addAction(action)

        view_menu = menu.addMenu("&View")
        for dock in (self.tree_dock, self.flags_dock, self.notes_dock, self.parameters_dock, self.log_dock):
            view_menu.addAction(dock.toggleViewAction())

        # playback keys; text fields keep space and arrows for typing (they claim the shortcut)
        QShortcut(QKeySequence(Qt.Key_Space), self, activated=lambda: self._guarded(self.toggle_play))
        QShortcut(QKeySequence(Qt.Key_Left), self, activated=lambda: self._guarded(lambda: self.step(-1)))
        QShortcut(QKeySequence(Qt.Key_Right), self, activated=lambda: self._guarded(lambda: self.step(1)))
        self._fill_recent_menu()

    def _connect(self) -> None:
        self.welcome.openFolderRequested.connect(lambda: self._guarded(self.open_folder_dialog))
        self.welcome.openDemoRequested.connect(lambda: self._guarded(self.open_demo))
        self.welcome.openPathRequested.connect(lambda path: self._guarded(lambda: self.open_dataset(path)))
        self.tree.groupActivated.connect(lambda group: self._guarded(lambda: self.select_group(group)))
        self.plots.channelSelected.connect(lambda channel: self._guarded(lambda: self.workspace.select_channel(channel)))
        self.plots.frameChanged.connect(self._plots_frame_changed)
        self.flags_pane.channelSelected.connect(lambda channel: self._guarded(lambda: self.workspace.select_channel(channel)))
        self.flags_pane.flagRequested.connect(lambda channels, flag: self._guarded(lambda: self.set_flags(channels, flag)))
        self.flags_pane.lcacRequested.connect(
            lambda channels, companion, targets, window: self._guarded(
                lambda: self.apply_lcac(channels, companion=companion or None, targets=targets, median_window=window)
            )
        )
        self.flags_pane.undoRequested.connect(lambda index: self._guarded(lambda: self.undo_edit(self.workspace.edits()[index])))
        self.flags_pane.redoRequested.connect(lambda: self._guarded(self.redo))
        self.parameters_pane.parametersApplied.connect(lambda p: self._guarded(lambda: self.workspace.set_parameters(p)))
        self.parameters_pane.rerunRequested.connect(
            lambda every: self._guarded(self.average_all if every else self.average_current)
        )
        self.notes_pane.statusChosen.connect(lambda status: self._guarded(lambda: self.workspace.set_status(status)))
        self.notes_pane.noteEdited.connect(lambda text: self._guarded(lambda: self.workspace.set_note(text)))
        self.metrics_pane.cellActivated.connect(lambda group, channel: self._guarded(lambda: self.open_cell(group, channel)))
        self.metrics_pane.averageAllRequested.connect(lambda: self._guarded(self.average_all))
        self.controller.busy_changed.connect(self._busy_changed)
        self.controller.progress.connect(self._progress)
        self.controller.queue_changed.connect(self._queue_changed)
        self.controller.group_failed.connect(self._group_failed)
        self.cancel_button.clicked.connect(self.controller.cancel)
        if self.viewer is not None:
            self.viewer.frameChanged.connect(self._viewer_frame_changed)
            self.viewer.sceneReady.connect(lambda: self._guarded(self._viewer_scene_ready))

    # ================================================================== guarded commands
    def _guarded(self, command):
        try:
            return command()
        except MocapInputError as exc:
            self.show_message(exc.describe())
        except Exception as exc:  # noqa: BLE001 - a bug must not take the expert's work down
            self._log(traceback.format_exc().rstrip(), "debug")
            self.show_message(f"Unexpected error: {describe_exception(exc)}")
        return None

    def show_message(self, text: str, level: str = "error") -> None:
        self.last_message = text
        self._log(text, level)
        self.statusBar().showMessage(text, 10000)
        if not self.quiet:
            box = QMessageBox(QMessageBox.Warning if level == "error" else QMessageBox.Information, WINDOW_TITLE, text, parent=self)
            box.setAttribute(Qt.WA_DeleteOnClose)
            box.open()  # not modal to the application: the window stays usable

    def _log(self, message: str, level: str = "info") -> None:
        self.log_pane.add(level, message)

    # ================================================================== dataset
    def open_dataset(self, path: str | Path) -> None:
        path = Path(path).expanduser()
        if not path.is_dir():
            raise MocapInputError("not a folder", path)
        self.notes_pane.flush()
        self.controller.cancel()
        self.workspace.open_dataset(path)

    def open_demo(self) -> None:
        from ..core.demo_data import ensure_demo_dataset

        self.open_dataset(ensure_demo_dataset())

    def open_folder_dialog(self) -> None:
        start = self.recent_datasets()[0] if self.recent_datasets() else str(Path.home())
        folder = QFileDialog.getExistingDirectory(self, "Open a dataset folder", start)
        if folder:
            self.open_dataset(folder)

    def recent_datasets(self) -> list[str]:
        value = self.settings.value("recent", [])
        if isinstance(value, str):
            value = [value]
        return [str(v) for v in (value or [])]

    def _remember_dataset(self, path: Path) -> None:
        resolved = str(Path(path).resolve())
        recent = [resolved] + [p for p in self.recent_datasets() if p != resolved]
        self.settings.setValue("recent", recent[:MAX_RECENT])
        self.settings.sync()
        self.welcome.set_recent(self.recent_datasets())
        self._fill_recent_menu()

    def _fill_recent_menu(self) -> None:
        self.recent_menu.clear()
        for path in self.recent_datasets():
            action = self.recent_menu.addAction(path)
            action.triggered.connect(lambda _checked=False, p=path: self._guarded(lambda: self.open_dataset(p)))
        self.recent_menu.setEnabled(bool(self.recent_datasets()))

    def dragEnterEvent(self, event):
        if self._dropped_folder(event) is not None:
            event.acceptProposedAction()
        else:
            event.ignore()

    def dropEvent(self, event):
        folder = self._dropped_folder(event)
        if folder is not None:
            event.acceptProposedAction()
            self._guarded(lambda: self.open_dataset(folder))

    @staticmethod
    def _dropped_folder(event) -> Path | None:
        mime = event.mimeData()
        if not mime.hasUrls():
            return None
        for url in mime.urls():
            if url.isLocalFile() and Path(url.toLocalFile()).is_dir():
                return Path(url.toLocalFile())
        return None

    # ================================================================== selection
    def select_group(self, group: str) -> None:
        self.notes_pane.flush()
        self.workspace.select_group(group)
        if (
            self.auto_average
            and self.workspace.group_state(group) is GroupState.NOT_AVERAGED
            and len(self.workspace.group(group).recordings) >= 2
        ):
            self.controller.request([group])

    def open_cell(self, group: str, channel: str) -> None:
        self.tabs.setCurrentWidget(self.stack)
        self.select_group(group)
        self.tree.select_group(group)
        self.workspace.select_channel(channel)
        self.plots.show_channel(channel)

    # ================================================================== averaging
    def average_current(self) -> None:
        group = self.workspace.current_group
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

    def _busy_changed(self, busy: bool) -> None:
        self.progress.setVisible(busy)
        self.cancel_button.setVisible(busy)
        if not busy:
            self.progress_label.setText("")
        self._update_actions()

    def _progress(self, group: str, done: int, total: int, message: str) -> None:
        # with the 3D view's OpenGL widget in the window every repaint composes the whole window
        # (tens of ms under Mesa), so the bar moves at most a few times a second
        self._pending_progress = (group, done, total, message)
        if not self._progress_timer.isActive():
            self._progress_timer.start()

    def _show_progress(self) -> None:
        if self._pending_progress is None:
            return
        group, done, total, message = self._pending_progress
        self._pending_progress = None
        self.progress.setMaximum(max(total, 1))
        self.progress.setValue(done)
        self.progress.setFormat(f"{group}: %p%")
        self.progress.setToolTip(message)

    def _queue_changed(self, done: int, total: int) -> None:
        running = self.controller.running_group
        text = f"averaging {running}" if running else ""
        if total > 1:
            text += f"  (group {min(done + 1, total)} of {total})"
        self.progress_label.setText(text)

    def _group_failed(self, group: str, message: str) -> None:
        self.show_message(f"{group}: {message}")

    # ================================================================== review commands
    def set_flags(self, channels: list[str], choice: str) -> None:
        """choice: "flag", "unflag" or "automatic" (forget the manual choice)."""
        flagged = {"flag": True, "unflag": False, "automatic": None}[choice]
        for channel in channels:
            self.workspace.set_manual_flag(channel, flagged)

    def apply_lcac(self, channels, *, companion=None, targets=("la", "na"), median_window=None):
        edits = self.workspace.apply_lcac(channels, companion=companion, targets=targets, median_window=median_window)
        self.statusBar().showMessage(f"LCAC applied to {', '.join(e.channel for e in edits)}", 5000)
        return edits

    def undo_edit(self, edit) -> None:
        self.workspace.undo_edit(edit)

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

    # ================================================================== playback
    def toggle_play(self) -> None:
        if self.viewer is not None and self._viewer_ready():
            self.viewer.toggle_play()

    def step(self, frames: int) -> None:
        if self.viewer is not None and self._viewer_ready():
            self.viewer.step(frames)
        else:
            self._set_frame(self._frame + frames)

    def _viewer_ready(self) -> bool:
        try:
            return bool(self.viewer.available()) and self._shown_result is not None and self._viewer_in_step()
        except Exception:  # noqa: BLE001
            return False

    def _set_frame(self, frame: int) -> None:
        result = self._shown_result
        if result is None:
            return
        self._frame = max(0, min(result.frames - 1, int(frame)))
        self.plots.set_frame(self._frame)
        if self._viewer_in_step() and self.viewer.frame() != self._frame:
            self.viewer.set_frame(self._frame)

    def _plots_frame_changed(self, frame: int) -> None:
        self._frame = frame
        if self._viewer_in_step():
            self._guarded(lambda: self.viewer.set_frame(frame))

    def _viewer_frame_changed(self, frame: int) -> None:
        if not self._viewer_in_step():
            return  # the viewer is still on the previous group
        self._frame = frame
        self.plots.set_frame(frame)

    # ================================================================== workspace events
    def _on_event(self, event: str, **data) -> None:
        handler = {
            events.DATASET_OPENED: self._dataset_opened,
            events.GROUP_CHANGED: self._group_changed,
            events.CURRENT_GROUP: self._current_group_changed,
            events.CURRENT_CHANNEL: self._current_channel_changed,
            events.PARAMETERS_CHANGED: self._parameters_changed,
            events.REVIEW_CHANGED: self._review_changed,
            events.LOG: lambda level, message: self._log(message, level),
            events.SESSION_SAVED: lambda path: self.statusBar().showMessage(f"session saved to {path}", 3000),
        }.get(event)
        if handler is not None:
            handler(**data)

    def _dataset_opened(self, dataset) -> None:
        self._shown_result = None
        self.tree.rebuild()
        self.stack.setCurrentWidget(self.review_splitter)
        self.setWindowTitle(f"{WINDOW_TITLE} — {dataset.root}")
        self.parameters_pane.set_parameters(self.workspace.parameters)
        self._remember_dataset(dataset.root)
        self._show_current_group()
        self._dataset_refresh.start()
        for view in (self.recognition_view, self.compare_view):
            if view is not None:
                self._guarded(lambda v=view: v.set_dataset_root(dataset.root))
        if self.workspace.current_group is None and dataset.groups:
            self.tree.select_group(dataset.groups[0].path)
            self.select_group(dataset.groups[0].path)
        elif self.workspace.current_group is not None:
            self.select_group(self.workspace.current_group)

    def _group_changed(self, group: str) -> None:
        self.tree.update_group(group)
        if group == self.workspace.current_group:
            self._show_current_group()
        self._dataset_refresh.start()
        self._update_stale()
        self._update_actions()

    def _current_group_changed(self, group: str | None) -> None:
        if group is not None:
            self.tree.select_group(group)
        self._show_current_group()
        self._update_stale()

    def _current_channel_changed(self, channel: str | None) -> None:
        if channel is not None:
            self.plots.show_channel(channel)
        self.flags_pane.set_current_channel(channel)

    def _parameters_changed(self, parameters) -> None:
        self.parameters_pane.set_parameters(parameters)
        self.flags_pane.median_window.setValue(parameters.median_window)

    def _review_changed(self, group: str) -> None:
        self.tree.update_group(group)
        if group == self.workspace.current_group:
            self.notes_pane.set_review(group, self.workspace.status(group), self.workspace.note(group))

    def _show_current_group(self) -> None:
        """Bring every pane to the current group's result (or its stale one)."""
        workspace = self.workspace
        group = workspace.current_group
        result = workspace.latest_result(group) if group else None
        if result is not self._shown_result:
            self._shown_result = result
            self.plots.set_result(result, workspace.current_channel)
            if result is not None:
                self._frame = min(self._frame, result.frames - 1)
                self.plots.set_frame(self._frame)
            if self.viewer is not None:
                # building the 3D scene takes a while: let the plots appear first
                QTimer.singleShot(0, lambda r=result: self._show_in_viewer(r))
        else:
            self.plots.refresh()
            if self.viewer is not None and result is not None:
                self._guarded(self.viewer.refresh_templates)
        if result is not None and self.plots.channel() != workspace.current_channel:
            # the channel shown becomes the current one (the group lacked the old one)
            workspace.current_channel = self.plots.channel()
        self.flags_pane.set_result(result, workspace.can_redo(group) if group else False)
        self.flags_pane.set_current_channel(self.plots.channel())
        self.metrics_pane.set_result(result)
        if group is not None and workspace.session is not None:
            self.notes_pane.set_review(group, workspace.status(group), workspace.note(group))
        else:
            self.notes_pane.set_review(None, "", "")
        self._update_actions()

    def _show_in_viewer(self, result) -> None:
        if result is not self._shown_result or self.viewer is None:
            return  # another group was chosen meanwhile
        # the scene is made off the GUI thread's critical path; _viewer_scene_ready follows
        self._guarded(lambda: self.viewer.show_result(result))

    def _viewer_scene_ready(self) -> None:
        self._viewer_result = self.viewer.result
        if self._viewer_result is not None and self._viewer_in_step():
            self._set_frame(self._frame)

    def _viewer_in_step(self) -> bool:
        """The viewer shows the plots' result (its scene is built a moment after the plots)."""
        return self.viewer is not None and self._viewer_result is self._shown_result

    def _update_stale(self) -> None:
        if self.workspace.dataset is None:
            return
        states = [self.workspace.group_state(g) for g in self.workspace.group_paths()]
        current = self.workspace.current_group
        self.parameters_pane.show_stale(
            sum(s is GroupState.STALE for s in states),
            current is not None and self.workspace.group_state(current) is GroupState.STALE,
        )

    def _update_actions(self) -> None:
        has_dataset = self.workspace.dataset is not None
        has_result = self.workspace.result() is not None
        for action in (self.export_bvh_action, self.export_csv_action, self.export_report_action):
            action.setEnabled(has_result)
        self.export_plots_action.setEnabled(self._shown_result is not None)
        self.average_action.setEnabled(has_dataset and self.workspace.current_group is not None)
        self.average_all_action.setEnabled(has_dataset)
        self.cancel_action.setEnabled(self.controller.busy)
        self.save_session_action.setEnabled(has_dataset)
        self.undo_action.setEnabled(has_result and self.workspace.can_undo())
        self.redo_action.setEnabled(has_result and self.workspace.can_redo())

    def _table1(self):
        return self.workspace.table1()

    # ================================================================== export and sessions
    def export_templates(self, folder: str | Path, fmt: str) -> list[Path]:
        group = self.workspace.current_group
        target = Path(folder) / ("" if group in (None, ".") else group)
        written = self.workspace.export_templates(target, fmt)
        self.statusBar().showMessage(f"wrote {len(written)} template(s) to {target}", 6000)
        return written

    def export_templates_dialog(self, fmt: str) -> None:
        if self.workspace.result() is None:
            raise MocapInputError("average the group before exporting its templates")
        folder = QFileDialog.getExistingDirectory(self, f"Export the templates as {fmt.upper()} into")
        if folder:
            self.export_templates(folder, fmt)

    def export_report_dialog(self) -> None:
        if self.workspace.result() is None:
            raise MocapInputError("average the group before exporting its report")
        name = (self.workspace.current_group or "group").replace("/", "_") + "_report.json"
        path, _ = QFileDialog.getSaveFileName(self, "Export the report", name, "JSON (*.json)")
        if path:
            self.workspace.export_report(path)

    def export_png(self, what: str, path: str | Path) -> Path:
        if what == "plots":
            self.plots.save_png(path)
        elif what == "metrics":
            save_widget_png(self.metrics_pane, path)
        else:
            save_window_png(self, path)
        self._log(f"wrote {path}")
        return Path(path)

    def export_png_dialog(self, what: str) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Save as PNG", f"{what}.png", "PNG image (*.png)")
        if path:
            self.export_png(what, path)

    def save_session_dialog(self) -> None:
        session = self.workspace.session
        if session is None:
            raise MocapInputError("open a dataset first")
        path, _ = QFileDialog.getSaveFileName(self, "Save the review session", str(session.path or ""), "Session (*.json)")
        if path:
            self.workspace.save_session(path)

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
        self.save_layout()
        if self.workspace.session is not None:
            self._guarded(self.workspace.save_session)
        if self.viewer is not None:
            self._guarded(self.viewer.shutdown)
        for view in (self.recognition_view, self.compare_view):
            # their worker threads must stop before the widgets go, or Qt aborts the process
            if view is not None and hasattr(view, "shutdown"):
                self._guarded(view.shutdown)
        self.controller.shutdown()
        self._unsubscribe()
        super().closeEvent(event)


def save_window_png(window: QWidget, path: str | Path) -> Path:
    """The window as on screen; the screen grab includes the OpenGL 3D view, which a widget grab
    leaves black. Without a real screen (offscreen platform) the widget grab is used."""
    from ..core.atomic import atomic_write_bytes
    from .export_image import widget_png_bytes

    QApplication.processEvents()
    screen = window.screen()
    pixmap = screen.grabWindow(window.winId()) if screen is not None else None
    if pixmap is None or pixmap.isNull() or QApplication.platformName() in ("offscreen", "minimal"):
        data = widget_png_bytes(window)
    else:
        from PySide6.QtCore import QBuffer, QByteArray, QIODevice

        array = QByteArray()
        buffer = QBuffer(array)
        buffer.open(QIODevice.WriteOnly)
        pixmap.save(buffer, "PNG")
        buffer.close()
        data = bytes(array)
    atomic_write_bytes(path, data)
    return Path(path)

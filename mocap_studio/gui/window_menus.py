"""The main window's menus, actions and keys; every action runs its command through
``window.guarded``, so a user's mistake ends as a message, never as a crash."""

from __future__ import annotations

from types import SimpleNamespace

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction, QKeySequence, QShortcut


def _action(window, text: str, slot, shortcut=None) -> QAction:
    action = QAction(text, window)
    if shortcut is not None:
        action.setShortcut(QKeySequence(shortcut))
    action.triggered.connect(lambda _checked=False: window.guarded(slot))
    return action


def build_menus(window) -> SimpleNamespace:
    """File, Edit, Averaging and View menus and the playback keys; the actions by name."""
    exports, menu = window.exports, window.menuBar()
    a = SimpleNamespace()
    file_menu = menu.addMenu("&File")
    a.open = _action(window, "&Open folder…", window.open_folder_dialog, QKeySequence.Open)
    a.demo = _action(window, "Open &demo dataset", window.open_demo)
    a.recent_menu = file_menu.addMenu("Open &recent")
    file_menu.insertAction(a.recent_menu.menuAction(), a.open)
    file_menu.insertAction(a.recent_menu.menuAction(), a.demo)
    file_menu.addSeparator()
    a.save_session = _action(window, "Save session &as…", exports.ask_session)
    file_menu.addAction(a.save_session)
    file_menu.addSeparator()
    a.export_bvh = _action(window, "&Export templates as BVH…", lambda: exports.ask_templates("bvh"), "Ctrl+E")
    a.export_csv = _action(window, "Export templates as CSV…", lambda: exports.ask_templates("csv"))
    a.export_report = _action(window, "Export report JSON…", exports.ask_report)
    a.export_plots = _action(window, "Export plots as PNG…", lambda: exports.ask_png("plots"))
    a.export_metrics = _action(window, "Export metrics pane as PNG…", lambda: exports.ask_png("metrics"))
    a.export_window = _action(window, "Export window as PNG…", lambda: exports.ask_png("window"))
    for action in (a.export_bvh, a.export_csv, a.export_report, a.export_plots, a.export_metrics, a.export_window):
        file_menu.addAction(action)
    file_menu.addSeparator()
    file_menu.addAction(_action(window, "&Quit", window.close, QKeySequence.Quit))

    edit_menu = menu.addMenu("&Edit")
    a.undo = _action(window, "&Undo LCAC edit", window.undo_last, QKeySequence.Undo)
    a.redo = _action(window, "&Redo LCAC edit", window.redo, QKeySequence.Redo)
    edit_menu.addAction(a.undo)
    edit_menu.addAction(a.redo)

    averaging_menu = menu.addMenu("&Averaging")
    a.average = _action(window, "Average this &group", window.average_current, "Ctrl+R")
    a.average_all = _action(window, "Average &all groups", window.average_all, "Ctrl+Shift+R")
    a.cancel = _action(window, "&Cancel averaging", window.controller.cancel)
    for action in (a.average, a.average_all, a.cancel):
        averaging_menu.addAction(action)

    view_menu = menu.addMenu("&View")
    for dock in (window.tree_dock, window.flags_dock, window.notes_dock, window.parameters_dock, window.log_dock):
        view_menu.addAction(dock.toggleViewAction())

    # playback keys; text fields keep space and arrows for typing (they claim the shortcut)
    QShortcut(QKeySequence(Qt.Key_Space), window, activated=lambda: window.guarded(window.toggle_play))
    QShortcut(QKeySequence(Qt.Key_Left), window, activated=lambda: window.guarded(lambda: window.step(-1)))
    QShortcut(QKeySequence(Qt.Key_Right), window, activated=lambda: window.guarded(lambda: window.step(1)))
    return a


def fill_recent_menu(window, actions: SimpleNamespace, paths: list[str]) -> None:
    menu = actions.recent_menu
    menu.clear()
    for path in paths:
        action = menu.addAction(path)
        action.triggered.connect(lambda _checked=False, p=path: window.guarded(lambda: window.open_dataset(p)))
    menu.setEnabled(bool(paths))

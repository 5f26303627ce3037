"""The main window's menus, actions and keys; every action runs its command through
``window.guarded``, so a user's mistake ends as a message, never as a crash."""

from __future__ import annotations

from types import SimpleNamespace

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction, QKeySequence, QShortcut
from PySide6.QtWidgets import QMessageBox

from .. import __version__
from ..review.session import ReviewStatus
from .review_commands import STATUS_KEYS


def _action(window, text: str, slot, shortcut=None) -> QAction:
    action = QAction(text, window)
    if shortcut is not None:
        action.setShortcut(QKeySequence(shortcut))
    action.triggered.connect(lambda _checked=False: window.guarded(slot))
    return action


def build_menus(window) -> SimpleNamespace:
    """File, Edit, Review, Averaging, View and Help menus and the playback keys; the actions by name."""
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
    a.print_report = _action(window, "&Print review report (HTML, PDF)…", exports.ask_review_report, "Ctrl+P")
    for action in (
        a.export_bvh,
        a.export_csv,
        a.export_report,
        a.print_report,
        a.export_plots,
        a.export_metrics,
        a.export_window,
    ):
        file_menu.addAction(action)
    file_menu.addSeparator()
    file_menu.addAction(_action(window, "&Quit", window.close, QKeySequence.Quit))

    edit_menu = menu.addMenu("&Edit")
    a.undo = _action(window, "&Undo edit", window.undo_last, QKeySequence.Undo)
    a.redo = _action(window, "&Redo edit", window.redo, QKeySequence.Redo)
    edit_menu.addAction(a.undo)
    edit_menu.addAction(a.redo)

    _review_menu(window, menu.addMenu("&Review"), a)

    averaging_menu = menu.addMenu("&Averaging")
    a.average = _action(window, "Average this &group", window.average_current, "Ctrl+R")
    a.average_all = _action(window, "Average &all groups", window.average_all, "Ctrl+Shift+R")
    a.cancel = _action(window, "&Cancel averaging", window.controller.cancel)
    for action in (a.average, a.average_all, a.cancel):
        averaging_menu.addAction(action)

    view_menu = menu.addMenu("&View")
    for dock in (window.tree_dock, window.flags_dock, window.notes_dock, window.parameters_dock, window.log_dock):
        view_menu.addAction(dock.toggleViewAction())

    help_menu = menu.addMenu("&Help")
    a.shortcuts = _action(window, "&Keyboard shortcuts", lambda: show_shortcuts(window), QKeySequence.HelpContents)
    a.about = _action(window, "&About MoCap Studio", lambda: show_about(window))
    help_menu.addAction(a.shortcuts)
    help_menu.addAction(a.about)

    # playback keys; text fields keep space and arrows for typing (they claim the shortcut)
    QShortcut(QKeySequence(Qt.Key_Space), window, activated=lambda: window.guarded(window.toggle_play))
    QShortcut(QKeySequence(Qt.Key_Left), window, activated=lambda: window.guarded(lambda: window.step(-1)))
    QShortcut(QKeySequence(Qt.Key_Right), window, activated=lambda: window.guarded(lambda: window.step(1)))
    return a


def _review_menu(window, review_menu, a: SimpleNamespace) -> None:
    """The triage keys: single letters, which text fields keep for typing (they claim them first)."""
    commands = window.review_commands
    a.next_flag = _action(window, "&Next flagged channel", lambda: commands.next_flagged(1), "N")
    a.previous_flag = _action(window, "&Previous flagged channel", lambda: commands.next_flagged(-1), "Shift+N")
    a.resolve = _action(window, "Mark the flag &resolved / open again", commands.toggle_resolved, "R")
    for action in (a.next_flag, a.previous_flag, a.resolve):
        review_menu.addAction(action)
    review_menu.addSeparator()
    a.status = {}
    for status in ReviewStatus:
        a.status[status] = _action(
            window, f"Mark the group “{status}”", lambda s=status: commands.set_status(s), STATUS_KEYS[status]
        )
        review_menu.addAction(a.status[status])
    review_menu.addSeparator()
    a.solo = _action(window, "&Solo the recording in focus", commands.toggle_solo, "S")
    a.unfocus = _action(window, "&Clear the recording in focus", lambda: window.view.focus_recording(None), "Escape")
    review_menu.addAction(a.solo)
    review_menu.addAction(a.unfocus)


PLAYBACK_KEYS = (("Space", "play / pause the 3D view"), ("← / →", "previous / next frame"))


def shortcut_rows(window) -> list[tuple[str, str]]:
    """(keys, what they do) of every menu action with a shortcut, then the playback keys."""
    rows = []
    for menu_action in window.menuBar().actions():
        for action in menu_action.menu().actions():
            if not action.shortcut().isEmpty():
                rows.append((action.shortcut().toString(QKeySequence.NativeText), action.text().replace("&", "")))
    return rows + list(PLAYBACK_KEYS)


def show_shortcuts(window) -> None:
    table = "".join(
        f"<tr><td><b>{keys}</b>&nbsp;&nbsp;</td><td>{what}</td></tr>" for keys, what in shortcut_rows(window)
    )
    _information(window, "Keyboard shortcuts", f"<table>{table}</table>")


def show_about(window) -> None:
    _information(
        window,
        "About MoCap Studio",
        (
            f"<h3>MoCap Studio {__version__}</h3>"
            "<p>Averages repeated motion-capture recordings of a technique into full-body templates — "
            "LA (Kalman local-level averaging), NA (DTW barycenter averaging) and LCAC (last-chance angle "
            "correction) — to review in 3D, compare and recognise.</p>"
            "<p>Recording colours: Paul Tol's muted scheme and black; methods: Okabe–Ito.</p>"
        ),
    )


def _information(window, title: str, html: str) -> None:
    window.last_message = title
    if window.quiet:
        return
    box = QMessageBox(QMessageBox.Information, title, html, parent=window)
    box.setTextFormat(Qt.RichText)
    box.setAttribute(Qt.WA_DeleteOnClose)
    box.open()


def fill_recent_menu(window, actions: SimpleNamespace, paths: list[str]) -> None:
    menu = actions.recent_menu
    menu.clear()
    for path in paths:
        action = menu.addAction(path)
        action.triggered.connect(lambda _checked=False, p=path: window.guarded(lambda: window.open_dataset(p)))
    menu.setEnabled(bool(paths))

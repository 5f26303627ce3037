"""Video export of the 3D review as a worker job: what is on screen is copied on the GUI thread,
the scene is composed and rendered off screen on the worker, the window stays usable, and the
progress dialog's Cancel stops it without leaving a file."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from PySide6.QtCore import QObject, Qt, Signal
from PySide6.QtWidgets import QFileDialog, QMessageBox, QProgressDialog, QWidget

from ..render.video import DEFAULT_SIZE, render_video
from ..review import scene as scene_model
from .workers import JobRunner


@dataclass(frozen=True)
class VideoRequest:
    """Everything the export needs, copied from the view, so the worker reads nothing else."""

    path: Path
    sources: tuple
    templates: dict
    errors: dict  # method -> (L, J) 3D errors: the deviation colours
    layout: dict  # compose_scene options: arrangement, overlay_templates, shown, profile
    hidden: tuple[str, ...]  # keys of the hidden sources
    camera: object  # a preset, or the orbited camera's position
    deviation: str
    split: bool
    speed: float
    fps: float = 30
    size: tuple[int, int] = DEFAULT_SIZE

    def render(self, progress, cancel) -> int:
        scene = scene_model.compose_scene(self.sources, self.templates, errors=self.errors, **self.layout)
        for key in self.hidden:
            scene.set_visible(key, False)
        return render_video(
            scene,
            self.path,
            speed=self.speed,
            fps=self.fps,
            size=self.size,
            camera=self.camera,
            deviation=self.deviation,
            split=self.split,
            progress=lambda done, total: progress(done, total, ""),
            cancel=cancel,
        )


class VideoExport(QObject):
    """Runs ``VideoRequest``s from ``request_for(path, fps, size)``; ``done`` and ``failed`` say how
    each ended (a message for the user)."""

    done = Signal(str)
    failed = Signal(str)

    def __init__(self, owner: QWidget, request_for):
        super().__init__(owner)
        self._owner, self._request_for = owner, request_for
        self._job: int | None = None
        self._request: VideoRequest | None = None
        self._dialog: QProgressDialog | None = None
        self._announce = False
        self.jobs = JobRunner("video-export", self)
        self.jobs.progress.connect(self._progress)
        self.jobs.finished.connect(self._finished)
        self.jobs.failed.connect(lambda job, message, _details: self._ended(job, message, ok=False))
        self.jobs.cancelled.connect(
            lambda job: self._ended(job, "The video export was cancelled; no file was written.", ok=False)
        )

    @property
    def busy(self) -> bool:
        return self._job is not None

    def ask(self) -> None:
        """The file dialog, then the export; the outcome in a message box."""
        if self.busy:
            return
        path, _ = QFileDialog.getSaveFileName(
            self._owner, "Export video", "review.mp4", "MP4 video (*.mp4);;GIF animation (*.gif)"
        )
        if path:
            self._announce = True
            self.start(path)

    def start(self, path, *, fps: float = 30, size: tuple[int, int] = DEFAULT_SIZE) -> int:
        self._request = self._request_for(Path(path), fps, size)
        self._job = self.jobs.submit(self._request.render)
        self._dialog = QProgressDialog("Rendering video…", "Cancel", 0, 100, self._owner)
        self._dialog.setWindowModality(Qt.WindowModal)
        self._dialog.setMinimumDuration(300)
        self._dialog.canceled.connect(lambda job=self._job: self.jobs.cancel(job))
        return self._job

    def _progress(self, job: int, done: int, total: int, _message: str) -> None:
        if job == self._job and self._dialog is not None:
            self._dialog.setMaximum(total)
            self._dialog.setValue(done)

    def _finished(self, job: int) -> None:
        count = self.jobs.take(job)
        request = self._request
        self._ended(job, f"Wrote {request.path}\n{count} frames at {request.speed:g}× speed.", ok=True)

    def _ended(self, job: int, message: str, ok: bool) -> None:
        if job != self._job:
            return
        self._job = None
        if self._dialog is not None:
            self._dialog.canceled.disconnect()
            self._dialog.close()
            self._dialog.deleteLater()
            self._dialog = None
        if self._announce:
            box = QMessageBox(
                QMessageBox.Information if ok else QMessageBox.Warning, "Export video", message, parent=self._owner
            )
            box.setAttribute(Qt.WA_DeleteOnClose)
            box.open()
        self._announce = False
        (self.done if ok else self.failed).emit(message)

    def shutdown(self) -> None:
        self.jobs.shutdown()

"""The Compare page's model: a student's recording beside a master's template, aligned.

What is compared (two files chosen, or two recordings handed over, e.g. by the Recognition page),
the aligned pair on screen (``recognition.compare_scene.CompareScene``), the viewpoint, the joint
picked in the ranking, what the page says (aligning, or why a pair could not be aligned) and its
``playback``. Aligning (and reading the files) runs in the model's ``Background``; the latest
request wins, and a failed one leaves the pair on screen as it was.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from ..core.bvh import read_bvh
from ..core.recording import Recording
from ..recognition.compare_scene import CompareScene, Viewpoint
from .background import Background, RunNow
from .evented import EventedModel, choose
from .playback import Playback


class CompareSide(StrEnum):
    """The two things compared: the master's template and the student's recording."""

    TEMPLATE = "template"
    RECORDING = "recording"


@dataclass(eq=False)
class CompareModel(EventedModel):
    BY_IDENTITY = ("scene",)
    scene: CompareScene | None = None  # the aligned pair on screen
    template_name: str = ""
    recording_name: str = ""
    method: str = "la"  # the template is drawn in this method's colour
    viewpoint: Viewpoint = Viewpoint.FRONT
    joint: str | None = None  # picked in the ranking: its deviation drawn dashed, its dot larger
    status: str = ""  # "Aligning…", why the last pair could not be aligned, or nothing
    template_file: Path | None = None  # chosen on the page (both chosen: they are compared)
    recording_file: Path | None = None
    folder: Path | None = None  # where the file dialogs start: the open dataset

    def __post_init__(self):
        self.playback = Playback()
        self._background: Background = RunNow()
        self._latest: object | None = None  # the alignment whose answer is shown

    def set_background(self, background: Background) -> None:
        self._background = background

    def open_dataset(self, root: Path | None) -> None:
        self._set("folder", Path(root) if root else None)

    # ----- commands -------------------------------------------------------------------------------
    def choose_file(self, side: CompareSide, path: str | Path) -> None:
        """A file for one side; once both sides have one, they are compared."""
        side = choose(CompareSide, side, "side")
        self._set(f"{side.value}_file", Path(path))
        if self.template_file is not None and self.recording_file is not None:
            self.compare_files(self.template_file, self.recording_file)

    def compare(
        self, template: Recording, recording: Recording, *, template_name=None, recording_name=None, method="la"
    ) -> None:
        """Align the two and show them (``method``: whose colour the template is drawn in)."""
        names = (template_name or template.name, recording_name or recording.name)
        view = self.viewpoint
        self._align(lambda progress, cancel: (CompareScene.build(template, recording, view=view), names, method))

    def compare_files(self, template_path: str | Path, recording_path: str | Path) -> None:
        """As ``compare``, reading the two BVH files in the background too."""
        view = self.viewpoint

        def work(progress, cancel):
            template, recording = read_bvh(template_path), read_bvh(recording_path)
            return CompareScene.build(template, recording, view=view), (template.name, recording.name), "la"

        self._align(work)

    def show(self, scene: CompareScene, *, template_name: str, recording_name: str, method: str = "la") -> None:
        """Show an aligned pair, from its first frame."""
        self.playback.pause()
        scene.set_view(self.viewpoint)
        self._set("status", "")
        self._set("template_name", template_name)
        self._set("recording_name", recording_name)
        self._set("method", method)
        self._set("scene", scene)
        self.playback.set_time_axis(scene.frames, scene.recording.frame_time)
        self.playback.set_frame(0)

    def set_viewpoint(self, viewpoint: Viewpoint) -> None:
        viewpoint = choose(Viewpoint, viewpoint, "viewpoint")
        if self.scene is not None:
            self.scene.set_view(viewpoint)
        self._set("viewpoint", viewpoint)

    def select_joint(self, joint: str | None) -> None:
        self._set("joint", joint)

    # ----- the background work --------------------------------------------------------------------
    def _align(self, work) -> None:
        token = self._latest = object()
        self._set("status", "Aligning…")

        def finished(outcome) -> None:
            if token is self._latest:
                scene, (template_name, recording_name), method = outcome
                self.show(scene, template_name=template_name, recording_name=recording_name, method=method)

        def failed(message: str, _details: str) -> None:
            if token is self._latest:
                self._set("status", message)

        self._background.start(work, finished=finished, failed=failed)

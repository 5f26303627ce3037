"""Off-screen rendering of a review scene to MP4 (imageio-ffmpeg) or GIF.

The video covers the whole shared time axis at the chosen playback speed: it has
duration × fps / speed frames, output frame i showing the recording frame at i/fps · speed s.
The file appears only when complete (written beside the target, then renamed over it).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..core.errors import MocapInputError
from ..review.camera import CameraPreset
from ..review.playback import MAX_SPEED, MIN_SPEED, output_frame_schedule
from ..review.scene import ColourMode, ReviewScene

VIDEO_FORMATS = {".mp4": "FFMPEG", ".gif": "GIF"}
DEFAULT_SIZE = (800, 600)


class VideoCancelled(Exception):
    """The export was stopped; no file was written."""


def parse_size(text: str) -> tuple[int, int]:
    """ "800x600" -> (800, 600), with a message a user can act on."""
    parts = text.lower().replace("×", "x").split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        raise MocapInputError(f"size {text!r} is not WIDTHxHEIGHT, e.g. 800x600") from None
    check_size((width, height))
    return width, height


def check_size(size: tuple[int, int], suffix: str = ".gif") -> None:
    width, height = size
    if not (16 <= width <= 7680 and 16 <= height <= 4320):
        raise MocapInputError(f"size {width}x{height} is outside 16x16 … 7680x4320")
    if suffix == ".mp4" and (width % 2 or height % 2):
        raise MocapInputError(f"size {width}x{height}: MP4 (H.264) needs an even width and height")


def video_format(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in VIDEO_FORMATS:
        raise MocapInputError(f"unknown video format {suffix or '(none)'!r}; use .mp4 or .gif", path)
    return suffix


def render_video(
    scene: ReviewScene,
    out: str | Path,
    *,
    speed: float = 0.25,
    fps: float = 30,
    size: tuple[int, int] = DEFAULT_SIZE,
    camera: CameraPreset | tuple = CameraPreset.FRONT,
    deviation: ColourMode = ColourMode.OFF,
    split: bool = False,
    progress: Callable[[int, int], None] | None = None,
    cancel: Callable[[], bool] | None = None,
) -> int:
    """Render every scheduled frame off screen and encode it; returns the number of frames written.

    ``camera`` is a preset (front, side or top) or a camera position as the viewer holds it
    (position, focal point, view up), so a video can show exactly the view the user orbited to.
    Safe on a worker thread: it draws on a plotter of its own. ``cancel()`` true stops it with
    VideoCancelled and no file.
    """
    import pyvista as pv

    from .offscreen import prefer_headless_gl
    from .scene_renderer import SceneRenderer

    out = Path(out)
    suffix = video_format(out)
    check_size(size, suffix)
    if not MIN_SPEED <= speed <= MAX_SPEED:
        raise MocapInputError(f"speed {speed:g}× is outside {MIN_SPEED:g}× … {MAX_SPEED:g}×")
    if not 1 <= fps <= 120:
        raise MocapInputError(f"fps {fps:g} is outside 1 … 120")
    schedule = output_frame_schedule(scene.frames, scene.frame_time, fps, speed)

    prefer_headless_gl()
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, temp_name = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=f".part{suffix}", dir=out.parent)
    os.close(fd)
    try:
        renderer = SceneRenderer(plotter, scene)
        renderer.set_split(split and sum(t.visible for t in scene.templates) > 1)
        renderer.set_speed_label(speed)
        if isinstance(camera, str):
            renderer.apply_camera(camera)
        else:
            renderer.restore_camera(camera)
        renderer.set_deviation_mode(deviation)
        _encode(renderer, schedule, temp_name, suffix, fps, progress, cancel)
        os.chmod(temp_name, 0o666 & ~_current_umask())  # mkstemp makes it private; a video is a normal file
        os.replace(temp_name, out)
    finally:
        if os.path.exists(temp_name):
            os.unlink(temp_name)
        plotter.close()
    return len(schedule)


def _encode(renderer, schedule, path: str, suffix: str, fps: float, progress, cancel) -> None:
    """Each scheduled frame rendered once (slow speeds repeat frames) and appended to the file."""
    import imageio.v2 as imageio

    if suffix == ".mp4":
        # macro_block_size=1: keep the exact size asked for (even sizes are checked above)
        writer = imageio.get_writer(
            path,
            format="FFMPEG",
            mode="I",
            fps=fps,
            codec="libx264",
            quality=8,
            pixelformat="yuv420p",
            macro_block_size=1,
            ffmpeg_log_level="error",
        )
    else:
        writer = imageio.get_writer(path, format="GIF", mode="I", duration=1000.0 / fps, loop=0)
    plotter = renderer.plotter
    try:
        shown, image = -1, None
        for i, frame in enumerate(schedule):
            if cancel is not None and cancel():
                raise VideoCancelled("the video export was cancelled")
            if frame != shown or image is None:
                renderer.set_frame(int(frame))
                plotter.render()
                image = np.asarray(plotter.screenshot(return_img=True))[:, :, :3].copy()
                shown = frame
            writer.append_data(image)
            if progress is not None:
                progress(i + 1, len(schedule))
    finally:
        writer.close()


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask

"""3D review rendering: 12 skeletons at 800×600 off screen for 200 frames, ours vs the naive way;
and slow-motion playback in the review pane, pictures per second.

Ours: the SceneRenderer builds each skeleton's tube and sphere meshes once and rewrites their
points per frame. Naive: every frame removes the actors and builds new ones (polyline →
tube filter, points → sphere glyphs), as a first pyvista script would.

    python benchmarks/bench_viewer.py [--frames 200] [--size 800x600]

Uses the real mae_geri_left group (10 recordings + LA + NA = 12 skeletons) when ../shared/data
is there, else a synthetic humanoid group of the same size.

    xvfb-run -a python benchmarks/bench_viewer.py --playback [--seconds 6] [--methods la,na]

Plays Bandai Namco's walk group (30 recordings at 30 fps, and the templates of ``--methods``;
LA alone averages in seconds, NA takes minutes for 30 takes) at 0.25× in the review pane
(``SkeletonViewer``, its own timer, on this display's OpenGL) and counts the pictures drawn per
second, each one a new pose: ours draws the fractional playback position (every joint slerped
between two frames), beside the same pane drawing only whole frames, as it did before.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import pyvista as pv

REPO = Path(__file__).resolve().parents[1]
REAL_GROUP = REPO.parent / "shared" / "data" / "shorin_ryu" / "session1" / "mae_geri_left"
WALK_GROUP = REPO.parent / "shared" / "data" / "bandai_namco_1" / "walk"


def load_recordings():
    if REAL_GROUP.is_dir():
        from mocap_studio.core.dataset import load_group

        return load_group(REAL_GROUP).recordings, f"real group {REAL_GROUP.name}"
    sys.path.insert(0, str(REPO / "tests"))
    from support.review_synthetic import synthetic_recordings

    return synthetic_recordings(10, 150), "synthetic group"


def build_scene():
    """10 sources and the LA and NA templates from the engine."""
    from mocap_studio.core.engine import average_group
    from mocap_studio.review.scene import ReviewScene

    recordings, what = load_recordings()
    return ReviewScene.from_result(average_group(recordings)), f"{what}, LA and NA from the engine"


def frames_to_show(scene, count: int) -> list[int]:
    return [i % scene.frames for i in range(count)]


def new_plotter(size, multi_samples: int) -> pv.Plotter:
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    plotter.ren_win.SetMultiSamples(multi_samples)
    return plotter


def first_render(plotter) -> None:
    # pyvista skips Plotter.render() until the window has been shown or captured once
    plotter.screenshot(return_img=True)


def timed_frames(scene, frames, show_frame, plotter) -> tuple[list[float], list[float]]:
    """Wall and CPU (all threads of this process) seconds per frame, the GPU work finished."""
    wall, cpu = [], []
    for frame in frames_to_show(scene, frames):
        w0, c0 = time.perf_counter(), time.process_time()
        show_frame(frame)
        plotter.render()
        plotter.ren_win.WaitForCompletion()
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    return wall, cpu


def bench_ours(scene, size, frames, multi_samples: int):
    from mocap_studio.render.scene_renderer import SceneRenderer

    plotter = new_plotter(size, multi_samples)
    renderer = SceneRenderer(plotter, scene)
    renderer.apply_camera("front")
    first_render(plotter)
    out = timed_frames(scene, frames, renderer.set_frame, plotter)
    plotter.close()
    return out


def bench_naive(scene, size, frames, multi_samples: int):
    from mocap_studio.render.scene_renderer import SceneRenderer
    from mocap_studio.render.skeleton_actors import skeleton_color

    plotter = new_plotter(size, multi_samples)
    furniture = SceneRenderer(plotter, scene)  # the same floor, labels, legend and camera
    furniture.apply_camera("front")
    for actors in furniture.skeletons.values():
        for actor in {id(a): a for a in (actors.bones_actor, actors.joints_actor)}.values():
            actor.SetVisibility(False)
    height = furniture.size
    sphere = pv.Sphere(radius=1.0, theta_resolution=10, phi_resolution=10)
    previous = []

    def show_frame(frame):
        nonlocal previous
        for actor in previous:
            plotter.remove_actor(actor, render=False)
        previous = []
        for skeleton in scene.skeletons:
            points = skeleton.positions(frame)
            bones = skeleton.pose.bones
            template = skeleton.is_template
            lines = pv.PolyData(points, lines=np.column_stack([np.full(len(bones), 2), bones]).ravel())
            tubes = lines.tube(radius=height * (0.016 if template else 0.008), n_sides=12 if template else 8)
            ball = sphere.scale(height * (0.026 if template else 0.013), inplace=False)
            joints = pv.PolyData(points).glyph(geom=ball, scale=False, orient=False)
            opacity = 1.0 if template else 0.5
            for mesh in (tubes, joints):
                previous.append(
                    plotter.add_mesh(
                        mesh, color=skeleton_color(skeleton), opacity=opacity, smooth_shading=True, reset_camera=False
                    )
                )

    first_render(plotter)
    out = timed_frames(scene, frames, show_frame, plotter)
    plotter.close()
    return out


def opengl_renderer() -> str:
    plotter = pv.Plotter(off_screen=True, window_size=[64, 64])
    first_render(plotter)
    report = plotter.ren_win.ReportCapabilities()
    plotter.close()
    for line in report.splitlines():
        if "renderer string" in line:
            return line.split(":", 1)[1].strip()
    return "unknown"


def play_in_the_pane(result, size, seconds: float, whole_frames: bool) -> tuple[float, float, float]:
    """(pictures per second, distinct poses per second, CPU ms of this process, all its threads
    and llvmpipe's included, per picture) of the review pane playing ``result`` at 0.25×."""
    from PySide6.QtWidgets import QApplication

    from mocap_studio.gui.smoke_test import pump
    from mocap_studio.gui.viewer3d import SkeletonViewer

    viewer = SkeletonViewer()
    viewer.resize(*size)
    viewer.show()
    pump(0.3)
    viewer.set_result(result)
    if whole_frames:  # the pane as it was: it drew when the whole frame changed
        viewer.playback.events.position.disconnect(viewer._show_position)
        viewer.playback.events.frame.connect(lambda frame: (viewer.renderer.set_frame(frame), viewer._render()))
    pictures, poses = [0], set()
    render = viewer._plotter.render

    def counted_render():
        pictures[0] += 1
        poses.add(round(viewer.renderer.position, 6))
        render()

    viewer._plotter.render = counted_render
    viewer.playback.set_speed(0.25)
    pump(0.5)
    pictures[0] = 0
    poses.clear()
    viewer.playback.play()
    start, cpu = time.perf_counter(), time.process_time()
    pump(seconds)
    elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
    viewer.playback.pause()
    viewer.close()
    QApplication.processEvents()
    return pictures[0] / elapsed, len(poses) / elapsed, 1000 * cpu / max(pictures[0], 1)


def bench_playback(args) -> int:
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.parameters import AveragingParameters
    from mocap_studio.gui.app import application

    if not WALK_GROUP.is_dir():
        print(f"{WALK_GROUP} is not here: no playback benchmark")
        return 0
    application()
    size = tuple(int(v) for v in args.size.split("x"))
    t0 = time.perf_counter()
    result = average_group(load_group(WALK_GROUP), AveragingParameters(methods=tuple(args.methods.split(","))))
    print(
        f"walk: {len(result.sources)} recordings, {result.frames} frames at {1 / result.frame_time:.0f} fps, "
        f"templates {', '.join(result.methods)} (averaged in {time.perf_counter() - t0:.1f} s); pane {size[0]}x{size[1]}, 0.25×"
    )
    print(f"OpenGL: {opengl_renderer()}")
    slerped, slerped_poses, slerped_cpu = play_in_the_pane(result, size, args.seconds, whole_frames=False)
    frames, frame_poses, frame_cpu = play_in_the_pane(result, size, args.seconds, whole_frames=True)
    print(
        f"ours, slerped between frames   {slerped:6.1f} pictures/s, {slerped_poses:6.1f} new poses/s, {slerped_cpu:5.1f} ms CPU per picture"
    )
    print(
        f"whole frames only (before)     {frames:6.1f} pictures/s, {frame_poses:6.1f} new poses/s, {frame_cpu:5.1f} ms CPU per picture"
    )
    print(f"ours / before: {slerped_poses / max(frame_poses, 1e-9):.1f}x new poses per second")
    print(
        f"target ≥ 24 pictures/s: {'met' if slerped_poses >= 24 else 'NOT met'} at {slerped_poses:.1f}; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    )
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--size", default="800x600")
    parser.add_argument(
        "--naive-frames", type=int, default=60, help="the naive way is slow: fewer frames give the same median"
    )
    parser.add_argument(
        "--playback", action="store_true", help="slow-motion playback of Bandai's walk in the review pane"
    )
    parser.add_argument("--seconds", type=float, default=6.0, help="how long each playback runs")
    parser.add_argument("--methods", default="la", help="the walk's templates (la,na: NA of 30 takes takes minutes)")
    args = parser.parse_args(argv)
    if args.playback:
        return bench_playback(args)
    size = tuple(int(v) for v in args.size.split("x"))

    scene, what = build_scene()
    print(
        f"{what}: {len(scene.skeletons)} skeletons, {scene.frames} frames on the time axis, {size[0]}x{size[1]}, {args.frames} frames rendered ({min(args.frames, args.naive_frames)} the naive way)"
    )
    print(f"OpenGL: {opengl_renderer()}")
    runs = {
        "ours, no MSAA (the viewer on a software GL)": bench_ours(scene, size, args.frames, 0),
        "ours, 4× MSAA (video export)": bench_ours(scene, size, args.frames, 4),
        "naive, no MSAA (new meshes + actors per frame)": bench_naive(
            scene, size, min(args.frames, args.naive_frames), 0
        ),
    }
    medians = {}
    for name, (wall, cpu) in runs.items():
        medians[name] = (1000 * statistics.median(wall), 1000 * statistics.median(cpu))
        print(f"{name:48s} median wall {medians[name][0]:7.2f} ms/frame   cpu {medians[name][1]:7.2f} ms/frame")
    ours, naive = (
        medians["ours, no MSAA (the viewer on a software GL)"],
        medians["naive, no MSAA (new meshes + actors per frame)"],
    )
    print(f"naive / ours: wall {naive[0] / ours[0]:.1f}x, cpu {naive[1] / ours[1]:.1f}x")
    print(
        f"target ≤ 33 ms/frame (wall): {'met' if ours[0] <= 33 else 'NOT met'} at {ours[0]:.1f} ms; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

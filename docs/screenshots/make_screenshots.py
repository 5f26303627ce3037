"""Regenerate the README screenshots of the review workspace (run under Xvfb):

    xvfb-run -a -s "-screen 0 1920x1200x24" python docs/screenshots/make_screenshots.py

welcome.png: the empty window; workspace.png: the demo side kick with a flagged channel
repaired by LCAC (the dashed curve is the template before the edit) and the first recording its
flag names in focus (outlined, the others dimmed, in the 3D view too); metrics.png: the dataset's
Table 1 and RMSD heatmap after averaging every group; viewer.png: the 3D review pane on the real
mae_geri_left group (10 recordings, LA and NA) when ../shared/data is there; viewer_crowd.png:
Bandai Namco's 30 walk takes in a grid with their LA template, one recording in focus. Uses a
throwaway settings file and session.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from PySide6.QtCore import QSettings

from mocap_studio.core.demo_data import ensure_demo_dataset
from mocap_studio.gui.app import application
from mocap_studio.gui.main_window import MainWindow
from mocap_studio.gui.smoke_test import pump, wait_until
from mocap_studio.gui.window_files import save_window_png

HERE = Path(__file__).resolve().parent
GROUP = "kicks/yoko_geri_left"
REAL_GROUP = HERE.parents[2] / "shared" / "data" / "shorin_ryu" / "session1" / "mae_geri_left"
WALK_GROUP = HERE.parents[2] / "shared" / "data" / "bandai_namco_1" / "walk"


def window_shots(scratch: Path) -> None:
    window = MainWindow(settings=QSettings(str(scratch / "settings.ini"), QSettings.IniFormat), auto_average=False)
    window.quiet = True
    window.show()
    pump(0.5)
    save_window_png(window, HERE / "welcome.png")

    workspace, view = window.workspace, window.view
    workspace.autosave = False
    window.open_dataset(ensure_demo_dataset())
    workspace.session.path = scratch / "session.json"
    workspace.autosave = True
    view.select_group(GROUP)
    window.average_current()
    wait_until(lambda: not window.controller.busy, 240, "averaging")
    result = workspace.result(GROUP)
    flagged = result.flagged_channels()
    channel = "LeftThigh.Rz" if "LeftThigh.Rz" in flagged else flagged[0]
    view.select_channel(channel)
    window.flags_pane.select_channels([channel])
    window.apply_lcac([channel], targets=("la", "na"))
    workspace.set_note("LeftThigh: gimbal flips in X4, X5, X8 during the extension; LCAC repairs Rz.")
    if window.viewer is not None and window.viewer.available():
        wait_until(lambda: window.viewer.result is result, 30, "the 3D scene")
    culprits = [k for f in result.flags_of(channel) for k in f.recordings]
    if culprits:
        view.focus_recording(culprits[0])
    view.playback.set_frame(int(result.frames * 0.45))
    pump(0.8)
    save_window_png(window, HERE / "workspace.png")
    view.focus_recording(None)

    window.average_all()
    wait_until(lambda: not window.controller.busy, 600, "averaging every group")
    window.metrics_pane.refresh_dataset()
    view.set_page("metrics")
    window.metrics_pane.tabs.setCurrentIndex(1)
    pump(0.8)
    save_window_png(window, HERE / "metrics.png")
    window.close()
    pump(0.2)


def pane_shot(group: Path, name: str, size: tuple[int, int], frame: int, methods=None, focus=None) -> None:
    """The 3D review pane alone on a real group, averaged with ``methods`` (the defaults: None)."""
    from mocap_studio.core.dataset import load_group
    from mocap_studio.core.engine import average_group
    from mocap_studio.core.parameters import AveragingParameters
    from mocap_studio.gui.viewer3d import SkeletonViewer

    if not group.is_dir():
        print(f"{name} left as it is: {group} is not here")
        return
    viewer = SkeletonViewer()
    viewer.resize(*size)
    viewer.show()
    pump(0.5)
    parameters = AveragingParameters() if methods is None else AveragingParameters(methods=methods)
    viewer.set_result(average_group(load_group(group), parameters, group_path=group.name))
    viewer.playback.set_frame(frame)
    viewer.view.focus_recording(focus)
    pump(0.5)
    viewer.screenshot(HERE / name, controls=True)
    viewer.close()


def main() -> int:
    application()
    window_shots(Path(tempfile.mkdtemp(prefix="mocap-studio-shots-")))
    pane_shot(REAL_GROUP, "viewer.png", (1100, 700), 80)
    pane_shot(WALK_GROUP, "viewer_crowd.png", (1100, 640), 60, methods=("la",), focus=4)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Regenerate the README screenshots of the review workspace (run under Xvfb):

    xvfb-run -a -s "-screen 0 1920x1200x24" python docs/screenshots/make_screenshots.py

welcome.png: the empty window; workspace.png: the demo side kick with a flagged channel
repaired by LCAC (the dashed curve is the template before the edit); metrics.png: the dataset's
Table 1 and RMSD heatmap after averaging every group. Uses a throwaway settings file and session.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from PySide6.QtCore import QSettings

from mocap_studio.core.demo_data import ensure_demo_dataset
from mocap_studio.gui.app import application
from mocap_studio.gui.main_window import MainWindow, save_window_png
from mocap_studio.gui.smoke_test import pump, wait_until

HERE = Path(__file__).resolve().parent
GROUP = "kicks/yoko_geri_left"


def main() -> int:
    app = application()
    scratch = Path(tempfile.mkdtemp(prefix="mocap-studio-shots-"))
    window = MainWindow(settings=QSettings(str(scratch / "settings.ini"), QSettings.IniFormat), auto_average=False)
    window.quiet = True
    window.show()
    pump(0.5)
    save_window_png(window, HERE / "welcome.png")

    workspace = window.workspace
    workspace.autosave = False
    window.open_dataset(ensure_demo_dataset())
    workspace.session.path = scratch / "session.json"
    workspace.autosave = True
    window.select_group(GROUP)
    window.average_current()
    wait_until(lambda: not window.controller.busy, 240, "averaging")
    result = workspace.result(GROUP)
    flagged = result.flagged_channels()
    channel = "LeftThigh.Rz" if "LeftThigh.Rz" in flagged else flagged[0]
    workspace.select_channel(channel)
    window.flags_pane.select_channels([channel])
    window.apply_lcac([channel], targets=("la", "na"))
    workspace.set_note("LeftThigh: gimbal flips in X4, X5, X8 during the extension; LCAC repairs Rz.")
    pump(0.5)  # the 3D scene is built right after the plots
    if window.viewer is not None and window.viewer.available():
        window.viewer.set_frame(int(result.frames * 0.45))
    pump(0.8)
    save_window_png(window, HERE / "workspace.png")

    window.average_all()
    wait_until(lambda: not window.controller.busy, 600, "averaging every group")
    window.metrics_pane.refresh_dataset()
    window.tabs.setCurrentWidget(window.metrics_pane)
    window.metrics_pane.tabs.setCurrentIndex(1)
    pump(0.8)
    save_window_png(window, HERE / "metrics.png")
    window.close()
    pump(0.2)
    return 0


if __name__ == "__main__":
    sys.exit(main())

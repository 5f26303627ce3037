"""From a click on an averaged group to its plots and 3D scene on screen, in the window, for
groups averaged in this session and for the same groups after the dataset is reopened (their
results read from the on-disk cache, no averaging); and how long the reopening itself takes.

    xvfb-run -a -s "-screen 0 1920x1080x24" python benchmarks/bench_review_switch.py [DATASET]

DATASET defaults to the real session 1 (../shared/data/shorin_ryu/session1) when it is there,
else a freshly generated demo dataset. Each group is clicked in the tree (the row's click, as a
user does); the time runs until the plots show it and the 3D viewer says its scene is ready.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
REAL = REPO.parent / "shared" / "data" / "shorin_ryu" / "session1"


def wait(app, condition, timeout=600.0):
    end = time.perf_counter() + timeout
    while not condition():
        app.processEvents()
        time.sleep(0.002)
        if time.perf_counter() > end:
            raise TimeoutError("the window did not get there in time")


def click_each_group(app, window, groups) -> list[float]:
    from PySide6.QtCore import Qt
    from PySide6.QtTest import QTest

    times, ready = [], []
    window.viewer.sceneReady.connect(lambda: ready.append(time.perf_counter()))
    for group in groups * 2:  # every group twice, each switch from another group
        item = window.tree.group_items[group]
        rect = window.tree.visualItemRect(item)
        ready.clear()
        started = time.perf_counter()
        QTest.mouseClick(window.tree.viewport(), Qt.LeftButton, pos=rect.center())
        wait(app, lambda g=group: window.plots._result is not None and window.plots._result.group_path == g and ready)
        times.append(ready[-1] - started)
        for _ in range(20):  # let the 3D actors finish their last event-loop turns
            app.processEvents()
    return times


def open_window(app, settings_path, dataset, auto_average):
    from PySide6.QtCore import QSettings

    from mocap_studio.gui.main_window import MainWindow

    window = MainWindow(settings=QSettings(str(settings_path), QSettings.IniFormat), auto_average=auto_average)
    window.quiet = True
    window.resize(1920, 1040)
    window.show()
    wait(app, lambda: window.warm_up.preparing is False and window.isVisible())
    started = time.perf_counter()
    window.open_dataset(dataset)
    return window, time.perf_counter() - started


def main() -> None:
    from PySide6.QtWidgets import QApplication

    app = QApplication(sys.argv[:1])
    work = Path(tempfile.mkdtemp(prefix="bench-switch-"))
    if len(sys.argv) > 1:
        dataset = Path(sys.argv[1])
    elif REAL.is_dir():
        dataset = REAL
    else:
        from mocap_studio.core.demo_data import write_demo_dataset

        dataset = write_demo_dataset(work / "demo", seed=0) and work / "demo"
    import os

    os.environ["XDG_CONFIG_HOME"] = str(work / "config")  # a read-only dataset keeps its session (and cache) here
    first, opened_first = open_window(app, work / "a.ini", dataset, auto_average=False)
    groups = [g for g in first.workspace.group_paths() if len(first.workspace.group(g).recordings) >= 2][:6]
    t0 = time.perf_counter()
    first.controller.request(groups)
    wait(app, lambda: not first.controller.busy)
    print(f"{dataset}: averaged {len(groups)} groups in {time.perf_counter() - t0:.1f} s (opening took {opened_first:.2f} s)")
    averaged = click_each_group(app, first, groups)
    first.close()

    second, opened_second = open_window(app, work / "b.ini", dataset, auto_average=True)
    shown = [g for g in groups if second.workspace.result(g) is not None]
    print(f"reopened in {opened_second:.2f} s: {len(shown)} of {len(groups)} groups shown from the cache, "
          f"averaging queued: {second.controller.busy}")  # fmt: skip
    reopened = click_each_group(app, second, groups)
    second.close()
    for name, values in (("averaged this session", averaged), ("reopened (cache)", reopened)):
        print(f"click → plots and 3D, {name}: median {statistics.median(values):.3f} s, "
              f"max {max(values):.3f} s over {len(values)} clicks")  # fmt: skip
    print(f"ratio reopened / averaged (median): {statistics.median(reopened) / statistics.median(averaged):.2f}")


if __name__ == "__main__":
    main()

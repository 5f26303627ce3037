"""From a click on an averaged group to its plots and 3D scene on screen, in the window, for
groups averaged in this session and for the same groups after the dataset is reopened (their
results read from the on-disk cache, no averaging); and how long the reopening itself takes.

    xvfb-run -a -s "-screen 0 1920x1080x24" python benchmarks/bench_review_switch.py [DATASET]

DATASET defaults to the real session 1 (../shared/data/shorin_ryu/session1) when it is there,
else a freshly generated demo dataset. Each group is clicked in the tree (the row's click, as a
user does); the time runs until the plots show it and the 3D viewer says its scene is ready.
"""

from __future__ import annotations

import functools
import statistics
import sys
import tempfile
import time
from pathlib import Path

print = functools.partial(print, flush=True)  # noqa: A001 - progress shows as it happens
REPO = Path(__file__).resolve().parents[1]
REAL = REPO.parent / "shared" / "data" / "shorin_ryu" / "session1"


def wait(app, condition, timeout=120.0):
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
        if window.view.group == group:  # a click on the current row changes nothing: start from another
            ready.clear()
            window.view.select_group(next(g for g in groups if g != group))
            wait(app, lambda: bool(ready))
        item = window.tree.group_items[group]
        window.tree.scrollToItem(item)
        app.processEvents()
        rect = window.tree.visualItemRect(item)
        ready.clear()
        started = time.perf_counter()
        QTest.mouseClick(window.tree.viewport(), Qt.LeftButton, pos=rect.center())
        try:
            wait(
                app, lambda g=group: window.plots._result is not None and window.plots._result.group_path == g and ready
            )
        except TimeoutError:
            shown = window.plots._result.group_path if window.plots._result else None
            raise TimeoutError(
                f"clicked {group}: view {window.view.group}, plots {shown}, viewer ready {len(ready)}"
            ) from None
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


def phase(mode: str, dataset: Path, work: Path) -> None:
    """One window in this process: "average" averages the groups and clicks them; "reopen" opens
    the dataset again (results from the cache) and clicks the same groups."""
    import json
    import os

    from PySide6.QtWidgets import QApplication

    app = QApplication(sys.argv[:1])
    os.environ["XDG_CONFIG_HOME"] = str(work / "config")  # a read-only dataset keeps its session (and cache) here
    window, opened = open_window(app, work / f"{mode}.ini", dataset, auto_average=mode == "reopen")
    groups = [g for g in window.workspace.group_paths() if len(window.workspace.group(g).recordings) >= 2][:6]
    if mode == "average":
        t0 = time.perf_counter()
        window.controller.request(groups)
        wait(app, lambda: not window.controller.busy, 900)
        print(f"{dataset}: opened in {opened:.2f} s, averaged {len(groups)} groups in {time.perf_counter() - t0:.1f} s")
    else:
        shown = [g for g in groups if window.workspace.result(g) is not None]
        print(
            f"reopened in {opened:.2f} s: {len(shown)} of {len(groups)} groups shown from the cache, "
            f"averaging started: {window.controller.busy}"
        )
    times = click_each_group(app, window, groups)
    window.close()
    (work / f"{mode}.json").write_text(json.dumps(times))


def main() -> None:
    import json
    import subprocess

    if len(sys.argv) == 4 and sys.argv[1] in ("average", "reopen"):
        return phase(sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3]))
    work = Path(tempfile.mkdtemp(prefix="bench-switch-"))
    if len(sys.argv) > 1:
        dataset = Path(sys.argv[1])
    elif REAL.is_dir():
        dataset = REAL
    else:
        from mocap_studio.core.demo_data import write_demo_dataset

        write_demo_dataset(work / "demo", seed=0)
        dataset = work / "demo"
    results = {}
    for mode in ("average", "reopen"):  # each in a process of its own, as a coach's two sessions are
        subprocess.run([sys.executable, __file__, mode, str(dataset), str(work)], check=True)
        results[mode] = json.loads((work / f"{mode}.json").read_text())
    for mode, name in (("average", "averaged this session"), ("reopen", "reopened (cache)")):
        values = results[mode]
        print(
            f"click → plots and 3D, {name}: median {statistics.median(values):.3f} s, "
            f"max {max(values):.3f} s over {len(values)} clicks"
        )
    print(
        f"ratio reopened / averaged (median): {statistics.median(results['reopen']) / statistics.median(results['average']):.2f}"
    )


if __name__ == "__main__":
    main()

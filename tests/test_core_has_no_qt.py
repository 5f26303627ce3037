"""The core (readers, engine, CLI jobs, recognition) never imports Qt: it runs without a screen."""

import subprocess
import sys

CORE_MODULES = [
    "mocap_studio.core.bvh", "mocap_studio.core.csvio", "mocap_studio.core.kinematics", "mocap_studio.core.dataset",
    "mocap_studio.core.engine", "mocap_studio.core.report", "mocap_studio.core.figures", "mocap_studio.cli.main",
    "mocap_studio.cli.average", "mocap_studio.cli.evaluate", "mocap_studio.cli.info",
]  # fmt: skip
OPTIONAL = ["mocap_studio.core.demo_data", "mocap_studio.recognition.classifier", "mocap_studio.recognition.compare",
            "mocap_studio.review.workspace", "mocap_studio.review.session", "mocap_studio.review.playback",
            "mocap_studio.review.session_store", "mocap_studio.review.session_reader", "mocap_studio.review.session_lock",
            "mocap_studio.review.session_merge", "mocap_studio.review.session_places", "mocap_studio.review.workspace_session",
            "mocap_studio.core.dtw_memory",
            "mocap_studio.review.scene", "mocap_studio.cli.classify", "mocap_studio.cli.compare"]  # fmt: skip


def test_importing_the_core_loads_no_qt():
    code = f"""
import importlib, importlib.util, sys
for name in {CORE_MODULES!r}:
    importlib.import_module(name)
for name in {OPTIONAL!r}:
    if importlib.util.find_spec(name) is not None:
        importlib.import_module(name)
qt = sorted(m for m in sys.modules if m.split('.')[0] in ('PySide6', 'shiboken6', 'pyqtgraph', 'pyvistaqt', 'qtpy'))
print(','.join(qt))
"""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "", f"Qt modules loaded by the core: {proc.stdout.strip()}"

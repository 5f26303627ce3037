"""The core (readers, engine, CLI jobs, recognition) never imports Qt: it runs without a screen."""

import subprocess
import sys

CORE_MODULES = [
    "mocap_studio.core.bvh", "mocap_studio.core.csvio", "mocap_studio.core.kinematics", "mocap_studio.core.dataset",
    "mocap_studio.core.engine", "mocap_studio.core.report", "mocap_studio.core.figures", "mocap_studio.cli.main",
    "mocap_studio.cli.average", "mocap_studio.cli.evaluate", "mocap_studio.cli.info",
    # rotation-space templates and the 3D measures (issue 11)
    "mocap_studio.core.quaternions", "mocap_studio.core.rotations", "mocap_studio.core.la_rot",
    "mocap_studio.core.na_rot", "mocap_studio.core.pose_positions", "mocap_studio.core.pose_inputs",
    "mocap_studio.core.pose_measures", "mocap_studio.core.metrics3d", "mocap_studio.core.flagging",
    "mocap_studio.core.methods.rotation", "mocap_studio.core.methods.la_rot", "mocap_studio.core.methods.na_rot",
    "mocap_studio.core.edits.rotation_joint", "mocap_studio.core.edits.automatic",
    "mocap_studio.kernels.blas_threads", "mocap_studio.review.dataset_metrics", "mocap_studio.review.export",
    "mocap_studio.archive.runner", "mocap_studio.archive.executors", "mocap_studio.archive.dask_executor",
    "mocap_studio.core.takes.joining", "mocap_studio.core.takes.cutter", "mocap_studio.kernels.take_segments",
    "mocap_studio.kernels.take_lags", "mocap_studio.core.takes.split", "mocap_studio.cli.split",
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

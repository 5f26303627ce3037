"""numba's cache of the kernels (``kernels/cache.py``): a cold and a warm cache give this
process's results bit for bit, and an edit of a helper module reaches the kernels that inline
it although their own files did not change (numba alone would load their stale machine code)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mocap_studio.kernels import cache

PACKAGE = Path(__file__).resolve().parents[2] / "mocap_studio"

# Runs in this process and, against a copy of the package, in fresh interpreters.
RESULTS = """
import numpy as np
from mocap_studio.kernels.dba import dba, dba_batch_kernel, dba_many
from mocap_studio.kernels.dtw import dtw_distance, dtw_distances_to, dtw_path
from mocap_studio.kernels.kalman import local_level_score, local_level_smooth

rng = np.random.default_rng(5)
x, y = rng.normal(size=(2, 30)).cumsum(axis=1)
group = rng.normal(size=(3, 5, 25)).cumsum(axis=2) * 20
values = [dba(group[2], group[2][0], max_iter=0, refine=False)[1]]  # distances in dba.py's lanes
if FULL:
    d, path = dtw_path(x, y)
    averages, costs, _ = dba_many(group, n_jobs=1)
    mean, var = local_level_smooth(group[0].T, 0.8, 1.5)
    ll, grad = local_level_score(group[1].T, 0.8, np.linspace(1, 2, 5))
    values += [dtw_distance(x, y), dtw_distance(x, y, window=4, metric="angle"), d, *path.ravel(),
               *averages.ravel(), *costs, *dtw_distances_to(x, group[0], metric="angle"),
               *dba(group[2], group[2][0], refine=False)[0], *mean, *var, ll, *grad]
hits = sum(dba_batch_kernel.stats.cache_hits.values())
"""


def _results(full):
    scope = {"FULL": full}
    exec(RESULTS, scope)
    return [float(v).hex() for v in scope["values"]]


def _copy_package(folder: Path) -> Path:
    copy = folder / "mocap_studio"
    (copy / "kernels").mkdir(parents=True)
    shutil.copy(PACKAGE / "__init__.py", copy)
    shutil.copy(PACKAGE / "frozen.py", copy)
    for source in (PACKAGE / "kernels").glob("*.py"):
        shutil.copy(source, copy / "kernels")
    return copy


def _run_in_fresh_interpreter(root: Path, full: bool) -> tuple[list[str], int]:
    code = f"FULL = {full}\n{RESULTS}\nimport json\nprint(json.dumps([[float(v).hex() for v in values], hits]))"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(root)
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=root)
    assert done.returncode == 0, done.stderr
    values, hits = json.loads(done.stdout.strip().splitlines()[-1])
    return values, hits


def _symmetric_dtw(x, y, diagonal_weight):
    """The recursion written out plainly, with the diagonal step's weight as a parameter."""
    g = np.full((len(x) + 1, len(y) + 1), np.inf)
    for i in range(len(x)):
        for j in range(len(y)):
            c = abs(x[i] - y[j])
            if i == 0 and j == 0:
                g[1, 1] = c
                continue
            g[i + 1, j + 1] = min(g[i, j] + diagonal_weight * c, g[i + 1, j] + c, g[i, j + 1] + c)
    return g[-1, -1]


@pytest.mark.slow  # compiles the kernels it runs from a cold cache: ~30 s on 2 idle cores
def test_cold_and_warm_cache_give_this_process_results_and_an_edited_helper_is_compiled_in(tmp_path):
    copy = _copy_package(tmp_path)
    here = _results(full=True)
    cold, cold_hits = _run_in_fresh_interpreter(tmp_path, full=True)
    warm, warm_hits = _run_in_fresh_interpreter(tmp_path, full=True)
    assert cold_hits == 0 and warm_hits > 0  # the second run really loaded machine code
    assert cold == here and warm == here

    # dtw.py holds the recursion that DBA's kernels in dba.py inline, and numba would notice an
    # edit of dtw.py in dtw.py's kernels only: weigh the diagonal step 3 instead of 2 there
    dtw_source = copy / "kernels" / "dtw.py"
    source = dtw_source.read_text()
    assert source.count("diagonal + 2.0 * cost") == 1
    dtw_source.write_text(source.replace("diagonal + 2.0 * cost", "diagonal + 3.0 * cost"))
    edited, edited_hits = _run_in_fresh_interpreter(tmp_path, full=False)
    rng = np.random.default_rng(5)
    rng.normal(size=(2, 30))  # x and y of RESULTS
    group = rng.normal(size=(3, 5, 25)).cumsum(axis=2) * 20
    assert edited_hits == 0
    weighed = [sum(_symmetric_dtw(group[2][0], series, weight) for series in group[2]) for weight in (3.0, 2.0)]
    assert float.fromhex(edited[0]) == pytest.approx(weighed[0], rel=1e-12)
    assert weighed[0] != pytest.approx(weighed[1], rel=1e-6)


def test_drop_stale_cache_deletes_machine_code_only_when_a_source_changed(tmp_path):
    kernels = tmp_path / "kernels"
    (kernels / "__pycache__").mkdir(parents=True)
    (kernels / "a.py").write_text("x = 1\n")
    compiled = [kernels / "__pycache__" / name for name in ("a.f-3.py311.nbi", "a.f-3.py311.1.nbc")]
    bytecode = kernels / "__pycache__" / "a.cpython-311.pyc"
    for path in [*compiled, bytecode]:
        path.write_bytes(b"old")
    assert cache.drop_stale_cache(kernels, environ={})  # no stamp yet: built from unknown sources
    assert not any(p.exists() for p in compiled) and bytecode.exists()

    for path in compiled:
        path.write_bytes(b"new")
    assert not cache.drop_stale_cache(kernels, environ={})  # same sources: kept
    assert all(p.exists() for p in compiled)

    (kernels / "a.py").write_text("x = 2\n")
    assert not cache.drop_stale_cache(kernels, environ={"NUMBA_CACHE_DIR": str(tmp_path)})  # not ours
    assert all(p.exists() for p in compiled)
    assert cache.drop_stale_cache(kernels, environ={})
    assert not any(p.exists() for p in compiled)

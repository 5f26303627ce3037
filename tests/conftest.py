"""Shared fixtures: the real recordings beside the repo, and the generated demo dataset."""

from __future__ import annotations

from pathlib import Path

import pytest

from support.paths import REAL_SESSION1, REAL_SESSION2, SHARED_DATA

TESTS = Path(__file__).resolve().parent
GUI_FOLDERS = {"gui", "packaging"}  # tests that need a screen (Xvfb) or build the application
# whole processes (the CLI, worker pools, kills, fuzzing): seconds each
SLOW_FOLDERS = {"archive", "cli", "reliability", "packaging"}
# fixtures that read the real recordings or generate and average the demo dataset
SLOW_FIXTURES = {
    "shared_data",
    "real_session1",
    "real_session2",
    "demo_dataset",
    "demo_seed1",
    "demo_any",
    "demo_average",
}


def pytest_collection_modifyitems(config, items):
    """Markers by folder and fixture, so that `-m "not slow and not gui"` is the quick loop: unit
    tests on small synthetic data. A slow test elsewhere says so with @pytest.mark.slow."""
    for item in items:
        folder = Path(str(item.fspath)).resolve().relative_to(TESTS).parts[0]
        if folder in GUI_FOLDERS:
            item.add_marker(pytest.mark.gui)
        if folder in SLOW_FOLDERS or SLOW_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)


@pytest.fixture(autouse=True)
def _private_config(tmp_path_factory, monkeypatch):
    """Every test gets a config folder of its own: recent datasets, fallback sessions and settings
    written by one test (or by another session on this machine) never reach another."""
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path_factory.mktemp("config")))


def require_real_data() -> Path:
    if not REAL_SESSION1.is_dir():
        pytest.skip(f"real recordings not found at {SHARED_DATA} (the shared/ folder beside the repo)")
    return SHARED_DATA


@pytest.fixture(scope="session")
def shared_data() -> Path:
    return require_real_data()


@pytest.fixture(scope="session")
def real_session1() -> Path:
    require_real_data()
    return REAL_SESSION1


@pytest.fixture(scope="session")
def real_session2() -> Path:
    require_real_data()
    if not REAL_SESSION2.is_dir():
        pytest.skip(f"{REAL_SESSION2} not found")
    return REAL_SESSION2


@pytest.fixture(scope="session")
def demo_dataset(tmp_path_factory) -> Path:
    """The demo dataset, generated once per test run by the project's own generator."""
    from mocap_studio.core.demo_data import write_demo_dataset

    out = tmp_path_factory.mktemp("demo") / "demo"
    write_demo_dataset(out, seed=0)
    return out


@pytest.fixture(scope="session")
def demo_seed1(tmp_path_factory) -> Path:
    """The demo dataset of another seed (the generator's randomness must not decide a result)."""
    from mocap_studio.core.demo_data import write_demo_dataset

    return write_demo_dataset(tmp_path_factory.mktemp("demo1") / "demo", seed=1)


@pytest.fixture(params=["seed0", "seed1"])
def demo_any(request, demo_dataset, demo_seed1) -> Path:
    return demo_dataset if request.param == "seed0" else demo_seed1


@pytest.fixture(scope="session")
def demo_average(demo_dataset, tmp_path_factory):
    """`average --jobs 1` of the demo dataset, the yardstick of the archive tests:
    (dataset, output folder, stdout). Tests change copies, never these."""
    from support.archive_support import average

    out = tmp_path_factory.mktemp("jobs1") / "out"
    proc = average(demo_dataset, out, "--jobs", "1")
    return demo_dataset, out, proc.stdout


@pytest.fixture
def toy_method(monkeypatch):
    """The per-frame median (``support/toy_method.py``) registered for one test."""
    from mocap_studio.core import methods
    from support.toy_method import MEDIAN

    monkeypatch.setattr(methods, "_METHODS", list(methods._METHODS))
    return methods.register(MEDIAN)

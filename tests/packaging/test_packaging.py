"""Packaging: the PyInstaller spec, the desktop entry and icon, the frozen-app set-up, and (only with
MOCAP_STUDIO_TEST_PACKAGING=1, it takes minutes) the build and the built application's checks."""

from __future__ import annotations

import ast
import configparser
import json
import os
import shutil
import struct
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGING = REPO / "packaging"
RESOURCES = REPO / "resources"
SPEC = PACKAGING / "mocap-studio.spec"
ICON_SIZES = (256, 128, 64, 48, 32)


def spec_tree() -> ast.Module:
    return ast.parse(SPEC.read_text(encoding="utf-8"), filename=str(SPEC))


def spec_literal(name: str):
    for node in spec_tree().body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise AssertionError(f"{SPEC} assigns no {name}")


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()[:24]
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", data[16:24])


# --- the spec ---------------------------------------------------------------------------------


def test_spec_is_python_and_names_what_the_hooks_miss():
    source = SPEC.read_text(encoding="utf-8")
    spec_tree()  # parses
    assert 'collect_submodules("mocap_studio")' in source  # sub-commands and views are imported by name
    assert '"mocap_studio.kernels": "py"' in source  # numba's cache locators need the sources on disk
    assert "rthook_numba_cache.py" in source
    assert (PACKAGING / "rthook_numba_cache.py").is_file() and (PACKAGING / "entry_point.py").is_file()
    for needed in ("vtkRenderingOpenGL2", "vtkRenderingFreeType", "vtkInteractionStyle", "vtkRenderingUI"):
        assert needed in spec_literal("VTK_MODULES")


def test_spec_vtk_modules_exist_and_excludes_spare_what_the_app_imports():
    import importlib.util

    for name in spec_literal("VTK_MODULES"):
        assert importlib.util.find_spec(f"vtkmodules.{name}") is not None, name
    excluded = set(spec_literal("EXCLUDES"))
    for used in (
        "PySide6.QtCore",
        "PySide6.QtGui",
        "PySide6.QtWidgets",
        "PySide6.QtSvg",
        "PySide6.QtOpenGLWidgets",
        "PySide6.QtOpenGL",
        "numba",
        "scipy",
        "matplotlib",
    ):
        assert used not in excluded


def test_spec_names_every_vtk_module_a_render_loads():
    """pyvista resolves VTK lazily, so PyInstaller cannot see these; a render that loads one the spec
    lacks would fail only in the built app."""
    probe = textwrap.dedent(
        """
        import json, sys
        import pyvista as pv
        import mocap_studio.render.scene_renderer, mocap_studio.render.stage, mocap_studio.render.compare_figures  # noqa: F401
        import mocap_studio.render.video, mocap_studio.render.warm_up  # noqa: F401
        plotter = pv.Plotter(off_screen=True, window_size=(160, 120))
        plotter.add_mesh(pv.Sphere(), color="orange")
        plotter.add_mesh(pv.Line((0, 0, 0), (1, 1, 1)), line_width=3)
        plotter.add_point_labels([(0, 0, 0)], ["label"])
        plotter.add_text("text")
        plotter.screenshot(return_img=True)
        plotter.close()
        print(json.dumps(sorted(m.split(".")[1] for m in sys.modules if m.startswith("vtkmodules.vtk"))))
        """
    )
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, cwd=REPO)
    if run.returncode < 0 or (run.returncode != 0 and "OpenGL" in run.stderr + run.stdout):
        pytest.skip(f"no OpenGL for an off-screen render here (exit {run.returncode}): {run.stderr.strip()[-200:]}")
    assert run.returncode == 0, run.stderr
    loaded = set(json.loads(run.stdout.strip().splitlines()[-1]))
    assert loaded, "the probe loaded no VTK module"
    assert loaded <= set(spec_literal("VTK_MODULES")), sorted(loaded - set(spec_literal("VTK_MODULES")))


# --- desktop entry and icons ------------------------------------------------------------------


def desktop_entry(path: Path) -> configparser.SectionProxy:
    parser = configparser.ConfigParser(interpolation=None, strict=True)
    parser.optionxform = str  # keys are case-sensitive
    parser.read_string(path.read_text(encoding="utf-8"), source=str(path))
    return parser["Desktop Entry"]


def test_desktop_entry_is_valid():
    path = RESOURCES / "mocap-studio.desktop"
    entry = desktop_entry(path)
    assert entry["Type"] == "Application"
    assert entry["Name"] == "MoCap Studio"
    assert entry["Exec"].split()[0] == "mocap-studio"  # the console script; the installer makes it absolute
    assert entry["Icon"] == "mocap-studio" == (RESOURCES / "mocap-studio.svg").stem
    assert entry["Terminal"] == "false"
    assert entry["Categories"].endswith(";")
    # docks match the running window to its entry by WM_CLASS, whose class Qt takes from the app name
    app_source = ast.parse((REPO / "mocap_studio" / "gui" / "app.py").read_text(encoding="utf-8"))
    app_name = next(
        ast.literal_eval(n.value)
        for n in app_source.body
        if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == "APP_NAME"
    )
    assert entry["StartupWMClass"] == app_name
    validator = shutil.which("desktop-file-validate")
    if validator:
        run = subprocess.run([validator, str(path)], capture_output=True, text=True)
        assert run.returncode == 0 and not run.stdout.strip(), run.stdout + run.stderr


def test_icons_exist_at_every_size_and_the_window_gets_one():
    for size in ICON_SIZES:
        assert png_size(RESOURCES / "icons" / f"{size}x{size}" / "mocap-studio.png") == (size, size)
    root = ElementTree.parse(RESOURCES / "mocap-studio.svg").getroot()
    assert root.tag.endswith("svg") and root.get("viewBox") == "0 0 256 256"
    window_icon = REPO / "mocap_studio" / "resources" / "icon.png"  # mocap_studio/gui/app.py's icon_path()
    assert window_icon.read_bytes() == (RESOURCES / "icons" / "256x256" / "mocap-studio.png").read_bytes()
    assert "setWindowIcon" in (REPO / "mocap_studio" / "gui" / "app.py").read_text(encoding="utf-8")


def test_icon_generator_reproduces_the_committed_svg():
    sys.path.insert(0, str(PACKAGING))
    try:
        import make_icon
    finally:
        sys.path.remove(str(PACKAGING))
    assert make_icon.icon_svg() == (RESOURCES / "mocap-studio.svg").read_text(encoding="utf-8")


def fake_built_app(folder: Path) -> Path:
    """A folder shaped like dist/mocap-studio (an executable named mocap-studio) for the installer."""
    folder.mkdir(parents=True)
    executable = folder / "mocap-studio"
    executable.write_text("#!/bin/sh\necho mocap-studio 0\n")
    executable.chmod(0o755)
    return folder


def test_desktop_entry_installs_for_the_user_and_uninstalls(tmp_path):
    app = fake_built_app(tmp_path / "my apps" / "mocap-studio")
    data_home = tmp_path / "share"
    env = {**os.environ, "XDG_DATA_HOME": str(data_home)}
    script = PACKAGING / "install-desktop-entry.sh"
    run = subprocess.run(["bash", str(script), str(app)], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    installed = data_home / "applications" / "mocap-studio.desktop"
    entry = desktop_entry(installed)
    assert entry["Exec"] == f'"{app / "mocap-studio"}" %f'  # quoted: the path has a space
    assert entry["TryExec"] == str(app / "mocap-studio")
    for size in ICON_SIZES:
        assert png_size(data_home / "icons" / "hicolor" / f"{size}x{size}" / "apps" / "mocap-studio.png") == (
            size,
            size,
        )
    assert (data_home / "icons" / "hicolor" / "scalable" / "apps" / "mocap-studio.svg").is_file()
    if shutil.which("desktop-file-validate"):
        check = subprocess.run(["desktop-file-validate", str(installed)], capture_output=True, text=True)
        assert check.returncode == 0, check.stdout

    run = subprocess.run(["bash", str(script), "--uninstall"], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    assert not installed.exists()
    assert not list((data_home / "icons").rglob("mocap-studio.*"))


def test_desktop_entry_installer_refuses_a_folder_without_the_app(tmp_path):
    env = {**os.environ, "XDG_DATA_HOME": str(tmp_path / "share")}
    (tmp_path / "empty").mkdir()
    run = subprocess.run(
        ["bash", str(PACKAGING / "install-desktop-entry.sh"), str(tmp_path / "empty")],
        capture_output=True,
        text=True,
        env=env,
    )
    assert run.returncode == 2
    assert "not an executable" in run.stderr and "Traceback" not in run.stderr
    assert not (tmp_path / "share" / "applications" / "mocap-studio.desktop").exists()


# --- the frozen app's set-up ------------------------------------------------------------------


def fake_bundle(root: Path) -> Path:
    kernels = root / "mocap_studio" / "kernels"
    kernels.mkdir(parents=True)
    (kernels / "dtw.py").write_text("def f():\n    return 1\n")
    (kernels / "dba.py").write_text("def g():\n    return 2\n")
    return root


def test_frozen_setup_does_nothing_outside_a_bundle(monkeypatch):
    from mocap_studio import frozen

    monkeypatch.delattr(sys, "frozen", raising=False)
    environ: dict[str, str] = {}
    frozen.configure_frozen_environment(environ)
    assert environ == {}


def test_frozen_setup_puts_numba_cache_in_a_per_user_folder_keyed_on_the_kernels(tmp_path, monkeypatch):
    from mocap_studio import frozen

    bundle = fake_bundle(tmp_path / "bundle")
    monkeypatch.setattr(sys, "frozen", True, raising=False)
    monkeypatch.setattr(sys, "_MEIPASS", str(bundle), raising=False)
    monkeypatch.delitem(sys.modules, "numba", raising=False)
    environ = {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    frozen.configure_frozen_environment(environ)
    first = Path(environ["NUMBA_CACHE_DIR"])
    assert first.is_dir() and first.parent == tmp_path / "cache" / "mocap-studio" / "numba"

    # a rebuilt app with a changed kernel gets another folder: numba keys a frozen app's cache on
    # the executable only, which would hand back machine code compiled from the old source
    (bundle / "mocap_studio" / "kernels" / "dtw.py").write_text("def f():\n    return 3\n")
    again = {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    frozen.configure_frozen_environment(again)
    assert Path(again["NUMBA_CACHE_DIR"]) != first

    unchanged = {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    frozen.configure_frozen_environment(unchanged)
    assert unchanged["NUMBA_CACHE_DIR"] == again["NUMBA_CACHE_DIR"]  # stable between runs

    chosen = {"XDG_CACHE_HOME": str(tmp_path / "cache"), "NUMBA_CACHE_DIR": str(tmp_path / "mine")}
    frozen.configure_frozen_environment(chosen)
    assert chosen["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")  # the user's own setting wins


def test_frozen_setup_refuses_to_run_after_numba_is_imported(tmp_path, monkeypatch):
    import numba  # noqa: F401 - the situation being guarded against

    from mocap_studio import frozen

    monkeypatch.setattr(sys, "frozen", True, raising=False)
    monkeypatch.setattr(sys, "_MEIPASS", str(fake_bundle(tmp_path / "bundle")), raising=False)
    with pytest.raises(RuntimeError, match="before numba"):
        frozen.configure_frozen_environment({"XDG_CACHE_HOME": str(tmp_path)})


def test_frozen_setup_falls_back_to_a_temporary_folder_when_home_is_read_only(tmp_path, monkeypatch):
    from mocap_studio import frozen

    if os.geteuid() == 0:
        # root writes through read-only modes; a regular file where the folder should go blocks it
        blocked = tmp_path / "cache"
        blocked.write_text("not a folder")
    else:
        blocked = tmp_path / "cache"
        blocked.mkdir()
        blocked.chmod(0o500)
    monkeypatch.setattr(sys, "frozen", True, raising=False)
    monkeypatch.setattr(sys, "_MEIPASS", str(fake_bundle(tmp_path / "bundle")), raising=False)
    monkeypatch.delitem(sys.modules, "numba", raising=False)
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)  # re-read TMPDIR
    environ = {"XDG_CACHE_HOME": str(blocked)}
    frozen.configure_frozen_environment(environ)
    folder = Path(environ["NUMBA_CACHE_DIR"])
    assert folder.is_dir() and (tmp_path / "tmp") in folder.parents


# --- comparing the built app's averages with the package's ----------------------------------------

BVH_TEXT = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tEnd Site
\t{
\t\tOFFSET 0 1 0
\t}
}
MOTION
Frames: 3
Frame Time: 0.01
0 0 0 1.5 2.5 3.5
0 0 0 1.6 2.6 3.6
0 0 0 1.7 2.7 3.7
"""


def write_average_output(folder: Path, *, rmsd: float = 3.25, motion_text: str = BVH_TEXT) -> Path:
    (folder / "templates").mkdir(parents=True)
    (folder / "templates" / "template_la.bvh").write_text(motion_text)
    report = {
        "version": 1,
        "root": str(folder),
        "method": "both",
        "channels": "all",
        "groups": [
            {
                "path": ".",
                "frames": 3,
                "channels": [{"name": "Hips.Rz", "rmsd_la": rmsd, "flagged": False}],
                "timing": {"total": 1.0},
            }
        ],
        "timing": {"total_seconds": float(len(str(folder)))},
    }
    (folder / "report.json").write_text(json.dumps(report))
    return folder


def compare_outputs(a: Path, b: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(PACKAGING / "compare_average_outputs.py"), str(a), str(b)],
        capture_output=True,
        text=True,
        cwd=REPO,
    )


def test_comparison_accepts_the_same_numbers_despite_timings_and_roots(tmp_path):
    run = compare_outputs(write_average_output(tmp_path / "a"), write_average_output(tmp_path / "longer-name-b"))
    assert run.returncode == 0, run.stdout + run.stderr
    assert "same numbers" in run.stdout


def test_comparison_catches_a_changed_metric_or_template(tmp_path):
    reference = write_average_output(tmp_path / "a")
    metric = compare_outputs(reference, write_average_output(tmp_path / "b", rmsd=3.25 * (1 + 1e-6)))
    assert metric.returncode == 1 and "rmsd_la" in metric.stdout
    changed = BVH_TEXT.replace("1.6 2.6 3.6", "1.6 2.6 3.7")
    template = compare_outputs(reference, write_average_output(tmp_path / "c", motion_text=changed))
    assert template.returncode == 1 and "template_la.bvh" in template.stdout


# --- the build itself (minutes): MOCAP_STUDIO_TEST_PACKAGING=1 -------------------------------------


@pytest.mark.slow
@pytest.mark.skipif(
    os.environ.get("MOCAP_STUDIO_TEST_PACKAGING") != "1",
    reason="builds the application with PyInstaller (minutes); set MOCAP_STUDIO_TEST_PACKAGING=1",
)
def test_build_and_check_the_built_application():
    if not shutil.which("xvfb-run"):
        pytest.skip("xvfb-run is needed for the built app's smoke test")
    build = subprocess.run(
        ["bash", str(PACKAGING / "build.sh")], cwd=REPO, capture_output=True, text=True, timeout=3600
    )
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    assert (REPO / "dist" / "mocap-studio" / "mocap-studio").is_file()
    check = subprocess.run(
        ["bash", str(PACKAGING / "test_built_app.sh")], cwd=REPO, capture_output=True, text=True, timeout=3600
    )
    assert check.returncode == 0, check.stdout[-4000:] + check.stderr[-2000:]
    assert "built app OK" in check.stdout


def test_frozen_setup_never_uses_a_temporary_folder_another_user_could_write(tmp_path, monkeypatch):
    """numba loads machine code from the cache: a planted, world-writable folder must be passed over."""
    from mocap_studio import frozen

    blocked = tmp_path / "cache"
    blocked.write_text("not a folder")  # home's cache unusable: the temporary fallback is taken
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    planted = temporary / f"mocap-studio-{os.getuid()}"
    planted.mkdir()
    planted.chmod(0o777)
    monkeypatch.setattr(sys, "frozen", True, raising=False)
    monkeypatch.setattr(sys, "_MEIPASS", str(fake_bundle(tmp_path / "bundle")), raising=False)
    monkeypatch.delitem(sys.modules, "numba", raising=False)
    monkeypatch.setenv("TMPDIR", str(temporary))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)
    environ = {"XDG_CACHE_HOME": str(blocked)}
    frozen.configure_frozen_environment(environ)
    folder = Path(environ["NUMBA_CACHE_DIR"])
    assert folder.is_dir() and temporary in folder.parents and planted not in folder.parents


def test_the_shipped_kernels_go_where_numba_looks_for_this_install_location(tmp_path, monkeypatch):
    from numba.core.caching import _CacheLocator

    from mocap_studio import frozen

    bundle = fake_bundle(tmp_path / "somewhere" / "_internal")
    kernels = bundle / "mocap_studio" / "kernels"
    # numba's own formula for the sub-folder is the oracle
    assert frozen.numba_cache_subpath(kernels) == _CacheLocator.get_suitable_cache_subpath(str(kernels / "dtw.py"))
    shipped = bundle / frozen.SHIPPED_CACHE
    shipped.mkdir()
    (shipped / "dtw.f-1.py311.nbi").write_bytes(b"index")
    (shipped / "dtw.f-1.py311.1.nbc").write_bytes(b"code")
    (shipped / "notes.txt").write_text("not a cache file")
    cache = tmp_path / "cache"
    assert frozen.install_shipped_cache(bundle, cache) == 2
    target = cache / frozen.numba_cache_subpath(kernels)
    assert sorted(p.name for p in target.iterdir()) == ["dtw.f-1.py311.1.nbc", "dtw.f-1.py311.nbi"]
    (target / "dtw.f-1.py311.nbi").write_bytes(b"numba's own, newer")
    assert frozen.install_shipped_cache(bundle, cache) == 0  # what numba wrote is kept
    assert (target / "dtw.f-1.py311.nbi").read_bytes() == b"numba's own, newer"
    assert frozen.install_shipped_cache(tmp_path / "no-bundle", cache) == 0

    monkeypatch.setattr(sys, "frozen", True, raising=False)
    monkeypatch.setattr(sys, "_MEIPASS", str(bundle), raising=False)
    monkeypatch.delitem(sys.modules, "numba", raising=False)
    environ = {"XDG_CACHE_HOME": str(tmp_path / "fresh")}
    frozen.configure_frozen_environment(environ)  # a fresh profile gets them at start
    installed = Path(environ["NUMBA_CACHE_DIR"]) / frozen.numba_cache_subpath(kernels)
    assert (installed / "dtw.f-1.py311.nbi").read_bytes() == b"index"

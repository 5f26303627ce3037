"""`.ci/install`'s choices, without the network: which Python, which environment, and the one line
it says when the machine lacks what it needs (`--dry-run` changes nothing)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from support.paths import REPO

INSTALL = REPO / ".ci" / "install"
BASH = shutil.which("bash")


def run_install(tmp_path: Path, path: str, *arguments: str, **environ: str) -> subprocess.CompletedProcess:
    home = tmp_path / "home"
    home.mkdir(exist_ok=True)
    env = {"PATH": path, "HOME": str(home), "PROJECT_VENV": str(tmp_path / "project-venv"), **environ}
    return subprocess.run(
        [BASH, str(INSTALL), *arguments], env=env, capture_output=True, text=True, timeout=60, check=False
    )


def fake_python(folder: Path, version: str, kind: str = "system", has_venv: bool = True) -> Path:
    """A python3 that answers the install's probe as an interpreter of that version and kind would."""
    folder.mkdir(exist_ok=True)
    python = folder / "python3"
    major, minor, micro = version.split(".")
    python.write_text(
        "#!/bin/sh\n"
        f'[ "$1" = "-" ] && {{ echo "{major} {minor} {micro} {kind} $0"; exit 0; }}\n'
        f"exit {0 if has_venv else 1}\n"
    )
    python.chmod(0o755)
    os.symlink(shutil.which("dirname"), folder / "dirname")
    return python


def test_an_active_venv_is_used_as_it_is(tmp_path):
    venv = tmp_path / "active"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=60)
    done = run_install(tmp_path, f"{venv / 'bin'}:/usr/bin:/bin", "test", "--dry-run", VIRTUAL_ENV=str(venv))
    assert done.returncode == 0, done.stderr
    assert "packages into its own environment (venv)" in done.stdout
    assert f"would install .[test,cluster] with {venv / 'bin' / 'python3'}" in done.stdout
    assert "would create" not in done.stdout and ".local/bin" not in done.stdout


def test_the_systems_python_gets_a_venv_of_the_project_and_a_launcher(tmp_path):
    fake_python(tmp_path / "bin", "3.12.3")
    done = run_install(tmp_path, str(tmp_path / "bin"), "--dry-run")
    assert done.returncode == 0, done.stderr
    venv = tmp_path / "project-venv"
    assert f"packages into a virtual environment for the project, {venv}" in done.stdout
    assert f"would create {venv}" in done.stdout
    assert f"would install . with {venv}/bin/python" in done.stdout
    assert f"would link {tmp_path}/home/.local/bin/mocap-studio to {venv}/bin/mocap-studio" in done.stdout


def externally_managed(python: str) -> bool:
    """PEP 668's marker: a distribution's own Python, which pip must not install into."""
    probe = [
        python,
        "-c",
        "import os, sysconfig; print(os.path.isfile(sysconfig.get_path('stdlib') + '/EXTERNALLY-MANAGED'))",
    ]
    return subprocess.run(probe, capture_output=True, text=True, check=False).stdout.strip() == "True"


@pytest.mark.skipif(
    not (Path("/usr/bin/python3").is_file() and externally_managed("/usr/bin/python3")),
    reason="no externally managed system Python at /usr/bin/python3",
)
def test_an_externally_managed_system_python_is_never_installed_into(tmp_path):
    done = run_install(tmp_path, "/usr/bin:/bin", "--dry-run")
    if "needs Python ≥ 3.11" in done.stderr:
        pytest.skip("the system Python is older than 3.11")
    assert done.returncode == 0, done.stderr
    assert "(/usr/bin/python3" in done.stdout
    assert "packages into a virtual environment for the project" in done.stdout


def test_a_python_older_than_3_11_is_one_line_saying_what_to_install(tmp_path):
    fake_python(tmp_path / "bin", "3.10.12")
    done = run_install(tmp_path, str(tmp_path / "bin"))
    assert done.returncode == 1
    assert done.stdout == ""
    assert done.stderr.count("\n") == 1
    assert "needs Python ≥ 3.11 (python3 is Python 3.10.12): install python3.11 or newer" in done.stderr


def test_an_old_python_in_an_active_environment_is_not_swapped_for_another(tmp_path):
    fake_python(tmp_path / "bin", "3.10.12", kind="venv")
    done = run_install(tmp_path, str(tmp_path / "bin"), VIRTUAL_ENV=str(tmp_path))
    assert done.returncode == 1
    assert done.stderr.count("\n") == 1
    assert "the active environment's python3 is Python 3.10.12" in done.stderr


def test_no_venv_module_is_one_line_saying_what_to_install(tmp_path):
    fake_python(tmp_path / "bin", "3.11.4", has_venv=False)
    done = run_install(tmp_path, str(tmp_path / "bin"))
    assert done.returncode == 1
    assert done.stderr.count("\n") == 1
    assert "needs Python's venv module" in done.stderr and "python3.11-venv" in done.stderr


def test_no_python_at_all_is_one_line(tmp_path):
    (tmp_path / "bin").mkdir()
    os.symlink(shutil.which("dirname"), tmp_path / "bin" / "dirname")
    done = run_install(tmp_path, str(tmp_path / "bin"))
    assert done.returncode == 1
    assert done.stderr.strip() == (
        "MoCap Studio needs Python ≥ 3.11 (no python3 found): install python3.11 or newer "
        "(Debian/Ubuntu: apt-get install python3.11 python3.11-venv) and run again"
    )

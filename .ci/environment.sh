# Which Python MoCap Studio runs on and where its packages go; sourced by .ci/install and .ci/run.
#
# The Python is the first of python3, python3.13, python3.12, python3.11, python that is 3.11 or
# newer (inside an active venv or conda environment only its own python3 or python). Its packages
# go into that interpreter's environment when it is one of its own (a venv, a conda environment,
# a pyenv version), and otherwise (the system's Python, externally managed on Debian and Ubuntu)
# into a virtual environment made for the project, `.venv` in the checkout.

MIN_PYTHON_MAJOR=3
MIN_PYTHON_MINOR=11
PROJECT_VENV="${PROJECT_VENV:-$(pwd)/.venv}"

# One line per interpreter: "major minor micro kind executable", kind one of venv, conda, pyenv,
# system. A venv is told by sys.prefix (PEP 405), conda by its conda-meta folder, a pyenv version
# by where it lives.
python_probe() {
  "$1" - 2>/dev/null <<'PYTHON'
import os, sys
prefix = os.path.realpath(sys.prefix)
pyenv_versions = os.path.realpath(os.path.join(os.environ.get("PYENV_ROOT") or os.path.expanduser("~/.pyenv"), "versions"))
if sys.prefix != sys.base_prefix:
    kind = "venv"
elif os.path.isdir(os.path.join(prefix, "conda-meta")):
    kind = "conda"
elif prefix.startswith(pyenv_versions + os.sep) or f"{os.sep}.pyenv{os.sep}versions{os.sep}" in prefix:
    kind = "pyenv"
else:
    kind = "system"
print(*sys.version_info[:3], kind, sys.executable)
PYTHON
}

# Sets PYTHON_FOUND, PYTHON_VERSION and PYTHON_KIND, or says in one line what to install and fails.
find_python() {
  local candidates=(python3 python3.13 python3.12 python3.11 python)
  [ -n "${VIRTUAL_ENV:-}${CONDA_PREFIX:-}" ] && candidates=(python3 python)
  local candidate probe major minor micro kind executable too_old=""
  for candidate in "${candidates[@]}"; do
    command -v "$candidate" >/dev/null 2>&1 || continue
    probe="$(python_probe "$candidate")" || continue
    read -r major minor micro kind executable <<<"$probe"
    if [ "$major" -gt "$MIN_PYTHON_MAJOR" ] || { [ "$major" -eq "$MIN_PYTHON_MAJOR" ] && [ "$minor" -ge "$MIN_PYTHON_MINOR" ]; }; then
      PYTHON_FOUND="$executable" PYTHON_VERSION="$major.$minor.$micro" PYTHON_KIND="$kind"
      return 0
    fi
    [ -z "$too_old" ] && too_old="$candidate is Python $major.$minor.$micro"
  done
  if [ -n "${VIRTUAL_ENV:-}${CONDA_PREFIX:-}" ]; then
    echo "MoCap Studio needs Python ≥ $MIN_PYTHON_MAJOR.$MIN_PYTHON_MINOR, and the active environment's ${too_old:-has no python3}: make one with Python ≥ $MIN_PYTHON_MAJOR.$MIN_PYTHON_MINOR (or deactivate it) and run again" >&2
  else
    echo "MoCap Studio needs Python ≥ $MIN_PYTHON_MAJOR.$MIN_PYTHON_MINOR (${too_old:-no python3 found}): install python3.11 or newer (Debian/Ubuntu: apt-get install python3.11 python3.11-venv) and run again" >&2
  fi
  return 1
}

# True when the packages go into a virtual environment made for the project.
needs_project_venv() {
  [ "$PYTHON_KIND" = "system" ]
}

# The interpreter that runs the project once installed.
project_python() {
  if needs_project_venv; then
    echo "$PROJECT_VENV/bin/python"
  else
    echo "$PYTHON_FOUND"
  fi
}

has_venv_module() {
  "$1" -c "import venv, ensurepip" >/dev/null 2>&1
}

#!/usr/bin/env bash
# Build the one-folder application dist/mocap-studio/ from a clone of the repository.
#
#   bash packaging/build.sh            # uses `python` (3.11+) from PATH
#   PYTHON=python3.11 bash packaging/build.sh
#
# The build runs in a virtual environment at build/venv that sees the interpreter's installed
# packages (--system-site-packages), so an environment that already has the dependencies reuses
# them and a bare one gets them from pip; either way the interpreter's own site-packages (and any
# other checkout installed there) are left untouched. PyInstaller comes from the "package" extra.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
python_bin="${PYTHON:-python}"
venv="$repo/build/venv"
started=$(date +%s)

if ! "$python_bin" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "build.sh: $python_bin is not Python 3.11 or newer" >&2
    exit 2
fi
if [ ! -x "$venv/bin/python" ]; then
    echo "== creating the build environment $venv"
    "$python_bin" -m venv --system-site-packages "$venv"
fi
echo "== installing mocap-studio with the packaging extra (PyInstaller)"
"$venv/bin/python" -m pip install --disable-pip-version-check -q -e ".[package]"

if [ ! -f resources/icon.png ] || [ ! -f mocap_studio/resources/icon.png ]; then
    echo "== drawing the icon"
    QT_QPA_PLATFORM=offscreen "$venv/bin/python" packaging/make_icon.py
fi

echo "== running PyInstaller (several minutes on a small machine)"
"$venv/bin/python" -m PyInstaller --noconfirm --clean --log-level WARN \
    --workpath "$repo/build/pyinstaller" --distpath "$repo/dist" packaging/mocap-studio.spec

app="$repo/dist/mocap-studio"
# the desktop entry, its icons and installer travel with the folder, so a copied folder installs itself
mkdir -p "$app/share"
cp resources/mocap-studio.desktop resources/mocap-studio.svg "$app/share/"
cp -r resources/icons "$app/share/"
cp packaging/install-desktop-entry.sh "$app/"
chmod +x "$app/install-desktop-entry.sh"

"$app/mocap-studio" --version

# the kernels compiled once here ship with the application (mocap_studio/frozen.py installs them
# into the user's cache at start), so a fresh user profile's first averaging is not a compile
echo "== compiling the numba kernels into the application"
staging="$repo/build/numba-cache"
rm -rf "$staging" "$app/_internal/numba-cache"
NUMBA_CACHE_DIR="$staging" "$app/mocap-studio" --prepare-engine
mkdir -p "$app/_internal/numba-cache"
find "$staging" -name '*.nb[ic]' -exec cp {} "$app/_internal/numba-cache/" \;
echo "shipped $(find "$app/_internal/numba-cache" -name '*.nbi' | wc -l) compiled kernel indexes"
echo "== built $app: $(du -sh "$app" | cut -f1), in $(( $(date +%s) - started )) s"

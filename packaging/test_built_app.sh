#!/usr/bin/env bash
# Check a built application: version, smoke test on the demo dataset under Xvfb, and a real
# group averaged by the built app with the same numbers as the installed package.
#
#   bash packaging/test_built_app.sh [APP_FOLDER] [GROUP_FOLDER]
#
# APP_FOLDER defaults to dist/mocap-studio; GROUP_FOLDER to a real recording group in
# ../shared/data beside the repository (the comparison is skipped, saying so, when absent).
# Runs with a fresh, empty cache (XDG_CACHE_HOME in a temporary folder), so the first run also
# measures numba's compile time in the frozen app; the second run shows the cache being reused.
# Needs xvfb-run and, for the comparison, `python` with mocap_studio installed.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
app="$(cd "${1:-$repo/dist/mocap-studio}" && pwd)"
group="${2:-$repo/../shared/data/shorin_ryu/session1/mae_geri_left}"
executable="$app/mocap-studio"
python_bin="${PYTHON:-python}"
work="$(mktemp -d "${TMPDIR:-/tmp}/mocap-studio-built-test.XXXXXX")"
export XDG_CACHE_HOME="$work/cache"
unset NUMBA_CACHE_DIR
export MOCAP_STUDIO_SMOKE_TIMEOUT="${MOCAP_STUDIO_SMOKE_TIMEOUT:-600}"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
seconds_since() { python3 -c "import sys, time; print(f'{time.time() - float(sys.argv[1]):.1f}')" "$1"; }
now() { python3 -c 'import time; print(time.time())'; }

[ -x "$executable" ] || { echo "test_built_app.sh: $executable not found; build first (bash packaging/build.sh)" >&2; exit 2; }
command -v xvfb-run >/dev/null || { echo "test_built_app.sh: xvfb-run is needed (apt-get install xvfb)" >&2; exit 2; }

echo "== version"
version="$("$executable" --version)"
echo "$version"
expected="mocap-studio $("$python_bin" -c 'import mocap_studio; print(mocap_studio.__version__)' 2>/dev/null || sed -n 's/^__version__ = "\(.*\)"/\1/p' "$repo/mocap_studio/__init__.py")"
[ "$version" = "$expected" ] || fail "--version says '$version', the package is '$expected'"

smoke() {  # smoke OUT.png LOG: one smoke run on the demo dataset
    xvfb-run -a -s "-screen 0 1920x1080x24" "$executable" --demo --smoke-test "$1" > "$2" 2>&1
}
check_png() {  # a real screenshot: PNG, window-sized, not one flat colour
    "$python_bin" - "$1" <<'PY'
import struct, sys, zlib
path = sys.argv[1]
data = open(path, "rb").read()
if data[:8] != b"\x89PNG\r\n\x1a\n":
    sys.exit(f"{path}: not a PNG")
width, height = struct.unpack(">II", data[16:24])
if width < 800 or height < 500:
    sys.exit(f"{path}: {width}×{height}, smaller than the window")
try:
    from PySide6.QtGui import QImage
except ImportError:
    print(f"{path}: PNG {width}×{height}")
    sys.exit(0)
image = QImage(path)
colours = {image.pixel(x, y) for x in range(0, width, 7) for y in range(0, height, 7)}
if len(colours) < 50:
    sys.exit(f"{path}: only {len(colours)} colours; a blank or unrendered window?")
print(f"{path}: PNG {width}×{height}, {len(colours)} distinct colours in a 1/7 sample")
PY
}

[ -f "$app/_internal/mocap_studio/resources/icon.png" ] || fail "the window icon is not in the bundle"
[ -f "$app/share/mocap-studio.desktop" ] && [ -x "$app/install-desktop-entry.sh" ] || fail "the desktop entry or its installer is not in the folder"

echo "== a fresh user profile: the first averaging of a demo group, then the second"
"$executable" demo-data "$work/demo" > /dev/null || fail "demo-data exited $?"
demo_group="$work/demo/kicks/mae_geri_right"
rm -rf "$XDG_CACHE_HOME"
start=$(now)
"$executable" average "$demo_group" --out "$work/demo-first" --quiet || fail "the first average exited $?"
first=$(seconds_since "$start")
start=$(now)
"$executable" average "$demo_group" --out "$work/demo-second" --quiet || fail "the second average exited $?"
second=$(seconds_since "$start")
echo "fresh profile, demo group $demo_group: first averaging $first s, second $second s (process start included)"
python3 -c 'import sys; first, second = map(float, sys.argv[1:]); sys.exit(first > max(3.0, 1.5 * second))' "$first" "$second" \
    || fail "the first averaging ($first s) took longer than the second ($second s): the shipped kernels were not used"
rm -rf "$XDG_CACHE_HOME"

echo "== smoke test on the demo dataset (fresh profile: the shipped kernels are installed at start)"
start=$(now)
if smoke "$work/smoke1.png" "$work/smoke1.log"; then
    echo "first run: $(seconds_since "$start") s"
    check_png "$work/smoke1.png" || fail "first smoke screenshot"
else
    fail "smoke test exited $?"; tail -20 "$work/smoke1.log"
fi
cache_files=$(find "$XDG_CACHE_HOME/mocap-studio/numba" -name '*.nbi' 2>/dev/null | wc -l)
echo "numba cache: $cache_files index files under $XDG_CACHE_HOME/mocap-studio/numba"
[ "$cache_files" -gt 0 ] || fail "the frozen app wrote no numba cache into $XDG_CACHE_HOME/mocap-studio/numba"
start=$(now)
if smoke "$work/smoke2.png" "$work/smoke2.log"; then
    echo "second run (warm cache): $(seconds_since "$start") s"
    check_png "$work/smoke2.png" || fail "second smoke screenshot"
else
    fail "second smoke test exited $?"; tail -20 "$work/smoke2.log"
fi
mkdir -p "$repo/build"
cp "$work/smoke1.png" "$repo/build/built-app-smoke.png" 2>/dev/null && echo "screenshot kept at build/built-app-smoke.png"

echo "== averaging a real group: built app against the installed package"
if [ -d "$group" ]; then
    rm -rf "$XDG_CACHE_HOME/mocap-studio/numba"
    start=$(now)
    "$executable" average "$group" --lcac flagged --out "$work/built/templates" --report "$work/built/report.json" --quiet \
        || fail "the built app's average exited $?"
    echo "built app, empty numba cache: $(seconds_since "$start") s"
    start=$(now)
    "$executable" average "$group" --lcac flagged --out "$work/built_warm/templates" --report "$work/built_warm/report.json" --quiet \
        || fail "the built app's second average exited $?"
    echo "built app, warm numba cache: $(seconds_since "$start") s"
    (cd "$work" && XDG_CACHE_HOME="$work/cache-installed" "$python_bin" -m mocap_studio average "$group" --lcac flagged \
        --out "$work/installed/templates" --report "$work/installed/report.json" --quiet) \
        || fail "the installed package's average exited $?"
    "$python_bin" "$repo/packaging/compare_average_outputs.py" "$work/built" "$work/installed" || fail "numbers differ"

    dataset="$(dirname "$group")"
    echo "== the window on the real dataset folder $dataset (smoke test: first group averaged, LCAC, viewer)"
    if xvfb-run -a -s "-screen 0 1920x1080x24" "$executable" "$dataset" --smoke-test "$work/real.png" > "$work/real.log" 2>&1; then
        check_png "$work/real.png" || fail "real-dataset screenshot"
        cp "$work/real.png" "$repo/build/built-app-real-dataset.png" && echo "screenshot kept at build/built-app-real-dataset.png"
    else
        fail "smoke test on $dataset exited $?"; tail -20 "$work/real.log"
    fi

    echo "== the jobs that need bundled binaries: heatmaps (matplotlib) and video (VTK off-screen, ffmpeg)"
    "$executable" evaluate "$work/built/report.json" --figures "$work/figures" > "$work/evaluate.log" 2>&1 \
        || { fail "evaluate exited $?"; tail -5 "$work/evaluate.log"; }
    figures=$(find "$work/figures" -name '*.png' 2>/dev/null | wc -l)
    echo "evaluate: $figures heatmap PNGs"
    [ "$figures" -gt 0 ] || fail "evaluate wrote no heatmaps"
    xvfb-run -a -s "-screen 0 1920x1080x24" "$executable" video "$group" --out "$work/group.mp4" --size 320x240 --quiet \
        > "$work/video.log" 2>&1 || { fail "video exited $?"; tail -5 "$work/video.log"; }
    if [ -s "$work/group.mp4" ] && head -c 12 "$work/group.mp4" | grep -q ftyp; then
        echo "video: $(du -h "$work/group.mp4" | cut -f1) MP4"
    else
        fail "video wrote no MP4"
    fi
else
    echo "skipped: no real group at $group"
fi

if [ "$failures" -eq 0 ]; then
    echo "== built app OK ($app, $(du -sh "$app" | cut -f1)); work files in $work"
else
    echo "== $failures check(s) failed; logs and outputs in $work"
    exit 1
fi

#!/usr/bin/env bash
# Install MoCap Studio's menu entry and icon for the current user (no root needed).
#
#   bash packaging/install-desktop-entry.sh [APP_FOLDER]      # from the repository
#   dist/mocap-studio/install-desktop-entry.sh                # from a built (or copied) folder
#   ... --uninstall                                           # remove what this installed
#
# APP_FOLDER is the built one-folder application (default: dist/mocap-studio beside this script's
# repository, or the folder this script sits in). The entry's Exec and TryExec point at the
# executable's absolute path, so the folder must stay where it is when installed; run this
# again after moving it.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
data_home="${XDG_DATA_HOME:-$HOME/.local/share}"
applications="$data_home/applications"
icons="$data_home/icons/hicolor"
entry_name="mocap-studio.desktop"
sizes="256 128 64 48 32"

uninstall=0
app=""
for argument in "$@"; do
    case "$argument" in
        --uninstall) uninstall=1 ;;
        -h|--help) sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) app="$argument" ;;
    esac
done

refresh_caches() {
    # only caches that already exist: a new, later stale cache would hide other apps' entries and icons
    if [ -f "$applications/mimeinfo.cache" ] && command -v update-desktop-database >/dev/null 2>&1; then
        update-desktop-database -q "$applications" || true
    fi
    if [ -f "$icons/icon-theme.cache" ] && command -v gtk-update-icon-cache >/dev/null 2>&1; then
        gtk-update-icon-cache -q -t "$icons" 2>/dev/null || true
    fi
}

if [ "$uninstall" = 1 ]; then
    rm -f "$applications/$entry_name" "$icons/scalable/apps/mocap-studio.svg"
    for size in $sizes; do rm -f "$icons/${size}x${size}/apps/mocap-studio.png"; done
    refresh_caches
    echo "removed the MoCap Studio menu entry and icons from $data_home"
    exit 0
fi

# where the entry, icons and executable are: a built folder carries them in share/, a checkout in resources/
if [ -f "$here/share/$entry_name" ]; then
    resources="$here/share"
    app="${app:-$here}"
else
    resources="$(cd "$here/.." && pwd)/resources"
    app="${app:-$(cd "$here/.." && pwd)/dist/mocap-studio}"
fi
if [ ! -d "$app" ]; then
    echo "install-desktop-entry.sh: $app: no such folder (build it first: bash packaging/build.sh)" >&2
    exit 2
fi
app="$(cd "$app" && pwd)"
executable="$app/mocap-studio"
if [ ! -x "$executable" ]; then
    echo "install-desktop-entry.sh: $executable: not an executable; is $app a built MoCap Studio folder?" >&2
    exit 2
fi
for needed in "$resources/$entry_name" "$resources/mocap-studio.svg"; do
    if [ ! -f "$needed" ]; then
        echo "install-desktop-entry.sh: $needed is missing" >&2
        exit 2
    fi
done

mkdir -p "$applications" "$icons/scalable/apps"
for size in $sizes; do
    mkdir -p "$icons/${size}x${size}/apps"
    install -m 644 "$resources/icons/${size}x${size}/mocap-studio.png" "$icons/${size}x${size}/apps/mocap-studio.png"
done
install -m 644 "$resources/mocap-studio.svg" "$icons/scalable/apps/mocap-studio.svg"

# Exec/TryExec need the absolute path (the folder is not on PATH); quote it in case it has spaces
quoted_executable="\"${executable//\"/\\\"}\""
entry="$(mktemp --suffix=.desktop "$applications/.mocap-studio.XXXXXX")"
trap 'rm -f "$entry"' EXIT
sed -e "s|^Exec=mocap-studio|Exec=$quoted_executable|" -e "s|^TryExec=.*|TryExec=$executable|" \
    "$resources/$entry_name" > "$entry"
if command -v desktop-file-validate >/dev/null 2>&1; then
    desktop-file-validate "$entry"
fi
chmod 644 "$entry"
mv -f "$entry" "$applications/$entry_name"
trap - EXIT
refresh_caches
echo "installed $applications/$entry_name (runs $executable) and icons under $icons"

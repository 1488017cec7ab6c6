#!/usr/bin/env bash
# Screenshot of the studio under a virtual X server (software OpenGL: Mesa llvmpipe).
# Needs: apt-get install -y xvfb imagemagick. Writes screenshots/studio.png.
# Usage: scripts/screenshot_studio.sh [path/to/task2morph]   (default: target/release/task2morph)
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-${CARGO_TARGET_DIR:-target}/release/task2morph}"
display=":${SCREENSHOT_DISPLAY:-97}"
Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp &
xvfb_pid=$!
trap 'kill "$app_pid" 2>/dev/null || true; kill "$xvfb_pid" 2>/dev/null || true' EXIT
sleep 1
DISPLAY="$display" LIBGL_ALWAYS_SOFTWARE=1 WINIT_UNIX_BACKEND=x11 "$bin" studio &
app_pid=$!
sleep "${SCREENSHOT_WAIT:-6}"
mkdir -p screenshots
DISPLAY="$display" import -window root screenshots/studio.png
echo "wrote screenshots/studio.png"

#!/usr/bin/env bash
# Screenshots of the studio under a virtual X server (software OpenGL: Mesa llvmpipe), driven with
# xdotool at the 1280x800 layout: each scenario, a Flip Box fine-tune in progress (plots and
# playback), the mapping view and Compare; then the studio started on Turn Wheel and on Flip Box
# with the hexagonal prism OBJ on the box's hinge (`studio --scenario ... --object ...`).
# Writes screenshots/studio*.png.
# Needs: apt-get install -y xvfb xdotool imagemagick.
# Usage: scripts/screenshot_studio.sh [path/to/task2morph]   (default: target/release/task2morph)
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-${CARGO_TARGET_DIR:-target}/release/task2morph}"
display=":${SCREENSHOT_DISPLAY:-97}"
# a fresh home: the studio neither restores nor overwrites the user's remembered state.
home="$(mktemp -d)"
Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp &
xvfb_pid=$!
app_pid=
trap 'kill "$app_pid" 2>/dev/null || true; kill "$xvfb_pid" 2>/dev/null || true; rm -rf "$home"' EXIT
sleep 1
export DISPLAY="$display"
HOME="$home" XDG_DATA_HOME="$home/data" LIBGL_ALWAYS_SOFTWARE=1 WINIT_UNIX_BACKEND=x11 "$bin" studio &
app_pid=$!
sleep "${SCREENSHOT_WAIT:-6}"
mkdir -p screenshots

# click at x y, then wait.
click() {
    xdotool mousemove "$1" "$2" click 1
    sleep "${3:-1.5}"
}
# screenshot of the whole screen as an 8-bit palette PNG (small files).
shot() {
    import -window root "PNG8:screenshots/$1.png"
    echo "wrote screenshots/$1.png"
}

# the layout (points = pixels at scale 1): scenario tabs, Fine-tune, right panel tabs.
click 53 36
shot studio_finger_reach
click 222 36
shot studio_rotate_plank
click 137 36
shot studio
click 42 695 0.7
shot studio_fine_tune
sleep 4             # let the run end
click 1063 12 "${MAPPING_WAIT:-2}"     # Mapping tab (wait longer for ground-truth dots)
shot studio_mapping
click 1133 12 1     # Compare tab
click 1040 50 "${COMPARE_WAIT:-12}"    # Start compare
shot studio_compare

# The studio started from the command line: Turn Wheel, and a user's OBJ on Flip Box's hinge.
relaunch() {
    kill "$app_pid" 2>/dev/null || true
    wait "$app_pid" 2>/dev/null || true
    HOME="$home" XDG_DATA_HOME="$home/data" LIBGL_ALWAYS_SOFTWARE=1 WINIT_UNIX_BACKEND=x11 "$bin" studio "$@" &
    app_pid=$!
    sleep "${SCREENSHOT_WAIT:-6}"
}
relaunch --scenario turn-wheel
shot studio_turn_wheel
relaunch --scenario flip-box --object assets/objects/hex_prism.obj
shot studio_hex_prism_object

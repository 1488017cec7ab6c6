#!/usr/bin/env bash
# An animated GIF of dragging a task feature in the studio: Flip Box's box is dragged across the
# viewport and back (the hinge x and y sliders and the predicted finger follow). Xvfb + xdotool + ImageMagick, software OpenGL. Writes screenshots/drag_task.gif.
# Needs: apt-get install -y xvfb xdotool imagemagick.
# Usage: scripts/drag_task_gif.sh [path/to/task2morph]   (default: target/release/task2morph)
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-${CARGO_TARGET_DIR:-target}/release/task2morph}"
display=":${SCREENSHOT_DISPLAY:-98}"
home="$(mktemp -d)"
frames="$home/frames"
mkdir -p "$frames" screenshots
Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp &
xvfb_pid=$!
app_pid=
trap 'kill "$app_pid" 2>/dev/null || true; kill "$xvfb_pid" 2>/dev/null || true; rm -rf "$home"' EXIT
sleep 1
export DISPLAY="$display"
HOME="$home" XDG_DATA_HOME="$home/data" LIBGL_ALWAYS_SOFTWARE=1 WINIT_UNIX_BACKEND=x11 "$bin" studio &
app_pid=$!
sleep "${SCREENSHOT_WAIT:-6}"

n=0
# one frame of the left panel and the viewport.
frame() {
    sleep 0.25
    import -window root -crop 980x560+0+0 +repage "$frames/$(printf %03d "$n").png"
    n=$((n + 1))
}
# drag from (x0, y0) by (dx, dy) in `steps` moves, a frame after each.
drag() {
    local x0=$1 y0=$2 dx=$3 dy=$4 steps=$5
    xdotool mousemove "$x0" "$y0"
    sleep 0.2
    xdotool mousedown 1
    for i in $(seq 1 "$steps"); do
        xdotool mousemove "$((x0 + dx * i / steps))" "$((y0 + dy * i / steps))"
        frame
    done
    xdotool mouseup 1
    frame
}

frame
# the box (a point on its front face in the default Flip Box view, away from the face rings),
# left and back, then right.
drag "${BOX_X:-700}" "${BOX_Y:-530}" -160 -40 10
drag "$((${BOX_X:-700} - 160))" "$((${BOX_Y:-530} - 40))" 200 20 10
convert -delay 15 -loop 0 "$frames"/*.png -resize 55% -colors 48 -layers Optimize \
    screenshots/drag_task.gif
echo "wrote screenshots/drag_task.gif ($(stat -c %s screenshots/drag_task.gif) bytes)"

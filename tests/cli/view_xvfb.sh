#!/usr/bin/env bash
# The viewer starts under a virtual X server and its screenshot shows the tree and the panels.
# Usage: view_xvfb.sh <treesway> <source-dir>. Exit 77 (skipped) without Xvfb or ImageMagick.
set -euo pipefail
T="$1"
command -v xvfb-run >/dev/null || { echo "skip: xvfb-run not installed"; exit 77; }
command -v convert >/dev/null || { echo "skip: ImageMagick not installed"; exit 77; }
source "$2/tests/cli_lib.sh"
has_command "$T" view || { echo "skip: built without the viewer"; exit 77; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

# No display: a clear message that suggests 'treesway render', exit 1.
set +e
env -u DISPLAY -u WAYLAND_DISPLAY "$T" view --preset birch >"$dir/out" 2>&1
rc=$?
set -e
[ "$rc" -eq 1 ] || { echo "FAIL: no display gave exit $rc, want 1"; cat "$dir/out"; exit 1; }
grep -q "treesway render" "$dir/out" || { echo "FAIL: message does not suggest 'treesway render'"; cat "$dir/out"; exit 1; }

xvfb-run -a -s "-screen 0 1280x800x24" "$T" view --preset birch --size 1280x720 --screenshot "$dir/shot.png" --frames 30 \
  >"$dir/log" 2>&1 || { echo "FAIL: viewer under Xvfb"; cat "$dir/log"; exit 1; }
[ -s "$dir/shot.png" ] || { echo "FAIL: no screenshot"; exit 1; }
size=$(identify -format "%wx%h" "$dir/shot.png")
[ "$size" = "1280x720" ] || { echo "FAIL: screenshot is $size, want 1280x720"; exit 1; }

# Pixel statistics of regions (ImageMagick 'fx' means, 0..1):
mean() { convert "$dir/shot.png" -crop "$1" +repage -format "%[fx:$2]" info:; }
# The panels (left and top right) are ImGui's dark blue-grey: dark, with blue above red.
panel_lum=$(mean 300x400+20+60 "mean")
panel_blue=$(mean 300x400+20+60 "mean.b-mean.r")
# The tree in the middle, above the horizon: there the background is sky, whose blue always
# exceeds its green, so pixels with green above blue are leaves (the sky alone gives 0).
tree_frac=$(convert "$dir/shot.png" -crop 240x220+520+60 +repage -fx "g>b+0.02" -format "%[fx:mean]" info:)
echo "panel luminance $panel_lum, panel blue-red $panel_blue, tree pixels above the horizon: $tree_frac"
awk -v l="$panel_lum" -v b="$panel_blue" 'BEGIN { exit !(l < 0.35 && b > 0.02) }' || { echo "FAIL: no ImGui panel at the left"; exit 1; }
awk -v f="$tree_frac" 'BEGIN { exit !(f > 0.01) }' || { echo "FAIL: no tree in the middle (fraction $tree_frac)"; exit 1; }
echo "ok"

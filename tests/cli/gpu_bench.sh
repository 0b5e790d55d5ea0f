#!/usr/bin/env bash
# bench/gpu.sh runs end to end here (llvmpipe, a tiny frame, two forest sizes; not timed): it
# finds the benchmark in the build, picks the EGL device, prints the card and one row per
# tree count. Usage: gpu_bench.sh <treesway> <source-dir>. Exit 77 without the benchmark or EGL.
set -euo pipefail
T="$1"
src="$2"
build="$(cd "$(dirname "$T")" && pwd)"
[ -x "$build/bench/render_bench" ] || { echo "skip: no bench/render_bench in $build"; exit 77; }
command -v python3 >/dev/null || { echo "skip: no python3"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
# EGL's own choice first (Mesa surfaceless), then device 0 of the device platform.
for device in "" 0; do
  if ! NO_BUILD=1 SIZE=64x36 COUNTS="1 100" TREESWAY_EGL_DEVICE="$device" bash "$src/bench/gpu.sh" "$build" >"$out" 2>&1; then
    if grep -q "headless OpenGL\|TREESWAY_EGL_DEVICE" "$out" && [ -n "$device" ]; then
      echo "note: EGL device $device unavailable here: $(grep -m1 -i "egl" "$out")"
      continue
    fi
    grep -q "headless OpenGL" "$out" && { echo "skip: no EGL"; exit 77; }
    cat "$out"; fail "gpu.sh (device '$device')"
  fi
  cat "$out"
  grep -q "^card: OpenGL" "$out" || fail "no card line"
  grep -q "frame 64x36" "$out" || fail "the size was not passed"
  for n in 1 100; do
    grep -Eq "^ +$n +[0-9.]+ +[0-9.]+ +[0-9]+ +[0-9]+" "$out" || fail "no row for $n trees"
  done
  # 100 trees: draw calls stay bounded (sky, ground, 2 passes x 3 species x (2 mesh parts + impostor)).
  draws=$(awk '$1 == 100 { print $4 }' "$out")
  [ "$draws" -le 20 ] || fail "$draws draw calls for 100 trees"
done
echo "gpu_bench: ok"

#!/usr/bin/env bash
# Frame times of forests on a GPU, in one run: builds the render benchmark, then draws
# 1 / 100 / 1,000 / 10,000 trees of three species (spruce, pine, birch) at 1920x1080, EGL
# headless, with the default camera framing the whole scene (culling, levels of detail,
# impostors as `treesway render` draws them), and prints the frame times with the card
# (GL_RENDERER) that drew them. Record the output in bench/results/render.md.
#
#   bench/gpu.sh [BUILD_DIR]          (default: build-gpu, configured Release if missing)
#
# Environment:
#   TREESWAY_EGL_DEVICE  EGL device index (default 0: on an NVIDIA machine the first GPU; the
#                        driver lists its GPUs before any software device). Set it to "" to let
#                        EGL choose (Mesa's surfaceless platform first: llvmpipe where Mesa is
#                        installed). The list: the script prints it when eglinfo is present.
#   SIZE                 frame WIDTHxHEIGHT (default 1920x1080)
#   COUNTS               tree counts (default "1 100 1000 10000")
#   NO_BUILD=1           use BUILD_DIR as it is
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build-gpu}"
size="${SIZE:-1920x1080}"
counts="${COUNTS:-1 100 1000 10000}"
export TREESWAY_EGL_DEVICE="${TREESWAY_EGL_DEVICE-0}"
export TREESWAY_BENCH_SIZE="$size"

if [[ "${NO_BUILD:-0}" != 1 ]]; then
  if [[ ! -f "$build/CMakeCache.txt" ]]; then
    cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  fi
  cmake --build "$build" -j"$(nproc)" --target render_bench >/dev/null
fi
bench="$build/bench/render_bench"
[[ -x "$bench" ]] || { echo "gpu.sh: $bench was not built (TREESWAY_BUILD_BENCH / TREESWAY_BUILD_RENDER off?)" >&2; exit 1; }

echo "machine: $(uname -srm), $(nproc) cores"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | sed 's/^/gpu: /' || true
command -v eglinfo >/dev/null && eglinfo -B 2>/dev/null | grep -iE "device|renderer string" | head -8 | sed 's/^/egl: /' || true
echo "EGL device: ${TREESWAY_EGL_DEVICE:-(chosen by EGL)}, frame $size"
filter="BM_ForestFrame/($(echo $counts | tr ' ' '|'))/"
json="$(mktemp)"
trap 'rm -f "$json"' EXIT
"$bench" --benchmark_filter="$filter" --benchmark_format=json --benchmark_out="$json" --benchmark_out_format=json >/dev/null
python3 - "$json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
rows = [b for b in d["benchmarks"] if b.get("run_type", "iteration") == "iteration"]
if rows:
    print("card:", rows[0].get("label", "?"))
print(f"{'trees':>6} {'ms/frame':>9} {'fps':>7} {'draws':>5} {'in view':>7} {'full':>5} {'lod1':>5} {'lod2':>5} {'impostor':>8} {'matrices':>9}")
for b in rows:
    n = b["name"].split("/")[1]
    ms = b["real_time"] if b.get("time_unit") == "ms" else b["real_time"] / 1e6
    print(f"{n:>6} {ms:9.2f} {1000.0 / ms:7.1f} {int(b['draw_calls']):5d} {int(b['visible']):7d} {int(b['full']):5d} "
          f"{int(b['lod1']):5d} {int(b['lod2']):5d} {int(b['impostor']):8d} {int(b['matrices']):9d}")
PY

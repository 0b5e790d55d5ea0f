#!/bin/bash
# No AVX code outside the SIMD kernels: the program runs on any x86-64 CPU because only the
# kernel objects (src/sim/kernels_avx2.cpp, kernels_avx512.cpp) are built with -mavx2 /
# -mavx512f and are called only after CPUID said yes (sim::sway_kernels). An inline function
# that the AVX objects and a baseline object both emit could be merged by the linker into the
# AVX copy and then run on a CPU without AVX; a global -march flag would do the same
# everywhere. So: every function of the linked program that touches a ymm or zmm register
# must be a kernel (its lane type F8 / F16, or named *_avx2 / *_avx512), or a lane helper of
# the kernels' headers: those live in lanes::(anonymous namespace), so they have internal
# linkage, exist only in the AVX objects that include them and cannot be merged into baseline
# code. (A Debug build emits them out of line: F8::load, operator+(F8, F8), I8::set, ...)
# usage: simd_isolation.sh <path-to-treesway> <source-dir>
set -u
T="$1"
case "$(uname -m)" in x86_64 | amd64) ;; *) echo "SKIP: not x86-64, no AVX kernels"; exit 77 ;; esac
command -v objdump >/dev/null || { echo "SKIP: objdump (binutils) not installed"; exit 77; }
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
objdump -d --no-show-raw-insn -C "$T" >"$W/dis.txt" || { echo "FAIL: objdump $T"; exit 1; }
# Function name of every instruction that uses a ymm/zmm register, once per function.
awk '/^[0-9a-f]+ <.*>:$/ { name = $0; sub(/^[0-9a-f]+ </, "", name); sub(/>:$/, "", name) }
     /%[yz]mm[0-9]/ { if (!(name in seen)) { seen[name] = 1; print name } }' "$W/dis.txt" >"$W/wide.txt"
kernels=$(grep -cE 'lanes::\(anonymous namespace\)::F(8|16)>|_avx(2|512)\(' "$W/wide.txt")
leaks=$(grep -vE 'lanes::\(anonymous namespace\)::|_avx(2|512)\(' "$W/wide.txt")
if [ -n "$leaks" ]; then
  echo "FAIL: AVX instructions outside the SIMD kernels (would crash on a CPU without AVX):"
  echo "$leaks" | head -20
  exit 1
fi
# Not vacuous: the kernels themselves are there and do use the wide registers.
[ "$kernels" -ge 4 ] || { echo "FAIL: only $kernels AVX kernel functions found; were the kernels built for AVX?"; exit 1; }
echo "ok: $kernels functions use ymm/zmm registers, all of them SIMD kernels"

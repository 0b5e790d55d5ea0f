#!/bin/bash
# treesway simulate as a user runs it: outputs, determinism across threads, bad input -> exit 2.
# usage: simulate_cli.sh <path-to-treesway> <source-dir>
set -u
T="$1"
SRC="$2"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# A short run writes CSV, SVG and a summary with the dominant frequency.
"$T" simulate --preset birch --duration 20 --dt 0.04 --csv "$W/a.csv" --plot "$W/a.svg" -q >"$W/out.txt" 2>"$W/err.txt" ||
  fail "simulate failed: $(cat "$W/err.txt")"
grep -q "dominant sway frequency" "$W/out.txt" || fail "no dominant frequency line: $(cat "$W/out.txt")"
grep -q "peak top displacement" "$W/out.txt" || fail "no peak displacement line"
head -1 "$W/a.csv" | grep -q "^time_s,tree0_wind_mps,tree0_top_m" || fail "CSV header: $(head -1 "$W/a.csv")"
rows=$(($(wc -l <"$W/a.csv") - 1))
[ "$rows" -eq 501 ] || fail "expected 501 CSV rows (t = 0 .. 20 s at 0.04 s), got $rows"
grep -q "<svg" "$W/a.svg" || fail "not an SVG"

# The same run at 1 and 2 threads gives the same numbers.
"$T" simulate --scene "$SRC/scenes/forest.toml" --duration 2 --dt 0.05 --threads 1 --csv "$W/t1.csv" -q >/dev/null ||
  fail "forest scene at 1 thread"
"$T" simulate --scene "$SRC/scenes/forest.toml" --duration 2 --dt 0.05 --threads 2 --csv "$W/t2.csv" -q >/dev/null ||
  fail "forest scene at 2 threads"
cmp -s "$W/t1.csv" "$W/t2.csv" || fail "1 and 2 threads differ"

# The SIMD kernels and the portable ones give the same numbers (TREESWAY_SIMD lowers the
# choice; the summary names the kernels that ran).
"$T" simulate --scene "$SRC/scenes/forest.toml" --duration 2 --dt 0.05 --threads 2 --csv "$W/simd.csv" >"$W/simd.txt" ||
  fail "forest scene, default kernels"
TREESWAY_SIMD=portable "$T" simulate --scene "$SRC/scenes/forest.toml" --duration 2 --dt 0.05 --threads 2 \
  --csv "$W/portable.csv" >"$W/portable.txt" || fail "forest scene, portable kernels"
grep -q "portable kernels" "$W/portable.txt" || fail "TREESWAY_SIMD=portable not used: $(grep speed "$W/portable.txt")"
grep -qE "(avx512|avx2|portable) kernels" "$W/simd.txt" || fail "the summary does not name the kernels"
cmp -s "$W/simd.csv" "$W/portable.csv" || fail "SIMD and portable kernels differ"
cmp -s "$W/simd.csv" "$W/t2.csv" || fail "the same run twice differs"

# The paper solver runs too.
"$T" simulate --preset birch --solver paper --duration 4 --dt 0.02 -q >/dev/null || fail "paper solver"

# Bad input: exit code 2 and a message naming what is wrong.
expect2() {
  local what="$1" pattern="$2"
  shift 2
  "$T" simulate "$@" -q >/dev/null 2>"$W/e.txt"
  local rc=$?
  [ $rc -eq 2 ] || fail "$what: exit code $rc, expected 2 ($(cat "$W/e.txt"))"
  grep -q -- "$pattern" "$W/e.txt" || fail "$what: message lacks '$pattern': $(cat "$W/e.txt")"
}
expect2 "dt zero" "--dt" --preset birch --dt 0
expect2 "dt negative" "--dt" --preset birch --dt -0.1
expect2 "dt too large (beam)" "too large" --preset birch --dt 0.5
expect2 "dt too large (paper)" "paper" --preset birch --solver paper --dt 0.08
expect2 "dt nan" "--dt" --preset birch --dt nan
expect2 "duration" "--duration" --preset birch --duration -5
expect2 "duration inf" "--duration" --preset birch --duration inf
expect2 "unknown solver" "solver" --preset birch --solver verlet
expect2 "unknown preset" "birch" --preset no-such-tree
expect2 "branch index" "--branch-tip" --preset birch --branch-tip 999999 --duration 1
expect2 "too many samples" "max-frames" --preset birch --duration 3600 --dt 0.01
printf '[[tree]]\npreset = "birch"\nheigth = 3\n' >"$W/bad.toml"
expect2 "unknown scene key" "bad.toml:3" --scene "$W/bad.toml"
printf '[sim]\nair_density = 0\n[[tree]]\npreset = "birch"\n' >"$W/bad2.toml"
expect2 "air density" "bad2.toml:2" --scene "$W/bad2.toml"
expect2 "missing scene" "nowhere.toml" --scene "$W/nowhere.toml"
echo "simulate CLI: all checks passed"

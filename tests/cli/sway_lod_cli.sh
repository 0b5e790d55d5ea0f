#!/bin/bash
# Sway LOD from the command line (docs/scene-format.md "[lod]", simulate --viewpoint): the
# summary's segments and level counts, determinism across threads with LOD on, and bad flags
# and scene keys -> exit 2 with file:line: key.
# usage: sway_lod_cli.sh <path-to-treesway> <source-dir>
set -u
T="$1"
SRC="$2"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# scenes/forest.toml: spruces on a 7 m grid around the origin, pines near x = -28. An eye at
# x = 200 puts every tree beyond trunk_beyond (150 m): all at the trunk level.
"$T" simulate --scene "$SRC/scenes/forest.toml" --duration 1 --dt 0.05 --viewpoint 200,0,2 --threads 1 \
  --csv "$W/t1.csv" >"$W/out.txt" 2>"$W/err.txt" || fail "simulate --viewpoint: $(cat "$W/err.txt")"
grep -q "sway LOD: viewpoint 200.00, 0.00, 2.00 m; segments simulated per step" "$W/out.txt" ||
  fail "no sway LOD line: $(cat "$W/out.txt")"
grep -q "trees at full 0, branches 0, trunk 23" "$W/out.txt" || fail "level counts: $(grep 'sway LOD' "$W/out.txt")"
grep -q "kB per instance" "$W/out.txt" || fail "no memory line"
"$T" simulate --scene "$SRC/scenes/forest.toml" --duration 1 --dt 0.05 --viewpoint 200,0,2 --threads 2 \
  --csv "$W/t2.csv" -q >/dev/null || fail "2 threads"
cmp -s "$W/t1.csv" "$W/t2.csv" || fail "1 and 2 threads differ with sway LOD"
# Without a viewpoint every tree is at full detail.
"$T" simulate --scene "$SRC/scenes/forest.toml" --duration 0.2 --dt 0.05 >"$W/none.txt" 2>/dev/null || fail "no viewpoint"
grep -q "viewpoint none (every automatic tree at full detail).*(100.0 %); trees at full 23, branches 0, trunk 0" \
  "$W/none.txt" || fail "default: $(grep 'sway LOD' "$W/none.txt")"

expect_2() {  # expect exit 2 and a message matching $1 from the rest of the arguments
  local want="$1"
  shift
  "$@" >"$W/o.txt" 2>"$W/e.txt"
  local rc=$?
  [ "$rc" -eq 2 ] || fail "exit $rc (want 2) for: $* ($(cat "$W/e.txt"))"
  grep -q -- "$want" "$W/e.txt" || fail "message for $*: want '$want', got: $(cat "$W/e.txt")"
}
expect_2 "--viewpoint" "$T" simulate --preset birch --duration 1 --viewpoint 1,2
expect_2 "--viewpoint" "$T" simulate --preset birch --duration 1 --viewpoint 1,2,x
expect_2 "--viewpoint" "$T" simulate --preset birch --duration 1 --viewpoint 1,2,inf

scene() {
  printf '[[tree]]\npreset = "birch"\n%s\n' "$1" >"$W/s.toml"
}
scene 'sway_lod = "medium"'
expect_2 "s.toml:3.*sway_lod" "$T" simulate --scene "$W/s.toml" --duration 1
printf '[[tree]]\npreset = "birch"\n[lod]\ntrunk_beyond = 10.0\n' >"$W/s.toml"
expect_2 "s.toml:4.*trunk_beyond" "$T" simulate --scene "$W/s.toml" --duration 1
printf '[[tree]]\npreset = "birch"\n[lod]\nblend_time = -1\n' >"$W/s.toml"
expect_2 "s.toml:4.*blend_time" "$T" simulate --scene "$W/s.toml" --duration 1
printf '[[tree]]\npreset = "birch"\n[lod]\nfar = 3\n' >"$W/s.toml"
expect_2 "s.toml:4.*far" "$T" simulate --scene "$W/s.toml" --duration 1
printf '[forest]\nrows = 2\ncolumns = 2\n[[forest.species]]\npreset = "oak"\nweight = 0\n' >"$W/s.toml"
expect_2 "s.toml:6.*weight" "$T" simulate --scene "$W/s.toml" --duration 1
printf '[forest]\npreset = "oak"\n[[forest.species]]\npreset = "pine"\n' >"$W/s.toml"
expect_2 "s.toml:2.*preset" "$T" simulate --scene "$W/s.toml" --duration 1
echo "sway_lod_cli: ok"

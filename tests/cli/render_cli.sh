#!/usr/bin/env bash
# treesway render as a user runs it: --frames splits are frame-exact, the outputs it writes,
# and bad input (limits, ffmpeg missing, unreadable leaf texture) fails clearly, leaving nothing.
# Usage: render_cli.sh <treesway> <source-dir>. Exit 77 (skipped) when there is no renderer or EGL.
set -euo pipefail
T="$1"
source "$2/tests/cli_lib.sh"
has_command "$T" render || { echo "skip: built without the renderer"; exit 77; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
common=(--preset birch --size 96x72 --fps 10 --duration 1 --shadow-map 512 -q)

# A still first: no EGL here means skip, not fail.
if ! "$T" render "${common[@]}" -o "$dir/still.png" 2>"$dir/err"; then
  grep -q "headless OpenGL" "$dir/err" && { echo "skip: no EGL: $(cat "$dir/err")"; exit 77; }
  cat "$dir/err"; fail "still"
fi
[ -s "$dir/still.png" ] || fail "no still written"

# --frames: frames 0..9 in one run and as 0:4 + 4:10 in two runs are the same bytes.
mkdir -p "$dir/all" "$dir/split"
"$T" render "${common[@]}" -o "$dir/all/%03d.png"
"$T" render "${common[@]}" -o "$dir/split/%03d.png" --frames 0:4
"$T" render "${common[@]}" -o "$dir/split/%03d.png" --frames 4:10
[ "$(ls "$dir/all" | wc -l)" -eq 10 ] || fail "expected 10 frames, got $(ls "$dir/all")"
for f in "$dir"/all/*.png; do cmp -s "$f" "$dir/split/$(basename "$f")" || fail "frame $(basename "$f") differs between split and whole runs"; done
cmp -s "$dir/all/000.png" "$dir/all/009.png" && fail "the tree did not move in a second of wind"

# Zero wind: frames 1 to 9 are identical; in a strong wind the first and last differ a lot.
mkdir -p "$dir/calm"
"$T" render "${common[@]}" --wind-speed 0 -o "$dir/calm/%03d.png"
if command -v compare >/dev/null; then
  # From frame 1 on: the first step from the rest pose settles by well under a micrometre
  # (treesway simulate: 0.0000 m), enough to flip an edge pixel or two of a dense crown.
  calm=$(compare -metric AE -fuzz 5% "$dir/calm/001.png" "$dir/calm/009.png" null: 2>&1 || true)
  windy=$(compare -metric AE -fuzz 5% "$dir/all/000.png" "$dir/all/009.png" null: 2>&1 || true)
  echo "pixels changed over 1 s: calm $calm, default wind $windy"
  [ "${calm%%.*}" -eq 0 ] || fail "zero wind moved $calm pixels"
  [ "${windy%%.*}" -gt 20 ] || fail "wind moved only $windy pixels"
fi

# Video and GIF through ffmpeg, when it is installed.
if command -v ffmpeg >/dev/null; then
  "$T" render "${common[@]}" -o "$dir/sway.mp4"
  [ -s "$dir/sway.mp4" ] || fail "no mp4"
  "$T" render "${common[@]}" -o "$dir/sway.gif"
  [ -s "$dir/sway.gif" ] || fail "no gif"
  if command -v ffprobe >/dev/null; then
    n=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$dir/sway.mp4")
    [ "$n" -eq 10 ] || fail "mp4 has $n frames, want 10"
  fi
fi

expect() {  # expect <exit code> <text in stderr> <args...>
  local want="$1" text="$2"; shift 2
  set +e; "$T" "$@" >"$dir/out" 2>&1; local rc=$?; set -e
  [ "$rc" -eq "$want" ] || { cat "$dir/out"; fail "'$*' exited $rc, want $want"; }
  grep -q -- "$text" "$dir/out" || { cat "$dir/out"; fail "'$*' did not say '$text'"; }
}
# ffmpeg missing: exit 1, the message suggests PNG frames, no file and no temp file left.
TREESWAY_FFMPEG=/nonexistent/ffmpeg expect 1 "frames/%05d.png" render "${common[@]}" -o "$dir/nothing.mp4"
[ ! -e "$dir/nothing.mp4" ] || fail "a video was left behind"
[ -z "$(ls -A "$dir" | grep -i tmp || true)" ] || fail "temporary files left: $(ls -A "$dir")"
# Limits: sizes and frame counts.
expect 2 "max-image-side" render --preset birch --size 9000x100 -o "$dir/big.png"
expect 2 "max-frames" render --preset birch --duration 100 --fps 30 --max-frames 100 -o "$dir/long/%05d.png"
expect 2 "0 <= A < B <= 10" render "${common[@]}" --frames 5:20 -o "$dir/x/%03d.png"
expect 2 "--size" render --preset birch --size 12by4 -o "$dir/x.png"
expect 2 "allowed" render --preset birch -o "$dir/out.avi"
expect 2 "--camera" render --preset birch --camera sideways -o "$dir/x.png"
# An unreadable leaf texture.
echo "not a png" > "$dir/leaf.png"
expect 2 "--leaf-texture" render "${common[@]}" --leaf-texture "$dir/leaf.png" -o "$dir/y.png"
expect 2 "no such file" render "${common[@]}" --leaf-texture "$dir/missing.png" -o "$dir/y.png"
# --background transparent: a PNG with alpha (colour type 6), its crown fill printed; wrong
# uses are bad input.
out=$("$T" render "${common[@]}" --background transparent --crown-fill -o "$dir/alpha.png")
grep -qE "^crown fill: +0\.[0-9]{3} " <<<"$out" || fail "no crown fill line: $out"
[ "$(od -An -tu1 -j25 -N1 "$dir/alpha.png" | tr -d ' ')" = 6 ] || fail "transparent still is not RGBA"
expect 2 "allowed: sky, transparent" render "${common[@]}" --background clear -o "$dir/x.png"
expect 2 "PNG output" render "${common[@]}" --background transparent -o "$dir/x.gif"
expect 2 "--crown-fill" render "${common[@]}" --crown-fill -o "$dir/x.png"
[ ! -e "$dir/big.png" ] && [ ! -e "$dir/x.png" ] && [ ! -e "$dir/y.png" ] && [ ! -e "$dir/x.gif" ] || fail "bad input left a file"
echo "ok"

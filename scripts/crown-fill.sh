#!/usr/bin/env bash
# Crown fill of every preset (issue 11; docs/rendering.md "Crown fill"): renders each preset
# alone on a transparent background from the front ("front" camera: eye at the crown's
# mid-height, looking horizontally along +y, fov 45 deg, framing the tree with a margin),
# at rest (t = 0) and prints its crown fill, leaf area and crown LAI.
#
#   scripts/crown-fill.sh [BUILD_DIR [OUT_DIR]]     (defaults: build, out/crown-fill)
#
# The PNGs stay in OUT_DIR to look at. Extra flags for treesway render go in
# CROWN_FILL_FLAGS (e.g. CROWN_FILL_FLAGS="--size 1920x1080").
set -euo pipefail
build=${1:-build}
out=${2:-out/crown-fill}
bin="$build/treesway"
[ -x "$bin" ] || { echo "crown-fill.sh: $bin not found (build the treesway target first)" >&2; exit 2; }
mkdir -p "$out"
printf '%-8s %10s %12s %14s %10s\n' preset "crown fill" "leaf area" "crown area" "crown LAI"
for p in $("$bin" presets | awk '{print $1}'); do
  # shellcheck disable=SC2086
  fill=$("$bin" render --preset "$p" --background transparent --crown-fill --size 960x960 --duration 0.04 \
    --camera front -q ${CROWN_FILL_FLAGS:-} -o "$out/$p.png" | awk '/^crown fill:/ {print $3}')
  info=$("$bin" info --preset "$p")
  area=$(awk '/^leaf area:/ {print $3}' <<<"$info")
  proj=$(awk '/^crown projected:/ {print $3}' <<<"$info")
  lai=$(awk '/^crown LAI:/ {print $3}' <<<"$info")
  printf '%-8s %10s %10s m2 %12s m2 %10s\n' "$p" "$fill" "$area" "$proj" "$lai"
done

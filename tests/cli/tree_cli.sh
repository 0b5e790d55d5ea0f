#!/usr/bin/env bash
# The tree commands as a user runs them: generate, presets, info, ifs, and their bad input
# (non-zero exit, a clear message, no partial output file).
# Usage: bash tree_cli.sh <path-to-treesway> <source-dir>
set -u
ts="$1"; src="$2"
work="$(mktemp -d)"; trap 'chmod -R u+w "$work"; rm -rf "$work"' EXIT
fail=0
# die, expect
source "$src/tests/cli_lib.sh"

# --- help for every command ---
for c in generate presets info ifs; do
  expect 0 "Usage|usage" -- "$ts" "$c" --help
done

# --- presets: six species, one line each ---
out="$("$ts" presets)" || die "presets failed"
for p in spruce pine oak maple birch willow; do
  echo "$out" | grep -qE "^$p +[A-Z]" || die "presets lacks $p: $out"
done
[ "$(echo "$out" | wc -l)" -ge 6 ] || die "presets: fewer than 6 lines"
"$ts" presets --paths | grep -q "spruce.toml" || die "presets --paths shows no file"

# --- generate: OBJ + MTL + textures; the default preset is spruce ---
expect 0 "preset spruce" -- "$ts" generate -o "$work/tree.obj"
for f in tree.obj tree.mtl tree_bark.png tree_leaf.png; do
  [ -s "$work/$f" ] || die "generate did not write $f"
done
grep -q "^mtllib tree.mtl" "$work/tree.obj" || die "OBJ names no MTL"
grep -q "^f " "$work/tree.obj" || die "OBJ has no faces"

# determinism: same seed, same bytes; another seed, another tree
mkdir -p "$work/a" "$work/b" "$work/c"  # same file names: the OBJ names its MTL
"$ts" generate --preset oak --seed 5 -q -o "$work/a/oak.obj" || die "generate oak"
"$ts" generate --preset oak --seed 5 -q -o "$work/b/oak.obj" || die "generate oak again"
"$ts" generate --preset oak --seed 6 -q -o "$work/c/oak.obj" || die "generate oak seed 6"
cmp -s "$work/a/oak.obj" "$work/b/oak.obj" || die "same seed gave different OBJ files"
cmp -s "$work/a/oak_leaf.png" "$work/b/oak_leaf.png" || die "same seed gave different textures"
cmp -s "$work/a/oak.obj" "$work/c/oak.obj" && die "different seeds gave the same OBJ file"

# a copied preset file works with --tree (presets are files users copy)
cp "$src/presets/willow.toml" "$work/my.toml"
expect 0 "my.toml" -- "$ts" generate --tree "$work/my.toml" --no-leaves --no-textures -o "$work/my.obj"
[ -e "$work/my_leaf.png" ] && die "--no-textures wrote a texture"

# --- info ---
out="$("$ts" info --preset maple)" || die "info failed"
for k in segments leaves vertices triangles height "crown width" "trunk diameter" memory "leaf area" "crown projected" "crown LAI"; do
  echo "$out" | grep -q "^$k" || die "info lacks '$k': $out"
done

# --- ifs: PLY point cloud ---
expect 0 "wrote 5000 attractor points" -- "$ts" ifs --preset spruce --points 5000 -o "$work/p.ply"
head -c 200 "$work/p.ply" | grep -q "element vertex 5000" || die "PLY header"

# --- bad input: exit 2 (input) or 1 (runtime), a clear message, no output file ---
expect 2 "unknown preset 'baobab'.*spruce" -- "$ts" generate --preset baobab -o "$work/x1.obj"
[ -e "$work/x1.obj" ] && die "unknown preset left a file"

printf 'name = "t"\n[trunk]\nlenght = 3\n' > "$work/typo.toml"
expect 2 "typo.toml:3.*trunk.lenght.*unknown key" -- "$ts" generate --tree "$work/typo.toml" -o "$work/x2.obj"
printf 'depth = "three"\n' > "$work/type.toml"
expect 2 "type.toml:1.*depth.*expected an integer" -- "$ts" info --tree "$work/type.toml"
printf '[trunk]\nlength = 900\n' > "$work/range.toml"
expect 2 "range.toml:2.*trunk.length.*out of range" -- "$ts" info --tree "$work/range.toml"
printf '[[maps]]\nname = "huge"\nlength_scale = 1.1\n' > "$work/grow.toml"
expect 2 "grow.toml:2.*maps\[0\].*'huge'.*contraction factor" -- "$ts" generate --tree "$work/grow.toml" -o "$work/x3.obj"
expect 2 "no such file" -- "$ts" info --tree "$work/missing.toml"
expect 2 "segments.*--max-segments" -- "$ts" generate --max-segments 100 -o "$work/x4.obj"
expect 2 "leaves.*--max-leaves" -- "$ts" generate --max-leaves 10 -o "$work/x5.obj"
expect 2 "--max-points" -- "$ts" ifs --points 100 --max-points 10 -o "$work/x6.ply"
expect 2 "\.obj" -- "$ts" generate -o "$work/x7.gltf"
expect 1 "does not exist|cannot" -- "$ts" generate -o "$work/no/such/dir/t.obj"
mkdir "$work/ro"; chmod a-w "$work/ro"
if [ "$(id -u)" -ne 0 ]; then
  expect 1 "not writable|cannot|denied" -- "$ts" generate -o "$work/ro/t.obj"
fi
for f in x1.obj x2.obj x3.obj x4.obj x5.obj x6.ply x7.gltf; do
  [ -e "$work/$f" ] && die "bad input left $f behind"
done
ls -a "$work" | grep -q "\.tmp" && die "a temporary file was left behind"

[ "$fail" -eq 0 ] && echo "tree CLI: all checks passed"
exit "$fail"

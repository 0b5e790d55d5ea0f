#!/usr/bin/env bash
# Imports a treesway glTF export with Godot 3's own editor importer (Debian godot3) and checks
# the imported scene with godot_check.gd. Headless: under xvfb-run when there is no display.
#   bash godot_import.sh FILE.glb --trees N --joints N --duration S [--loop]
# The import settings (FILE.glb.import) are written before the editor starts, so that
# `godot3 --editor --quit` imports and exits (without them the 3.2 editor does not quit).
# Settings: materials built into the scene, animation imported at 30 fps with the keyframe
# optimizer off (it would thin the keys), so what is checked is what the file holds.
set -u
file="$1"; shift
trees=1; joints=0; duration=0; loop=false
while [ $# -gt 0 ]; do
  case "$1" in
    --trees) trees="$2"; shift 2 ;;
    --joints) joints="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --loop) loop=true; shift ;;
    *) echo "godot_import.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
here="$(cd "$(dirname "$0")" && pwd)"
proj="$(mktemp -d)"; trap 'rm -rf "$proj"' EXIT
name="$(basename "$file")"
cp "$file" "$proj/$name"
cp "$here/godot_check.gd" "$proj/"
# A looping clip is named sway-loop: Godot's importer sets such a clip to loop (3.2 keeps
# the name as it is).
clip=sway; [ "$loop" = true ] && clip=sway-loop
cat > "$proj/expect.json" <<JSON
{"file": "$name", "trees": $trees, "joints": $joints, "duration": $duration, "loop": $loop, "clip": "$clip"}
JSON
cat > "$proj/project.godot" <<'INI'
config_version=4

[application]
config/name="treesway glTF check"
INI
cat > "$proj/$name.import" <<'INI'
[remap]

importer="scene"

[params]

materials/location=0
materials/storage=0
animation/import=true
animation/fps=30
animation/optimizer/enabled=false
animation/optimizer/remove_unused_tracks=false
INI
x=()
[ -n "${DISPLAY:-}" ] || x=(xvfb-run -a)
# The 3.2 editor prints thousands of harmless "free_static" errors on exit, and now and then
# aborts while quitting after the import is done: the import counts as done when the scene
# and its .md5 are written; an editor that stopped before that is run once more.
imported() { ls "$proj/.import/" 2>/dev/null | grep -q "^$name-.*\.md5$" && ls "$proj/.import/" | grep -q "^$name-.*\.scn$"; }
for attempt in 1 2; do
  timeout 600 "${x[@]}" godot3 --editor --quit --path "$proj" > "$proj/import.log" 2>&1
  rc=$?
  imported && break
done
if ! imported; then
  echo "godot_import.sh: the editor import wrote no scene (exit $rc); last lines:"
  grep -v free_static "$proj/import.log" | tail -5
  exit 1
fi
[ $rc = 0 ] || echo "(the editor exited with $rc after writing the import)"
timeout 600 "${x[@]}" godot3 --path "$proj" -s godot_check.gd > "$proj/check.log" 2>&1
rc=$?
grep "^godot_check:" "$proj/check.log" | sed 's/^godot_check: //'
grep -q "^godot_check: ok" "$proj/check.log" || rc=1
exit $rc

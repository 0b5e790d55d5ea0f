#!/usr/bin/env bash
# Installs the built library into a scratch prefix and builds examples/consumer (the library)
# and examples/consumer_render (treesway::render: renders a PNG headless) against it through
# find_package(treesway), then runs them: the package is usable as users would use it.
# usage: install_consumer.sh <build-dir> <source-dir> [with-render: 1 | 0]
set -euo pipefail
build="$1"; src="$2"; render="${3:-1}"
scratch="$(mktemp -d)"; trap 'rm -rf "$scratch"' EXIT
cmake --install "$build" --prefix "$scratch/prefix" > "$scratch/install.log"
# No internal header may be installed (they live under src/, not include/).
if find "$scratch/prefix/include" -name '*.h' | xargs grep -l 'CONTRACT (foundation)' 2>/dev/null | grep -q .; then
  echo "FAIL: an installed header carries internal notes"; exit 1
fi
cmake -S "$src/examples/consumer" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$scratch/configure.log"
cmake --build "$scratch/build" -j2 > "$scratch/build.log"
"$scratch/build/consumer" "$scratch/tree.obj"
test -s "$scratch/tree.obj"
echo "consumer example built against the installed package and ran"
[ "$render" = 1 ] || exit 0
cmake -S "$src/examples/consumer_render" -B "$scratch/build_render" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$scratch/configure_render.log" || { cat "$scratch/configure_render.log"; exit 1; }
cmake --build "$scratch/build_render" -j2 > "$scratch/build_render.log" || { cat "$scratch/build_render.log"; exit 1; }
"$scratch/build_render/consumer_render" "$scratch/tree.png"
head -c 8 "$scratch/tree.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a" || { echo "FAIL: not a PNG"; exit 1; }
echo "render consumer built against treesway::render and wrote a PNG"

#!/usr/bin/env bash
# The browser test (docs/web.md): builds the page (scripts/web.sh --build-only), the native
# programs it is compared with (treesway, treesway_web_hash), runs the wasm kernels' FMA test
# in node (web/test/fma_lanes_test.cpp) and web/test/web_test.mjs in headless Chromium. scripts/test.sh calls it after ctest.
#   scripts/test-web.sh [BUILD_DIR]     native build folder, default build/
# Exit 0: passed; 1: failed; 77: skipped because a dependency is missing and could not be
# installed (scripts/install-deps.sh installs chromium, emscripten and the npm packages, so
# on CI it runs). Screenshots and downloads are left in build-wasm/test-web/.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
missing=()
for tool in emcmake node npm; do command -v "$tool" >/dev/null 2>&1 || missing+=("$tool"); done
chromium="${CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}"
[ -n "$chromium" ] || missing+=(chromium)
if [ "${#missing[@]}" -gt 0 ]; then
  echo "test-web.sh: SKIPPED: ${missing[*]} not installed (scripts/install-deps.sh installs them)" >&2
  exit 77
fi
if [ ! -f tools/gltf-check/node_modules/gltf-validator/package.json ]; then
  (cd tools/gltf-check && npm install --no-audit --no-fund --silent) || {
    echo "test-web.sh: SKIPPED: the Khronos glTF validator (npm gltf-validator) could not be installed" >&2; exit 77; }
fi
if [ ! -f web/node_modules/puppeteer-core/package.json ] || [ ! -f web/node_modules/pngjs/package.json ]; then
  (cd web && PUPPETEER_SKIP_DOWNLOAD=1 npm install --no-audit --no-fund --silent) || {
    echo "test-web.sh: SKIPPED: web/'s npm packages (three, puppeteer-core, pngjs) could not be installed" >&2; exit 77; }
fi

if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build" -j"$(nproc)" --target treesway_cli treesway_web_hash
scripts/web.sh --build-only

# The browser kernels' exact fused multiply-add (SIMD and portable lanes) against binary128,
# in node (web/test/fma_lanes_test.cpp); the environment as in scripts/web.sh.
export NODE_PATH="${NODE_PATH:-/usr/share/nodejs}"
if [ -z "${EM_CACHE:-}" ] && [ ! -w /usr/share/emscripten/cache ]; then
  export EM_CACHE="${XDG_CACHE_HOME:-$HOME/.cache}/treesway-emscripten"
fi
cmake --build build-wasm -j"$(nproc)" --target treesway_fma_lanes_test
node build-wasm/treesway_fma_lanes_test.js || { echo "test-web.sh: FAILED: fma_lanes_test" >&2; exit 1; }

out=build-wasm/test-web
start=$(date +%s)
set +e
node web/test/web_test.mjs --site build-wasm/site --out "$out" --cli "$build/treesway" \
  --hash "$build/treesway_web_hash" --validator tools/gltf-check/validate.mjs --chromium "$chromium"
rc=$?
set -e
echo "test-web.sh: browser test took $(( $(date +%s) - start )) s"
exit "$rc"

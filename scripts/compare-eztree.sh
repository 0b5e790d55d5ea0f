#!/usr/bin/env bash
# Regenerates docs/comparison.md and docs/comparison/*.png: every treesway preset rendered beside
# ez-tree's comparable preset (same three.js renderer, camera framing and light, in headless
# Chromium), with the crown fill of each. A docs generator, not a test.
#   scripts/compare-eztree.sh [BUILD_DIR] [--only oak,maple] [--size 480]
# BUILD_DIR (default: build) holds the treesway executable. Needs node/npm and Chromium
# (/usr/bin/chromium, or set CHROMIUM; `scripts/install-deps.sh --clients` installs it); the npm
# packages of tools/compare are installed on first use (puppeteer-core never downloads a browser).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="build"
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then build="$1"; shift; fi
case "$build" in /*) ;; *) build="$PWD/$build" ;; esac
exe="$build/treesway"
if [ ! -x "$exe" ]; then
  echo "compare-eztree.sh: no treesway executable at '$exe' (build it: cmake --build $build --target treesway_cli)" >&2
  exit 2
fi
command -v node >/dev/null 2>&1 || { echo "compare-eztree.sh: node not found (scripts/install-deps.sh installs it)" >&2; exit 2; }
chromium="${CHROMIUM:-/usr/bin/chromium}"
[ -x "$chromium" ] || { echo "compare-eztree.sh: no Chromium at '$chromium' (apt-get install chromium, or set CHROMIUM)" >&2; exit 2; }

tools="$here/tools/compare"
if [ ! -d "$tools/node_modules/@dgreenheck/ez-tree" ] || [ ! -d "$tools/node_modules/puppeteer-core" ] || \
   [ ! -d "$tools/node_modules/three" ]; then
  echo "compare-eztree.sh: installing the npm packages of tools/compare"
  (cd "$tools" && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --silent --no-audit --no-fund)
fi
start=$(date +%s)
(cd "$tools" && node compare.mjs --treesway "$exe" --docs "$here/docs" --chromium "$chromium" "$@")
echo "compare-eztree.sh: done in $(( $(date +%s) - start )) s"

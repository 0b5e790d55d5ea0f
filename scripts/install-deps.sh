#!/usr/bin/env bash
# Installs every build and test dependency of treesway from Debian's packages.
# Idempotent: packages already present are skipped, so a second run costs seconds.
#   scripts/install-deps.sh          build + test dependencies
#   scripts/install-deps.sh --clients also the real glTF clients used by optional tests
#                                     (Blender, Godot 3, Chromium, the Khronos validator and
#                                     three.js from npm)
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libglm-dev libglfw3-dev libepoxy-dev libegl-dev libgl1-mesa-dri libegl-mesa0 libgles-dev
  libstb-dev libtinygltf-dev libtomlplusplus-dev libcli11-dev libimgui-dev nlohmann-json3-dev
  libmeshoptimizer-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  ffmpeg xvfb xauth imagemagick librsvg2-bin
  clang libclang-rt-14-dev python3
  emscripten chromium
)
want_clients=0
for arg in "$@"; do
  case "$arg" in
    --clients) want_clients=1 ;;
    *) echo "install-deps.sh: unknown option '$arg' (allowed: --clients)" >&2; exit 2 ;;
  esac
done
if [ "$want_clients" = 1 ]; then packages+=(blender python3-numpy godot3); fi
# Node.js may come from elsewhere with its own npm; only ask Debian for it when absent.
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
[ "$(id -u)" = 0 ] || SUDO="sudo"
if [ "${#missing[@]}" -gt 0 ]; then
  echo "install-deps.sh: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# npm clients for the glTF checks live in tools/node_modules (not committed).
here="$(cd "$(dirname "$0")/.." && pwd)"
if command -v npm >/dev/null 2>&1 && [ ! -d "$here/tools/gltf-check/node_modules/gltf-validator" ]; then
  (cd "$here/tools/gltf-check" 2>/dev/null && npm install --silent --no-audit --no-fund) || \
    echo "install-deps.sh: npm clients not installed (glTF client tests will be skipped)" >&2
fi
# The page's packages (three.js, and puppeteer-core + pngjs for its test) in web/node_modules;
# puppeteer drives Debian's chromium, it never downloads a browser.
if command -v npm >/dev/null 2>&1 && [ ! -f "$here/web/node_modules/puppeteer-core/package.json" ]; then
  (cd "$here/web" && PUPPETEER_SKIP_DOWNLOAD=1 npm install --silent --no-audit --no-fund) || \
    echo "install-deps.sh: web/ npm packages not installed (the browser test will be skipped)" >&2
fi
echo "install-deps.sh: dependencies ready"

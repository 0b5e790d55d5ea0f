#!/usr/bin/env bash
# Second command of the README: builds everything and runs all tests (CPU, headless GL, CLI,
# install-and-consume) and the browser test (scripts/test-web.sh). CI runs exactly this (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 900)
# The page in the browser: WebAssembly build, headless Chromium (docs/web.md). Exit 77 means a
# dependency was missing and could not be installed: reported, not a failure.
rc=0
scripts/test-web.sh build || rc=$?
if [ "$rc" = 77 ]; then echo "test.sh: the browser test was skipped (see above)"; elif [ "$rc" != 0 ]; then exit "$rc"; fi

#!/usr/bin/env bash
# The quick start's second command: install what is missing (Debian packages, and the npm
# packages pinned for the tests), build, run every test (CTest),
# then the same suite under AddressSanitizer + UndefinedBehaviorSanitizer and the fuzz targets
# for 20 s each (scripts/test-sanitizers.sh; PROPRIO_SANITIZE=0 skips that second part).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/install-npm.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
if [ "${PROPRIO_SANITIZE:-1}" != 0 ]; then
  bash scripts/test-sanitizers.sh
fi

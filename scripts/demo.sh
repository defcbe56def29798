#!/usr/bin/env bash
# The quick start's first command: install what is missing, build, run the main job on the
# built-in iiwa 14. Extra arguments go to `proprio demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
exec build/bin/proprio demo "$@"

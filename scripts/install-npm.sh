#!/usr/bin/env bash
# Installs the npm packages the tests use as independent implementations (the ROS 2 CDR check of
# tests/ros2/js), exactly as pinned by its package-lock.json, when they are missing or older
# than the lock file. Uses the npm registry; nothing else is downloaded.
set -euo pipefail
cd "$(dirname "$0")/.."
for dir in tests/ros2/js; do
  if [ ! -f "$dir/node_modules/.package-lock.json" ] ||
     [ "$dir/package-lock.json" -nt "$dir/node_modules/.package-lock.json" ]; then
    echo "install-npm: npm ci in $dir" >&2
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error >&2)
  fi
done

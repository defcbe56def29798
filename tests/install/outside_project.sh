#!/usr/bin/env bash
# Installs the build into a temporary prefix and builds examples/ there as an outside project
# with find_package(proprio), then runs what it built and the installed CLI on the installed
# models. Usage: outside_project.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"
source="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/lib/cmake/proprio/proprioConfig.cmake"
test -f "$work/prefix/include/proprio/core/monitor.h"
test -f "$work/prefix/include/proprio/monitor.h"  # the forwarding header of 0.1
test -f "$work/prefix/share/proprio/models/iiwa14/robot.json"
cmake -S "$source/examples" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/build" -j"$(nproc)" > "$work/build.log"
"$work/build/example_core_only"
"$work/build/example_stream_monitor" | tail -1
# proprio::core alone: no NLopt, no OpenCV on the outside program's link line either.
if ldd "$work/build/example_core_only" | grep -Ei 'nlopt|opencv'; then
  echo "outside_project: example_core_only links NLopt or OpenCV" >&2
  exit 1
fi
# The installed CLI with the installed models (not the source tree's).
export PROPRIO_MODELS_DIR="$work/prefix/share/proprio/models"
"$work/prefix/bin/proprio" info --robot panda | head -2
"$work/prefix/bin/proprio" demo --duration 5 --report "" | tail -2
echo "outside_project: installed to $work/prefix, examples built and run"

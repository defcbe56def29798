#!/usr/bin/env bash
# Runs every fuzz target of fuzz/ (or those in FUZZ_TARGETS) for RUNS executions each (default
# 1000000), both cores, from
# the seed corpora; prints each target's executions and findings. Builds build-sanitize/ first
# (scripts/test-sanitizers.sh's configuration) if needed. A crash leaves its input as
# build-sanitize/fuzz/crash-* and fails the script.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-1000000}"
if [ ! -d build-sanitize ]; then
  bash scripts/test-sanitizers.sh -R '^$' >/dev/null
fi
cmake --build build-sanitize -j"$(nproc)" >&2
export ASAN_OPTIONS="detect_leaks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd build-sanitize/fuzz
status=0
targets="${FUZZ_TARGETS:-fuzz_recording fuzz_calibration fuzz_model_set fuzz_events_json fuzz_report_events fuzz_urdf fuzz_bag}"
for target in $targets; do
  [ -x "../bin/$target" ] || continue
  mkdir -p "corpus/$target"
  start=$(date +%s)
  # Two workers share the run count; each prints its own final stats.
  if ../bin/"$target" -runs=$((runs / 2)) -workers=2 -jobs=2 -rss_limit_mb=2048 -timeout=10 \
      -print_final_stats=1 "corpus/$target" "../../fuzz/corpus/$target" >"$target.log" 2>&1; then
    result="no finding"
  else
    result="FINDING (see build-sanitize/fuzz/$target.log and crash-*)"
    status=1
  fi
  # Each job's own stats are in fuzz-N.log.
  execs=$(grep -h "stat::number_of_executed_units" fuzz-*.log 2>/dev/null |
          awk '{s += $2} END {print s + 0}')
  cat fuzz-*.log >>"$target.log" 2>/dev/null || true
  rm -f fuzz-*.log
  echo "$target: $execs executions in $(( $(date +%s) - start )) s, $result"
done
exit $status

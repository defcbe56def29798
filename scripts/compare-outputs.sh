#!/usr/bin/env bash
# Compares what two builds of proprio write, byte for byte, timings aside: the check behind
# refactors that must not change behaviour (issue #15). Runs every command on small inputs
# (--help of each, demo, demo --react, simulate plain and randomized, detect, localize,
# thresholds, calibrate, evaluate, summary, validate, info, react-eval, report, synth, train and
# two refusals; with --paper also the paper preset, 34 s and 0.5 GB) with each build, then diffs.
# The printed per-sample timings (us per sample) are the only thing masked.
#   scripts/compare-outputs.sh --base REF [--paper]     REF's proprio (built in a worktree)
#                                                       against build/bin/proprio
#   scripts/compare-outputs.sh OLD_BIN NEW_BIN [--paper]
# Exit 0: identical; 1: they differ (the diff is printed).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
paper=0
args=()
for a in "$@"; do
  if [ "$a" = --paper ]; then paper=1; else args+=("$a"); fi
done
work=$(mktemp -d)
trap 'rm -rf "$work"; git -C "$root" worktree remove --force "$work/base" 2>/dev/null || true' EXIT
if [ "${args[0]:-}" = --base ]; then
  ref=${args[1]:?"--base needs a commit"}
  git worktree add --detach "$work/base" "$ref" >/dev/null
  echo "compare-outputs: building $ref's proprio (CLI only)" >&2
  cmake -S "$work/base" -B "$work/base/build" -DCMAKE_BUILD_TYPE=Release -DPROPRIO_BUILD_TESTS=OFF \
    -DPROPRIO_BUILD_BENCHMARKS=OFF -DPROPRIO_BUILD_PYTHON=OFF >"$work/build.log" 2>&1
  cmake --build "$work/base/build" --target proprio -j"$(nproc)" >>"$work/build.log" 2>&1 ||
    { tail -30 "$work/build.log"; exit 2; }
  old="$work/base/build/bin/proprio"
  new="$root/build/bin/proprio"
else
  old=$(realpath "${args[0]:?usage: compare-outputs.sh OLD_BIN NEW_BIN [--paper]}")
  new=$(realpath "${args[1]:?usage: compare-outputs.sh OLD_BIN NEW_BIN [--paper]}")
fi
models="$root/models/iiwa14/learned"

# Every command once with binary $1 into directory $2; each exit code goes to rc.txt. Both
# binaries run through the same link, so that the usage lines name the same program.
run_all() {
  local o=$2 b="$work/bin/proprio"
  mkdir -p "$o" "$work/bin"
  ln -sfn "$1" "$b"
  (
    cd "$o"
    r() { local name=$1; shift; "$b" "$@" >"$name.out" 2>"$name.err" && echo "$name 0" >>rc.txt || echo "$name $?" >>rc.txt; }
    "$b" --help >help.txt 2>&1 || true
    for c in detect localize train evaluate thresholds calibrate demo react-eval report synth \
      simulate validate summary info import-bag export-bag; do
      "$b" "$c" --help >"help_$c.txt" 2>&1 || true
    done
    r demo demo --report demo.html
    r demo_react demo --react reflex --report ""
    r sim simulate --scenario mixed --duration 20 --seed 5 --out sim
    r simr simulate --randomize --scenario hard_static --duration 10 --seed 6 --out simr
    r detect detect --data sim --events ev.jsonl --json
    r localize localize --data sim --method both --events loc.jsonl
    r thresholds thresholds --data sim
    r calibrate calibrate --data sim --out cal.json
    r evaluate evaluate --data sim simr --all-test --models "$models"
    r summary summary sim simr
    r validate validate sim
    r info info --robot panda
    r react react-eval --duration 20 --strategies none reflex
    r report report --data sim --out rep.html
    r synth synth --duration 5 --out syn
    r train train --data sim simr syn --out models_t
    r bad_data detect --data nonexistent
    r bad_method localize --data sim --method nope
    if [ "$paper" = 1 ]; then r paper simulate --preset paper --out paper; fi
  )
}
# What differs between any two runs: the timings ("3.9 us per sample", "4.1 us/sample",
# "212 us per estimate (p95 382, max 405)", the results' us_per_sample rows, the tables' last
# column "us per sample", train's "in 95 ms"), the order in which parallel jobs report on
# stderr (its lines sorted, their "3/4" counters masked), and the source tree each build reads
# its models from.
mask() {
  find "$1" -type f \( -name '*.out' -o -name '*.err' -o -name '*.txt' -o -name '*.html' \) -print0 |
    xargs -0 sed -i -E "s#[^\" (]*/models/#<source tree>/models/#g;
      s|^([a-z-]+: )[0-9]+/[0-9]+ |\\1#/# |;
      s/[0-9.]+ us per sample/# us per sample/; s/[0-9.]+ us\/sample/# us\/sample/;
      s/[0-9.]+ us per estimate \(p95 [0-9.]+, max [0-9.]+\)/# us per estimate/;
      s/ in [0-9.]+ (ms|s)( |$)/ in # \\1\\2/g;
      /^\| .* \| [0-9.]+ \|$/ s/\| [0-9.]+ \|$/| # |/"
  find "$1" -type f -name '*.out' -print0 | xargs -0 sed -i -E \
    '/"metric": "us_per_sample"/,/"value"/ s/"value": [-0-9.e+]+/"value": "#"/'
  find "$1" -type f -name '*.err' | while read -r f; do sort -o "$f" "$f"; done
}
echo "compare-outputs: $old" >&2
run_all "$old" "$work/old"
echo "compare-outputs: $new" >&2
run_all "$new" "$work/new"
mask "$work/old"
mask "$work/new"
if diff -r "$work/old" "$work/new"; then
  echo "compare-outputs: identical ($(find "$work/new" -type f | wc -l) files)"
else
  echo "compare-outputs: the outputs differ (above)"
  exit 1
fi

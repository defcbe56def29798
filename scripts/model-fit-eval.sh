#!/usr/bin/env bash
# The model-fit warning's rates (docs/results/model_fit.md): how often `proprio detect` warns on
# recordings whose robot is declared right (randomized simulations of each built-in robot, each
# scenario: false warnings) and declared wrong (the same recordings run as the other robot: the
# warnings it should give), and on the real Panda recordings of ../shared/realdata as they are
# (the model lacks the hand) and with a calibration fitted on the other recordings.
#   scripts/model-fit-eval.sh [SEEDS] [OUT_DIR]        SEEDS per robot and scenario (default 5)
# Prints one line per set: "set: warned/recordings". Uses both cores.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${PROPRIO_BIN:-$root/build/bin/proprio}
seeds=${1:-5}
work=${2:-$(mktemp -d)}
mkdir -p "$work"
scenarios="free hard_static hard_dynamic soft_dynamic static_load mixed guided force_push"
jobs=()
for robot in iiwa14 panda; do
  for sc in $scenarios; do
    for ((s = 1; s <= seeds; s++)); do jobs+=("$robot $sc $((1000 + s))"); done
  done
done
# One recording: simulated (randomized, 30 s, seeds no default was chosen on), then detected as
# its own robot and as the other one; each writes whether it warned.
one() {
  read -r robot sc seed <<<"$1"
  local d="$work/$robot-$sc-$seed" other=panda
  [ "$robot" = panda ] && other=iiwa14
  "$bin" simulate --robot "$robot" --randomize --scenario "$sc" --duration 30 --seed "$seed" \
    --out "$d" >/dev/null 2>&1
  local own wrong payload
  own=$("$bin" detect --data "$d" 2>&1 >/dev/null | grep "model does not fit" || true)
  wrong=$("$bin" detect --data "$d" --robot "$other" 2>&1 >/dev/null | grep "model does not fit" || true)
  payload=$(sed -n 's/.*"payload_kg": *\([0-9.e-]*\).*/\1/p' "$d/meta.json" | head -1)
  # Per test: 1 where it warned (l: the limits test, t: the torque test).
  echo "$robot $sc $payload $(kinds "$own") $(kinds "$wrong")" >"$d.result"
  rm -rf "$d"
}
kinds() {
  local l=0 t=0
  case "$1" in *"position limits"*) l=1 ;; esac
  case "$1" in *"fixed threshold"*) t=1 ;; esac
  echo "$l $t"
}
export -f one kinds
export bin work
n=${#jobs[@]}
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} bash -c 'one "$@"' _ {}
for robot in iiwa14 panda; do
  files=("$work"/$robot-*.result)
  cat "${files[@]}" | awk -v r="$robot" '
    { n++; ol += $4; ot += $5; wl += $6; wt += $7; wa += ($6 || $7)
      if ($5) { heavy += ($3 >= 0.5); tl = tl sprintf(" %.2f", $3) } }
    END {
      printf "randomized %s declared right: limits test warned %d/%d (false warnings), torque test %d/%d", r, ol, n, ot, n
      if (ot) printf " (unmodelled payloads, kg:%s; %d of them >= 0.5 kg)", tl, heavy
      printf "\nrandomized %s declared as the other robot: warned %d/%d (limits test %d, torque test %d)\n", r, wa, n, wl, wt }'
done
echo "($n recordings of 30 s, seeds 1001-$((1000 + seeds)), scenarios: $scenarios)" >&2

real="$root/../shared/realdata"
[ -d "$real" ] || { echo "no ../shared/realdata: the real Panda rows are left out" >&2; exit 0; }
dirs=("$real"/panda-touch-*)
raw=0 cal=0
for d in "${dirs[@]}"; do
  raw=$((raw + $("$bin" detect --data "$d" 2>&1 >/dev/null | grep -c "model does not fit" || true)))
  echo "  $(basename "$d"): $("$bin" detect --data "$d" 2>&1 >/dev/null | grep -o "does not fit.*" || echo fits)" >&2
  # A calibration fitted on the other recordings (leave one recording out).
  others=()
  for o in "${dirs[@]}"; do [ "$o" != "$d" ] && others+=("$o"); done
  "$bin" calibrate --data "${others[@]}" --out "$work/cal.json" >/dev/null 2>&1
  cal=$((cal + $("$bin" detect --data "$d" --calibration "$work/cal.json" 2>&1 >/dev/null |
    grep -c "model does not fit" || true)))
done
echo "real Panda, uncalibrated model (lacks the hand: a warning is right): $raw/${#dirs[@]}"
echo "real Panda, calibrated leave one recording out (false warnings): $cal/${#dirs[@]}"

#!/usr/bin/env bash
# Runs the commands behind docs/results/ into one dated folder, each output beside the command
# that made it, with the commit and the machine: what a figure of those pages is read from.
# Needs ../shared (the real Panda recordings) and takes hours on two cores: run by hand, not by
# CI.
#   scripts/results.sh [OUT_DIR] [SECTION...]     sections: bench sim detect latency falsealarms realdata
#                                                 localize track several learn transfer react ros
#                                                 ros2 modelfit
#                                                 (default: all)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/build/bin"
out=${1:-$root/results-$(date +%Y-%m-%d)}
shift || true
sections=("$@")
[ ${#sections[@]} -gt 0 ] || sections=(bench sim detect latency falsealarms realdata localize track several learn transfer react ros ros2 modelfit)
real="$root/../shared/realdata"
mkdir -p "$out"
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "commit: $(git -C "$root" rev-parse HEAD)$(git -C "$root" diff --quiet || echo ' (with uncommitted changes)')"
  echo "machine: $(nproc) cores, $(uname -srm)"
} >"$out/RUN.txt"
n=0
# run NAME COMMAND...: the command's stdout to NAME.out, stderr to NAME.err, the line to NAME.cmd.
run() {
  local name=$1
  shift
  n=$((n + 1))
  echo "results: [$n] $name: $*" >&2
  echo "$*" >"$out/$name.cmd"
  local t0=$SECONDS
  if "$@" >"$out/$name.out" 2>"$out/$name.err"; then
    echo "results: [$n] $name done in $((SECONDS - t0)) s" >&2
  else
    echo "results: [$n] $name FAILED (exit $?), see $out/$name.err" >&2
  fi
}
need_real() {
  [ -d "$real" ] || { echo "results: no ../shared/realdata: section '$1' left out" >&2; return 1; }
}
corpus="$out/corpus"
make_corpus() {
  [ -d "$corpus" ] || run corpus "$bin/proprio" simulate --preset paper --out "$corpus"
}
for s in "${sections[@]}"; do
  case $s in
    bench)
      run bench "$bin/proprio_bench" --benchmark_repetitions=10 --benchmark_report_aggregates_only=true \
        --benchmark_min_time=0.3
      run bench_sim "$bin/proprio_bench_sim" ;;
    sim) run sim_paper_preset "$bin/proprio" simulate --preset paper --out "$corpus" ;;
    detect)
      make_corpus
      for d in "$corpus"/*/; do
        run "detect_$(basename "$d")" "$bin/proprio" detect --json --data "$d"
      done
      run synth "$bin/proprio" synth --out "$out/syn600" --duration 600 --seed 7
      for e in momentum direct robot; do
        run "detect_synth_$e" "$bin/proprio" detect --json --estimator "$e" --data "$out/syn600"
      done ;;
    latency)
      # Seeds no choice saw (the evidence rule's default was chosen on 501-506).
      lat="$out/latency"
      sim() { run "sim_$1" "$bin/proprio" simulate --out "$lat/$1" "${@:2}"; }
      sim fp601 --scenario force_push --duration 600 --seed 601
      sim fp602 --scenario force_push --duration 600 --seed 602
      sim hd603 --scenario hard_dynamic --duration 600 --seed 603
      sim free605 --scenario free --duration 3600 --seed 605
      sim fp601_100 --scenario force_push --duration 600 --seed 601 --rate 100
      sim fp603_100 --scenario force_push --duration 600 --seed 603 --rate 100
      sim free605_100 --scenario free --duration 3600 --seed 605 --rate 100
      sim panda_fp607 --robot panda --scenario force_push --duration 600 --seed 607
      sim panda_free608 --robot panda --scenario free --duration 3600 --seed 608
      for d in "$lat"/*/; do
        run "latency_$(basename "$d")" "$bin/proprio" detect --json --data "$d"
        run "latency_$(basename "$d")_duration_only" "$bin/proprio" detect --json \
          --announce-evidence 0 --data "$d"
      done ;;
    falsealarms)
      # The design rate: fitted on one hour of free motion per setting, checked on others.
      fa="$out/falsealarms"
      sim() { run "sim_$1" "$bin/proprio" simulate --scenario free --duration 3600 --out "$fa/$1" "${@:2}"; }
      sim iiwa_901 --seed 901
      sim iiwa_902 --seed 902
      sim iiwa_903 --seed 903
      sim iiwa100_904 --seed 904 --rate 100
      sim iiwa100_905 --seed 905 --rate 100
      sim panda_906 --seed 906 --robot panda
      sim panda_907 --seed 907 --robot panda
      run falsealarms_iiwa "$bin/proprio" false-alarms --json --fit "$fa/iiwa_901" \
        --data "$fa/iiwa_902" "$fa/iiwa_903"
      run falsealarms_iiwa100 "$bin/proprio" false-alarms --json --fit "$fa/iiwa100_904" \
        --data "$fa/iiwa100_905"
      run falsealarms_panda "$bin/proprio" false-alarms --json --fit "$fa/panda_906" \
        --data "$fa/panda_907" ;;
    realdata)
      need_real realdata || continue
      for d in "$real"/panda-touch-*; do
        run "real_detect_$(basename "$d")" "$bin/proprio" detect --json --estimator robot --data "$d"
      done ;;
    localize)
      make_corpus
      run localize_hard_static "$bin/proprio" localize --method both --json --data "$corpus"/hard_static_0*
      run fresh_4242 "$bin/proprio" simulate --scenario hard_static --duration 600 --seed 4242 \
        --out "$out/fresh4242"
      run localize_fresh_4242 "$bin/proprio" localize --method both --json --data "$out/fresh4242"
      # The same events in batch and with the noise measured causally (docs/design/pipeline.md).
      for v in batch causal-noise; do
        run "localize_fresh_4242_$v" "$bin/proprio" localize --$v --json --data "$out/fresh4242"
      done
      if need_real localize; then
        run localize_real_robot "$bin/proprio" localize --estimator robot --json --data "$real"/panda-touch-*
        run localize_real_robot_eps_held_out "$bin/proprio" localize --estimator robot --json \
          --relative-noise-held-out 0,0.02,0.05,0.1 --data "$real"/panda-touch-*
        run localize_real_observer_held_out "$bin/proprio" localize --calibrate-held-out --json \
          --data "$real"/panda-touch-*
        run localize_real_observer_eps_held_out "$bin/proprio" localize --calibrate-held-out --json \
          --relative-noise-held-out 0,0.02,0.05,0.1 --data "$real"/panda-touch-*
        for v in batch causal-noise; do
          run "localize_real_robot_$v" "$bin/proprio" localize --estimator robot --$v --json \
            --data "$real"/panda-touch-*
          run "localize_real_observer_held_out_$v" "$bin/proprio" localize --calibrate-held-out \
            --$v --json --data "$real"/panda-touch-*
        done
      fi ;;
    track)
      # The contact tracker held out (docs/results/README.md, "Contact tracker").
      for s in 31 32 33; do
        run "touch_$s" "$bin/proprio" simulate --scenario touch --duration 600 --seed $s --out "$out/touch$s"
      done
      for s in 4242 51; do
        [ -d "$out/hs$s" ] || run "hs_$s" "$bin/proprio" simulate --scenario hard_static --duration 600 \
          --seed $s --out "$out/hs$s"
      done
      for m in surface track; do
        run "touch_$m" "$bin/proprio" localize --method $m --json --data "$out"/touch3?
        run "touch_${m}_oracle" "$bin/proprio" localize --method $m --oracle-torque --json --data "$out"/touch3?
        run "hs_$m" "$bin/proprio" localize --method $m --json --data "$out/hs4242" "$out/hs51"
        run "hs_${m}_oracle" "$bin/proprio" localize --method $m --oracle-torque --json \
          --data "$out/hs4242" "$out/hs51"
      done
      # One recording at a time: the per-sample cost with a core of its own.
      run track_cost_touch "$bin/proprio" localize --method track --data "$out/touch31"
      run track_cost_hs "$bin/proprio" localize --method track --data "$out/hs4242"
      if need_real track; then
        run real_track_robot "$bin/proprio" localize --method track --estimator robot --json \
          --data "$real"/panda-touch-*
        run real_track_observer_held_out "$bin/proprio" localize --method track --calibrate-held-out \
          --json --data "$real"/panda-touch-*
        run track_cost_panda "$bin/proprio" localize --method track --estimator robot \
          --data "$real"/panda-touch-a4
      fi ;;
    several)
      # Two contacts at once held out (docs/results/README.md, "Two contacts at once").
      for s in 701 702; do
        run "two_push_$s" "$bin/proprio" simulate --scenario two_push --duration 600 --seed $s --out "$out/tp$s"
      done
      for s in 31 32; do
        [ -d "$out/touch$s" ] || run "touch_$s" "$bin/proprio" simulate --scenario touch --duration 600 \
          --seed $s --out "$out/touch$s"
      done
      [ -d "$out/hs4242" ] || run hs_4242 "$bin/proprio" simulate --scenario hard_static --duration 600 \
        --seed 4242 --out "$out/hs4242"
      run force_push_62 "$bin/proprio" simulate --scenario force_push --duration 600 --seed 62 --out "$out/fp62"
      run several_two_push "$bin/proprio" localize --method track --json --data "$out/tp701" "$out/tp702"
      # A family no choice saw: a link held against a post while another is pushed.
      for s in 801 802; do
        run "post_push_$s" "$bin/proprio" simulate --scenario post_push --duration 600 --seed $s --out "$out/pp$s"
      done
      run several_post_push "$bin/proprio" localize --method track --json --data "$out/pp801" "$out/pp802"
      for d in touch31 touch32 hs4242 fp62; do
        run "several_single_$d" "$bin/proprio" localize --method track --json --data "$out/$d"
      done
      if need_real several; then
        run several_real_robot "$bin/proprio" localize --method track --estimator robot --json \
          --data "$real"/panda-touch-*
        run several_real_observer_held_out "$bin/proprio" localize --method track --calibrate-held-out \
          --json --data "$real"/panda-touch-*
      fi ;;
    transfer)
      # docs/design/learning.md, "Real Franka Panda recordings": sets trained on the simulated
      # Panda preset, every real sample test data; the calibrated set's recordings each with a
      # calibration fitted on the other five.
      need_real transfer || continue
      panda="$out/panda"
      [ -d "$panda" ] || run panda "$bin/proprio" simulate --preset paper --robot panda --out "$panda"
      run panda_cal_sim "$bin/proprio" calibrate --data "$panda/free_01" --out "$out/panda_cal_sim.json"
      run panda_train "$bin/proprio" train --data "$panda"/* --out "$out/panda_models"
      run panda_train_robot "$bin/proprio" train --estimator robot --data "$panda"/* \
        --out "$out/panda_models_robot"
      run panda_train_cal "$bin/proprio" train --calibration "$out/panda_cal_sim.json" \
        --data "$panda"/* --out "$out/panda_models_cal"
      run transfer_plain "$bin/proprio" evaluate --all-test --json --data "$real"/panda-touch-* \
        --models "$out/panda_models"
      run transfer_robot "$bin/proprio" evaluate --all-test --json --data "$real"/panda-touch-* \
        --models "$out/panda_models_robot"
      for d in "$real"/panda-touch-*; do
        t=$(basename "$d")
        others=()
        for o in "$real"/panda-touch-*; do [ "$o" = "$d" ] || others+=("$o"); done
        run "transfer_cal_fit_$t" "$bin/proprio" calibrate --data "${others[@]}" \
          --out "$out/transfer_cal_$t.json"
        run "transfer_cal_$t" "$bin/proprio" evaluate --all-test --json --data "$d" \
          --calibration "$out/transfer_cal_$t.json" --models "$out/panda_models_cal"
      done ;;
    learn)
      make_corpus
      run train "$bin/proprio" train --data "$corpus"/* --out "$out/models"
      run evaluate "$bin/proprio" evaluate --data "$corpus"/* --models "$out/models" ;;
    react)
      run react_eval "$bin/proprio" react-eval --scenarios clamp hard_static hard_dynamic \
        --duration 300 --seed 3 ;;
    ros)
      if [ -x "$bin/proprio_bench_ros" ]; then
        run ros_none "$bin/proprio_bench_ros" 30 none
        run ros_default "$bin/proprio_bench_ros" 30 default
      else
        echo "results: no proprio_bench_ros (built with ROS 1): section 'ros' left out" >&2
      fi ;;
    ros2)
      if [ -x "$bin/proprio_bench_ros2" ]; then
        run ros2_none "$bin/proprio_bench_ros2" 30 none
        run ros2_default "$bin/proprio_bench_ros2" 30 default
      else
        echo "results: no proprio_bench_ros2 (built with Cyclone DDS): section 'ros2' left out" >&2
      fi ;;
    modelfit) run model_fit bash "$root/scripts/model-fit-eval.sh" 10 "$out/model_fit" ;;
    *) echo "results: unknown section '$s'" >&2; exit 2 ;;
  esac
done
echo "results: $n commands, outputs in $out" >&2

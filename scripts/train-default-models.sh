#!/usr/bin/env bash
# Regenerates the learned models shipped for the iiwa 14 (models/iiwa14/learned/): simulates the
# paper-sized corpus plus guided contacts twice, once on the default simulated robot and once
# randomized (robot, sensors, controller and contacts drawn per recording, docs/design/simulator.md),
# with force pushes (the second contact mechanism) in the randomized half; trains every model
# and keeps the ones the main job and the streaming API use (proprio::LearnedModels): the SVM
# detector, the isolation tree, NN 1 for the point, and the event-class forests at 200 ms.
# About 20 minutes on two cores. The held-out figures: docs/design/learning.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bin=build/bin/proprio
$bin simulate --preset paper --out "$work/corpus"
$bin simulate --scenario guided --duration 600 --rate 100 --seed 101 --out "$work/corpus/guided_1"
$bin simulate --scenario guided --duration 600 --rate 100 --seed 102 --out "$work/corpus/guided_2"
$bin simulate --preset paper --randomize --seed 900 --out "$work/random"
for s in 101 102; do
  $bin simulate --scenario guided --duration 600 --rate 100 --seed $s --randomize \
    --out "$work/random/guided_$s"
done
for s in 111 112; do
  $bin simulate --scenario force_push --duration 600 --rate 100 --seed $s --randomize \
    --out "$work/random/fp_$s"
done
$bin train --data "$work"/random/* "$work"/corpus/* --out "$work/models" --compress
out=models/iiwa14/learned
rm -rf "$out.tmp" && mkdir -p "$out.tmp"
cp "$work/models/model.json" "$work"/models/{svm,iso_dtree,point_nn1}.yml.gz \
   "$work"/models/event_*_200ms.yml.gz "$out.tmp/"
rm -rf "$out" && mv "$out.tmp" "$out"
du -sh "$out"
echo "train-default-models: wrote $out" >&2

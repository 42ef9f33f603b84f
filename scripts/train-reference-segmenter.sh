#!/usr/bin/env bash
# The reference learned segmenter, M3Lp0.5 since 2026-12-22 (docs/pipeline.md "Held-out
# scenes"; before it M3L, docs/detect.md "Three scenes, three times the batches"): three
# simulated training scenes at the evaluation's 960x600 (seeds 2, 3 and 6, 60 s at 10 Hz),
# then one `aviary detect train` over all three with three times the one-scene recipe's
# batches (18,000), bird crops drawn by area^0.5 (`--bird-crop-power 0.5`). About 3 min of
# rendering per scene and about 10 min of training (CPU; a GPU is used when libtorch sees one).
# Scenes already rendered in OUT_DIR are reused. The training runs on one libtorch thread: on
# one thread the training is bit-reproducible, so a newcomer's model is the figures' (measured:
# M3L's 474,713 masks over s8's first minute on 2026-12-21; M3Lp0.5.pt the same bytes as the
# ninth session's P05.pt on 2026-12-22). With two threads it took as long (606 against 602 s
# on 2 cores) and gave another, worse model (docs/detect.md "A retraining of the reference
# model").
#
# Usage: scripts/train-reference-segmenter.sh BUILD_DIR OUT_DIR [TRAINING_SEED]
#   writes OUT_DIR/train-s{2,3,6}-960/ and OUT_DIR/M3Lp0.5.pt (OUT_DIR/M3Lp0.5s<seed>.pt for a
#   seed other than 1). The model carries the figures' inference settings (bird threshold 0.8,
#   peak threshold 0.3, instance score 0.9: the same as `aviary detect --segnet-threshold 0.8
#   --segnet-core-threshold 0.3 --score-threshold 0.90`), so `aviary detect --model
#   M3Lp0.5.pt` needs no more options; the held-out pixel figures it prints are at the 0.8
#   threshold.
# AVIARY_REF_DURATION and AVIARY_REF_EPOCHS (default 60 and 180) shorten the run, to check
# the script itself; the figures need the defaults.
# AVIARY_REF_CROP_POWER (default 0.5) is `detect train --bird-crop-power`; the file is named
# M3Lp<power>.pt, and M3L.pt at 1: the reference model until 2026-12-22, behind the figures
# that docs/detect.md and docs/reconstruct.md label M3L. Of six models of this recipe (powers 1
# and 0.5, training seeds 1-3), 0.5 with seed 1 found the most perched birds on fresh scenes
# 9-11, and more than M3L on three more (12-14) that played no part in picking it.
set -euo pipefail
if [[ $# -lt 2 || $# -gt 3 ]]; then
  echo "usage: $0 BUILD_DIR OUT_DIR [TRAINING_SEED]" >&2
  exit 2
fi
aviary="$1/src/aviary/cli/aviary"
out=$2
seed=${3:-1}
duration=${AVIARY_REF_DURATION:-60}
epochs=${AVIARY_REF_EPOCHS:-180}
power=${AVIARY_REF_CROP_POWER:-0.5}
if [[ ! -x $aviary ]]; then
  echo "$0: no aviary binary at $aviary (build first: make build)" >&2
  exit 1
fi
if ! [[ $seed =~ ^[0-9]+$ ]]; then
  echo "$0: TRAINING_SEED must be a non-negative integer (got '$seed')" >&2
  exit 2
fi
# `detect train`'s range, checked here so that a bad value fails before the renders.
if ! awk -v p="$power" 'BEGIN { exit !(p ~ /^-?[0-9]+(\.[0-9]+)?$/ && p >= -1 && p <= 2) }'; then
  echo "$0: AVIARY_REF_CROP_POWER must be a number in [-1, 2] (got '$power')" >&2
  exit 2
fi
mkdir -p "$out"
scenes=()
for s in 2 3 6; do
  scene="$out/train-s$s-960"
  # aviary simulate writes the dataset whole or not at all; dataset.toml marks a finished one.
  if [[ ! -f $scene/dataset.toml ]]; then
    "$aviary" simulate --seed "$s" --duration "$duration" --fps 10 --out "$scene"
  fi
  scenes+=("$scene")
done
name=M3L
[[ $power =~ ^1(\.0*)?$ ]] || name="M3Lp$power"
model="$out/$name.pt"
[[ $seed == 1 ]] || model="$out/${name}s$seed.pt"
datasets=$(IFS=,; echo "${scenes[*]}")
# The one-scene recipe of model C2 (docs/detect.md, "A centre head"), 22 frames of each scene
# instead of 64 of one, and three times its 60 epochs of 100 batches.
"$aviary" detect train --dataset "$datasets" --frames 22 --out "$model" --seed "$seed" \
  --input-scale 1 --widths 8,16,32,64 --epochs "$epochs" --steps 100 --batch 8 --crop 64 \
  --bird-crops 0.3 --lr 3e-3 --min-area 20 --threads 1 --head centre --centre-sigma 4 \
  --peak-radius 3 --offset-weight 0.2 --threshold 0.8 --core-threshold 0.3 --score-threshold 0.9 \
  --bird-crop-power "$power"
echo "model: $model"

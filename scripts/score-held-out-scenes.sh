#!/usr/bin/env bash
# Scores a detection model on fresh simulated scenes that no figure was tuned on: the issue's
# detection and reconstruction figures per scene and pooled over them, so that a change is
# judged on more than the one held-out scene (s8) that docs/detect.md's sweeps chose their
# defaults on (measured 2026-12-22: M3L's perched recall is 0.776 on s8's first minute and
# 0.53-0.68 on seeds 9, 10 and 11, 0.629 pooled; the reference model since, M3Lp0.5, 0.801
# and 0.678 pooled; docs/pipeline.md "Held-out scenes").
#
# For each seed: `aviary simulate --seed S --duration 60` (960x600, the default difficulty;
# reused when OUT_DIR/sS/dataset.toml exists), then with the defaults
#   - `aviary detect --model MODEL` (fused) and `aviary detect` (background subtraction alone),
#     each scored by `aviary eval detections`;
#   - `aviary reconstruct` on the fused masks: pointcloud, stereo, pointcloud with the
#     scene's occluders and `--halve-extent 0.28`, and the same with `--mask-split-views 1`
#     (the setting of the fewest merges on the fresh scenes), each scored by `aviary eval
#     candidates`.
# Prints one table row per scene and method and the pooled figures (counts summed over the
# scenes: recall = found / truths, ghosts, merges and duplicates per frame over all frames),
# and writes them to OUT_DIR/summary.json.
#
# Usage: scripts/score-held-out-scenes.sh BUILD_DIR MODEL OUT_DIR [SEED...]
#   SEED... defaults to 9 10 11 (the reference models train on 2, 3 and 6; s8 is the sweeps').
# AVIARY_HELD_OUT_DURATION, _WIDTH and _HEIGHT (default 60, 960, 600) shorten the run, to
# check the script itself; the figures need the defaults. About 8 minutes a scene on 2 cores.
set -euo pipefail
if [[ $# -lt 3 ]]; then
  echo "usage: $0 BUILD_DIR MODEL OUT_DIR [SEED...]" >&2
  exit 2
fi
aviary="$1/src/aviary/cli/aviary"
model=$2
out=$3
shift 3
seeds=("$@")
[[ ${#seeds[@]} -gt 0 ]] || seeds=(9 10 11)
duration=${AVIARY_HELD_OUT_DURATION:-60}
width=${AVIARY_HELD_OUT_WIDTH:-960}
height=${AVIARY_HELD_OUT_HEIGHT:-600}
if [[ ! -x $aviary ]]; then
  echo "$0: no aviary binary at $aviary (build first: make build)" >&2
  exit 1
fi
if [[ ! -f $model ]]; then
  echo "$0: no model file $model" >&2
  exit 2
fi
for s in "${seeds[@]}"; do
  if ! [[ $s =~ ^[0-9]+$ ]]; then
    echo "$0: each SEED must be a non-negative integer (got '$s')" >&2
    exit 2
  fi
done
mkdir -p "$out"
for s in "${seeds[@]}"; do
  scene="$out/s$s"
  # aviary simulate writes the dataset whole or not at all; dataset.toml marks a finished one.
  if [[ ! -f $scene/dataset.toml ]]; then
    "$aviary" -q simulate --seed "$s" --duration "$duration" --width "$width" --height "$height" \
      --out "$scene"
  fi
  echo "seed $s: detecting (fused, then background subtraction alone)" >&2
  "$aviary" -q detect --recording "$scene/recording" --model "$model" --out "$out/fused-s$s.rle" \
    > "$out/fused-s$s.log"
  "$aviary" -q detect --recording "$scene/recording" --out "$out/motion-s$s.rle" \
    > "$out/motion-s$s.log"
  for d in fused motion; do
    "$aviary" -q eval detections --dataset "$scene" --detections "$out/$d-s$s.rle" \
      --json "$out/$d-s$s.json" > /dev/null
  done
  echo "seed $s: reconstructing (pointcloud, stereo, with the occluders, split)" >&2
  for m in pointcloud stereo occluders split; do
    case $m in
      pointcloud) args=(--method pointcloud) ;;
      stereo) args=(--method stereo) ;;
      occluders)
        args=(--method pointcloud --occluders "$scene/occluders.toml" --halve-extent 0.28) ;;
      split)
        args=(--method pointcloud --occluders "$scene/occluders.toml" --halve-extent 0.28
          --mask-split-views 1) ;;
    esac
    "$aviary" -q reconstruct --recording "$scene/recording" \
      --calibration "$scene/calibration.toml" --detections "$out/fused-s$s.rle" "${args[@]}" \
      --out "$out/$m-s$s.csv" > /dev/null
    "$aviary" -q eval candidates --dataset "$scene" --candidates "$out/$m-s$s.csv" \
      --json "$out/$m-s$s.json" > /dev/null
  done
done
/usr/bin/python3 - "$out" "$model" "${seeds[@]}" <<'PY'
import json
import sys

out, model, seeds = sys.argv[1], sys.argv[2], sys.argv[3:]
DETECTIONS = [f"{d}_{state}" for d in ("fused", "motion") for state in ("perched", "flying")]
METHODS = ("pointcloud", "occluders", "split", "stereo")


def load(name):
    with open(f"{out}/{name}.json") as f:
        return json.load(f)


def counts_of_candidates(c):
    # eval candidates gives recalls over `birds`: found counts make them poolable.
    return {"birds": c["birds"], "frames": c["frames"], "ghosts": c["ghosts"],
            "merges": c["merges"], "duplicates": c["duplicates"],
            "found_0.05": round(c["recall_0.05"] * c["birds"]),
            "found_0.1": round(c["recall_0.1"] * c["birds"]),
            "flying_birds": c["flying"]["birds"],
            "flying_found_0.1": round(c["flying"]["recall_0.1"] * c["flying"]["birds"])}


def share(a, b):
    return a / b if b else 0.0


def figures(key, c):
    if key in DETECTIONS:
        return {"precision": share(c["matched"], c["masks"]),
                "recall": share(c["found"], c["truths"]), **c}
    return {"recall_0.05": share(c["found_0.05"], c["birds"]),
            "recall_0.1": share(c["found_0.1"], c["birds"]),
            "flying_recall_0.1": share(c["flying_found_0.1"], c["flying_birds"]),
            "ghosts_per_frame": share(c["ghosts"], c["frames"]),
            "merges_per_frame": share(c["merges"], c["frames"]),
            "duplicates_per_frame": share(c["duplicates"], c["frames"]), **c}


scenes = []
for s in seeds:
    counts = {}
    for d in ("fused", "motion"):
        j = load(f"{d}-s{s}")
        for state in ("perched", "flying"):
            counts[f"{d}_{state}"] = {k: j[state][k] for k in ("truths", "found", "masks",
                                                                "matched")}
    for m in METHODS:
        counts[m] = counts_of_candidates(load(f"{m}-s{s}"))
    scenes.append((f"seed {s}", counts))
pooled = {key: {k: sum(c[key][k] for _, c in scenes) for k in scenes[0][1][key]}
          for key in scenes[0][1]}


def row(name, counts):
    cells = [name]
    for key in DETECTIONS:
        f = figures(key, counts[key])
        cells.append(f"{f['precision']:.3f} / {f['recall']:.3f}")
    for m in METHODS:
        f = figures(m, counts[m])
        cells.append(f"{f['recall_0.1']:.3f}, {f['ghosts_per_frame']:.2f} / "
                     f"{f['merges_per_frame']:.3f} / {f['duplicates_per_frame']:.2f}")
    return "| " + " | ".join(cells) + " |"


print(f"model {model}; detection P / R at mask IoU 0.5; 3D: recall within 0.1 m, "
      "ghosts / merges / duplicates per frame")
print("| scene | fused perched | fused flying | MOG2 alone perched | MOG2 alone flying | "
      "pointcloud | pointcloud, occluders, halving 0.28 | the same, one split view | stereo |")
print("|---|---|---|---|---|---|---|---|---|")
for name, counts in scenes + [("pooled", pooled)]:
    print(row(name, counts))
summary = {"model": model, "seeds": [int(s) for s in seeds],
           "scenes": [{"seed": int(s), **{k: figures(k, v) for k, v in c.items()}}
                      for s, (_, c) in zip(seeds, scenes)],
           "pooled": {k: figures(k, v) for k, v in pooled.items()}}
with open(f"{out}/summary.json", "w") as f:
    json.dump(summary, f, indent=1)
print(f"wrote {out}/summary.json")
PY

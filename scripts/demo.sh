#!/usr/bin/env bash
# `make demo`: the whole system on an embedded default, a small simulated aviary, from videos
# to the WILD table, and says where the outputs are.
# Usage: scripts/demo.sh BUILD_DIR   (outputs go to BUILD_DIR/demo/)
set -euo pipefail
build=${1:-build}
aviary="$build/src/aviary/cli/aviary"
out="$build/demo"
rm -rf "$out"
mkdir -p "$out"

step() { printf '\n== %s\n' "$*"; }

step "1. The reference aviary's rig (8 cameras, 6 x 2.4 x 2.4 m): check it, convert it and back"
"$aviary" calib example --width 480 --height 300 --out "$out/rig.toml"
"$aviary" calib check "$out/rig.toml" | head -6
"$aviary" calib convert --in "$out/rig.toml" --out "$out/rig-camchain.yaml"
"$aviary" calib convert --in "$out/rig-camchain.yaml" --out "$out/rig-back.toml"

step "2. Simulate 20 s of the aviary with videos (15 birds, 8 cameras at 480x300, H.264), and a second scene to train on"
"$aviary" -q simulate --seed 1 --duration 20 --width 480 --height 300 --out "$out/scene"
"$aviary" -q wild info "$out/scene" | head -4
"$aviary" -q simulate --seed 2 --duration 20 --width 480 --height 300 --out "$out/train-scene"

step "3. Train the learned bird segmenter (libtorch, CPU) on the second scene (about a minute); its inference thresholds are stored in it"
"$aviary" -q detect train --dataset "$out/train-scene" --out "$out/segnet.pt" --input-scale 1 \
  --widths 8,16,32 --frames 48 --epochs 16 --steps 50 --batch 8 --crop 64 --lr 3e-3 \
  --threshold 0.85 --core-threshold 0.85 --score-threshold 0.7 | tail -2

step "4. aviary run: detect (background subtraction + the segmenter every 20th frame) -> reconstruct (pointcloud) -> track"
# 480x300: birds are a few dozen pixels, so no opening (--open-size 0), and without the opening
# the hysteresis model's noise joins into regions of up to 40% of a frame whenever the light
# changes (--weak-var-threshold 0; docs/detect.md, "Hysteresis at low resolution"). The
# scene's poles, perches and trays (occluders.toml, written by aviary simulate): views they hide
# a point from abstain, and the segmenter's masks on them are left out; with them a cluster
# must own masks in three views (--min-own-views 3: better tracks on four scenes for a few
# points of candidate recall; docs/reconstruct.md "Occluders").
"$aviary" run --recording "$out/scene/recording" --calibration "$out/scene/calibration.toml" \
  --model "$out/segnet.pt" --cnn-every 20 --open-size 0 --weak-var-threshold 0 \
  --occluders "$out/scene/occluders.toml" --min-own-views 3 \
  --out "$out/run" 2>&1 \
  | grep -v "^\[I\] run: " || true

step "5. How each stage did against the simulator's truth"
echo "-- detections (masks at IoU 0.5):"
"$aviary" -q eval detections --dataset "$out/scene" --detections "$out/run/detections.rle" | head -5
echo "   the same, shadow masks merged into the motion masks they touch (as the 3D stage sees them):"
"$aviary" -q eval detections --dataset "$out/scene" --detections "$out/run/detections.rle" \
  --join-shadows > "$out/detections-joined.txt"
sed -n '4,6p' "$out/detections-joined.txt"
echo "   why the missed birds were missed (shares of the truths; docs/detect.md, \"Metrics\"):"
sed -n '/^birds missed/,$p' "$out/detections-joined.txt" | sed -n '2,4p'
echo "-- 3D candidates (within 0.05 / 0.1 m of birds seen by 2 views):"
"$aviary" -q eval candidates --dataset "$out/scene" --candidates "$out/run/candidates.csv" | tail -5
echo "-- tracks (CLEAR MOT, IDF1, HOTA at 0.1 m):"
"$aviary" -q eval mot --gt "$out/scene/truth/gt_mot3d.txt" --pred "$out/run/tracks_mot3d.txt" \
  --format mot3d --dist 0.1 | grep -E "^  (MOTA|MOTP|IDF1|HOTA|GT) "

step "6. The WILD benchmark on the scene, pointcloud and the stereo baseline, same detections"
"$aviary" -q wild benchmark --dataset "$out/scene" --candidates "$out/run/candidates.csv" \
  --method pointcloud --json "$out/wild-pointcloud.json"
"$aviary" -q reconstruct --method stereo --calibration "$out/scene/calibration.toml" \
  --detections "$out/run/detections.rle" --out "$out/stereo-candidates.csv" >/dev/null
"$aviary" -q wild benchmark --dataset "$out/scene" --candidates "$out/stereo-candidates.csv" \
  --method stereo --json "$out/wild-stereo.json"

step "7. A WILD motion sequence as a video: start (green) and end (red) in every view"
"$aviary" -q wild show "$out/scene" --seq 0 --out "$out/scene-seq0.mp4"

step "8. 15 simulated minutes without videos: behaviour statistics, and the social analysis"
"$aviary" -q simulate --seed 1 --duration 900 --no-render --out "$out/session"
"$aviary" -q wild stats "$out/session" | head -8
"$aviary" -q social analyze --dataset "$out/session" --out "$out/social"
echo "pair bonds found (female,male,share,songs):"; cat "$out/social/pair_bonds.csv"
echo "true pair bonds and dominance (truth/social.json):"
tr -d ' \n' < "$out/session/truth/social.json"; echo

cat <<MSG

== Done. Outputs in $out/:
   scene/                      the simulated WILD dataset: recording/ (8 videos), truth/, sequences.csv
   segnet.pt                   the learned segmenter trained in step 3 (aviary detect train)
   run/                        aviary run: detections.rle, candidates.csv, tracks.csv,
                               tracks_mot3d.txt, summary.json (times per stage), options.toml
   stereo-candidates.csv       the stereo baseline's candidates from the same detections
   wild-pointcloud.json, wild-stereo.json   the WILD tables, per sequence and by failure
   scene-seq0.mp4              a WILD motion sequence with its end points
   session/, social/           15 simulated minutes and their social analysis
   Not built yet: identities (reid); see the issues for what falls short of the paper.
MSG

#!/usr/bin/env bash
# `make demo`: runs what Aviary can do today on an embedded default and says what it did.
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
"$aviary" calib check "$out/rig.toml" | head -12
"$aviary" calib convert --in "$out/rig.toml" --out "$out/rig-camchain.yaml"
"$aviary" calib convert --in "$out/rig-camchain.yaml" --out "$out/rig-back.toml"

step "2. Simulate 20 s of the aviary with videos (15 birds, 8 cameras at 480x300, H.264)"
"$aviary" -q simulate --seed 1 --duration 20 --width 480 --height 300 --out "$out/scene"
"$aviary" -q wild info "$out/scene" | head -4

step "3. A WILD motion sequence as a video: start (green) and end (red) in every view"
"$aviary" -q wild show "$out/scene" --seq 0 --out "$out/scene-seq0.mp4"

step "4. Background subtraction (MOG2) on that scene, scored against the truth instance maps"
"$aviary" -q detect --recording "$out/scene/recording" --out "$out/scene-detections.rle"
"$aviary" -q eval detections --dataset "$out/scene" --detections "$out/scene-detections.rle" \
  --json "$out/scene-detections.json" | head -5
echo "(motion alone finds flying birds and misses perched ones: the CNN half is not built yet)"

step "5. 15 simulated minutes without videos: the behaviour statistics beside the paper's"
"$aviary" -q simulate --seed 1 --duration 900 --no-render --out "$out/session"
"$aviary" -q wild stats "$out/session"

step "6. The WILD table of a baseline that does not track (it predicts the start point)"
awk -F, 'NR == 1 { print "seq_id,x,y,z"; next } $1 == "motion" { print $2 "," $7 "," $8 "," $9 }' \
  "$out/session/sequences.csv" > "$out/no-tracking.csv"
"$aviary" -q wild eval --dataset "$out/session" --pred "$out/no-tracking.csv" \
  --json "$out/no-tracking-wild.json"

step "7. Social analysis of the 15 minutes: interactions, pair bonds, dominance, networks"
"$aviary" -q social analyze --dataset "$out/session" --out "$out/social"
echo "pair bonds found (female,male,share,songs):"; cat "$out/social/pair_bonds.csv"
echo "true pair bonds and dominance (truth/social.json):"
tr -d ' \n' < "$out/session/truth/social.json"; echo

cat <<MSG

== Done. Outputs in $out/:
   rig.toml (+ camchain and back)         calibration of the simulated rig
   scene/recording/                       8 videos + timestamps + manifest; scene/truth/ the truth
   scene-seq0.mp4                         a WILD motion sequence with its end points
   scene-detections.rle / .json           MOG2 masks of the scene and their precision/recall
   session/                               a 15-minute WILD dataset (sequences, songs, birds, truth)
   no-tracking-wild.json                  the WILD table of the no-tracking baseline
   social/                                matrices, pair_bonds.csv, dominance.csv, *.graphml
   Built so far: geometry, calibration files, recordings, the simulator, the WILD toolkit, the
   tracking metrics (aviary eval mot), background-subtraction detection and its metrics, and
   the social analysis. Not built yet: CNN detection, 3D reconstruction, tracking and
   identities, so there is no tracker row in the WILD table yet.
MSG

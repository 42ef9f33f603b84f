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

step "1. The reference aviary's rig: 8 cameras at the corners of a 6 x 2.4 x 2.4 m box, 960x600"
"$aviary" calib example --width 960 --height 600 --out "$out/calibration.toml"

step "2. Check it: per camera resolution, focal length, centre, viewing direction; per pair overlap"
"$aviary" calib check "$out/calibration.toml"

step "3. Convert it to OpenCV YAML and to Kalibr camchain YAML, and back to anipose TOML"
"$aviary" calib convert --in "$out/calibration.toml" --out "$out/calibration.yml"
"$aviary" calib convert --in "$out/calibration.yml" --out "$out/calibration-camchain.yaml"
"$aviary" calib convert --in "$out/calibration-camchain.yaml" --out "$out/calibration-back.toml"

step "4. A broken calibration is refused with one message naming camera and field"
sed '0,/^matrix = \[ \[ [0-9.e+-]*/s//matrix = [ [ nan/' "$out/calibration.toml" > "$out/broken.toml"
if "$aviary" calib check "$out/broken.toml"; then
  echo "demo: expected the broken calibration to be refused" >&2
  exit 1
fi

cat <<MSG

== Done. Outputs in $out/: calibration.toml (+ .yml, -camchain.yaml, -back.toml), each with
   the effective options beside it (*.options.toml).
   Built so far: the camera model, calibration files (Kalibr, anipose, OpenCV) and their
   checks, recordings (videos + timestamps). Not built yet: the simulator, detection,
   reconstruction, tracking, identities, social analysis and the WILD benchmark; this demo
   will run them end to end once they exist (see the open issues).
MSG

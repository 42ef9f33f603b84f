#!/usr/bin/env bash
# Runs every benchmark and prints its figures. Usage: bench/run_all.sh BUILD_DIR
# Each benchmark pairs an Aviary kernel with a baseline (OpenCV's routine for the same job)
# in the same process, so compare ratios, not absolute times, across machines.
set -euo pipefail
build=${1:-build}
echo "== geometry: undistortion and triangulation, Aviary vs OpenCV (2000 points per iteration)"
"$build/bench/geometry_bench" --benchmark_min_time=0.2 --benchmark_counters_tabular=true
echo "== render: view-frames per second on one core (8-camera rig, 15 birds), and FFV1 encoding apart"
"$build/bench/render_bench" --benchmark_min_time=0.5 --benchmark_counters_tabular=true
echo "== social: the whole analysis of 15 birds' annotations, 15 min vs 1 h vs a 16-hour day"
"$build/bench/social_bench" --benchmark_min_time=0.2 --benchmark_counters_tabular=true
echo "== detect: MOG2 + clean-up vs decoding, and the test ONNX model, per view-frame on one core (15 birds, 8 views, 960x600)"
"$build/bench/detect_bench" --benchmark_min_time=0.5 --benchmark_counters_tabular=true
echo "== reconstruct: pointcloud and stereo per frame-set on one core (8 views 960x600, 15 birds, truth masks), DBSCAN on 30,000 points"
"$build/bench/reconstruct_bench" --benchmark_min_time=0.5 --benchmark_counters_tabular=true
echo "== reconstruct: Aviary's DBSCAN vs scikit-learn's on one frame's pointcloud (480x300 simulated scene, default options)"
tmp=$(mktemp -d)
"$build/src/aviary/cli/aviary" simulate --seed 2 --duration 1 --width 480 --height 300 --out "$tmp/sim" >/dev/null 2>&1
"$build/src/aviary/cli/aviary" reconstruct --truth-instances "$tmp/sim" --calibration "$tmp/sim/calibration.toml" \
  --out "$tmp/c.csv" --dump-points 20 --points-out "$tmp/cloud.ply" >/dev/null 2>&1
/usr/bin/python3 bench/dbscan_vs_sklearn.py "$build" "$tmp/cloud.ply"
echo "== reconstruct: the same at the issue's size, about 30,000 points (960x600 scene, denser pairs)"
"$build/src/aviary/cli/aviary" simulate --seed 2 --duration 1 --out "$tmp/sim960" >/dev/null 2>&1
"$build/src/aviary/cli/aviary" reconstruct --truth-instances "$tmp/sim960" \
  --calibration "$tmp/sim960/calibration.toml" --out "$tmp/c960.csv" --dump-points 20 \
  --points-out "$tmp/cloud960.ply" --max-samples-per-mask 128 --max-matches-per-pixel 4 \
  >/dev/null 2>&1
/usr/bin/python3 bench/dbscan_vs_sklearn.py "$build" "$tmp/cloud960.ply"
rm -rf "$tmp"
echo "== track: tracking time per frame (LPT + re-tracking) for 15, 50 and 100 birds at 40 Hz"
"$build/bench/track_bench" --benchmark_min_time=0.2 --benchmark_counters_tabular=true
echo "== learned segmenter: ms per view-frame at 480x300 and 960x600 (AVIARY_SEGNET_MODEL or a 1-step model)"
"$build/bench/learned_segmenter_bench" --benchmark_min_time=0.5 --benchmark_counters_tabular=true

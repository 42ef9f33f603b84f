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
echo "== learned segmenter: ms per view-frame at 480x300 and 960x600 (AVIARY_SEGNET_MODEL or a 1-step model)"
"$build/bench/learned_segmenter_bench" --benchmark_min_time=0.5 --benchmark_counters_tabular=true

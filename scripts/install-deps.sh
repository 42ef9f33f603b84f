#!/usr/bin/env bash
# Installs the Debian 12 packages Aviary needs to build, test and run its demo.
# Idempotent: when everything is already installed it only asks dpkg and exits in well
# under a second. Where something is missing it runs `apt-get update` once (package lists
# on a fresh machine may be stale or empty) and installs with --no-install-recommends.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libopencv-dev            # video I/O, MOG2, calib3d, dnn
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev  # the simulator's H.264 writer
  libeigen3-dev            # linear algebra (geometry, triangulation)
  libcli11-dev             # command-line parsing
  libtomlplusplus-dev      # TOML (anipose calibration, config files, manifests)
  libyaml-cpp-dev          # YAML (Kalibr camchain files)
  nlohmann-json3-dev       # JSON outputs
  libspdlog-dev libfmt-dev # logging
  libtbb-dev               # parallel loops
  libgtest-dev libgmock-dev googletest
  libbenchmark-dev
  libtorch-dev             # the learned segmenter (CPU-only libtorch 1.13)
  python3-networkx         # tests: the social GraphML files load in networkx
  python3-onnx             # scripts/make_test_onnx_model.py (the detect tests compare its output)
  python3-sklearn          # bench: DBSCAN checked against scikit-learn's
)

missing=()
for p in "${packages[@]}"; do
  # dpkg-query prints "install ok installed" for a fully installed package.
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
if [[ $(id -u) -ne 0 ]]; then
  SUDO=sudo
else
  SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"

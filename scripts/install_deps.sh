#!/usr/bin/env bash
# Installs the Debian packages mlpslam's build, tests, tools and plot scripts need.
# Run as root (or with sudo) on Debian 12. Skips apt entirely when everything is present.
set -euo pipefail
packages=(
  build-essential cmake git
  libeigen3-dev                                   # the core
  libopencv-core-dev libopencv-imgproc-dev        # frontend and tools
  libopencv-features2d-dev libopencv-imgcodecs-dev
  libceres-dev                                    # mlpslam::ceres: local bundle adjustment
  catch2 libbenchmark-dev                         # tests, benchmarks
  libsvm-dev libpugixml-dev nlohmann-json3-dev libcli11-dev   # tools
  python3 python3-matplotlib python3-numpy        # plot scripts
)
if [[ "${MLPSLAM_WITH_PYTHON_REFERENCES:-0}" == 1 ]]; then
  packages+=(python3-torch python3-sklearn)      # scripts/export_torch.py, scripts/compare_*.py
fi
if [[ "${MLPSLAM_WITH_FUZZ:-0}" == 1 ]]; then
  packages+=(clang-16 libfuzzer-16-dev)          # scripts/fuzz.sh only, not the normal build
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}" >&2
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

#!/usr/bin/env bash
# The README's main job on the embedded default (no download): installs what is missing, builds
# the command line, and compares every classifier (the MLP, the MLP with box context, the SVM and
# the three rules) on the labelled points rebuilt from the real KITTI drive and committed under
# data/ — the paper's Table 1, measured. Pass extra classify-eval options after the script name,
# e.g. `bash scripts/demo.sh --seeds 5`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target mlpslam_cli_main
csv=data/kitti_raw_2011_09_26_0001_k1.csv
build/release/bin/mlpslam data check "$csv"
echo
build/release/bin/mlpslam classify-eval --data "$csv" --drop-ambiguous --min-motion-px 1 "$@"

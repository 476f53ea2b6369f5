#!/usr/bin/env bash
# Measures the calibration of the shipped default model (docs/mlp.md, "Calibration and the
# operating point"): `mlpslam calibrate` on the validation part of the split the model was
# trained with, on the real drive (docs/data/calibration/default_k1.json, the figure
# docs/figures/reliability_default.png) and, with --all-sources, on all five of its training
# sources (renders and labels the simulated training sequences into build/default_model_data/
# as scripts/train_default_model.sh does, a few minutes on 2 cores;
# docs/data/calibration/default_all_sources.json). The calibrated copies go to build/calib/;
# data/models/default.txt is not changed. Needs a built release tree and python3-matplotlib.
#
#   bash scripts/make_calibration.sh [--all-sources]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/sim_datasets.sh
bin=build/release/bin/mlpslam
py=python3; [[ -x /usr/bin/python3 ]] && py=/usr/bin/python3  # Debian's, with python3-matplotlib
out=docs/data/calibration
filters=(--drop-ambiguous --min-motion-px 1 --seed 1)
mkdir -p "$out" docs/figures build/calib
"$bin" --quiet calibrate --model data/models/default.txt --data data/kitti_raw_2011_09_26_0001_k1.csv "${filters[@]}" \
  --out build/calib/default_calibrated.txt --report "$out/default_k1.json"
"$py" scripts/plot_reliability.py "$out/default_k1.json" docs/figures/reliability_default.png \
  --title "Default model on the real drive (K = 1, split seed 1): reliability of p(dynamic)"
if [[ ${1:-} == --all-sources ]]; then
  data=build/default_model_data
  sim_generate "$bin" "$data" train
  "$bin" --quiet calibrate --model data/models/default.txt --data "$(sim_csvs train "$data")" \
    --data data/kitti_raw_2011_09_26_0001_k1.csv "${filters[@]}" \
    --out build/calib/default_calibrated_all.txt --report "$out/default_all_sources.json"
fi

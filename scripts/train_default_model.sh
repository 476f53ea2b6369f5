#!/usr/bin/env bash
# Rebuilds data/models/default.txt, the model `mlpslam run` and `mlpslam demo` use when no
# --model is given (embedded in the program at build time), bit for bit: renders and labels the
# eighteen simulated training sequences of scripts/sim_datasets.sh (fixed seeds; never a test
# sequence, never a seed of the suite, never depot): the four streets of Table 1's simulated
# split and the suite's five traffic streets (crossing, jam, overtake, openroad, onramp), each
# once with ideal boxes and once with the detector stand-in's (`label --detector noisy`), into
# build/default_model_data/, then trains mlp+ with fixed seeds on their training
# part (one pooled source) and on the real drive's K = 1 training split (each source split on its
# own, seed 1, the Table 1 filters; the real test split is never trained on). The recipe and its
# reasons are in data/README.md. Needs a built release tree; about 6 minutes on 2 cores (5.7 in
# session 17).
#
#   bash scripts/train_default_model.sh [OUT]     (OUT defaults to data/models/default.txt)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/sim_datasets.sh
bin=build/release/bin/mlpslam
out=${1:-data/models/default.txt}
data=build/default_model_data
rm -rf "$data"
for role in train traffic train_noisy traffic_noisy; do sim_generate "$bin" "$data" "$role"; done
# The decision threshold chosen for the pose on the suite's training streets by
# scripts/choose_threshold.sh (docs/data/threshold/choice.json; session 19's rule: no threshold of
# 0.3-0.95 is told from the best median ATE / none by a paired sign test, so the one that catches
# the most movers within issue 19's 3 % static-point loss: 0.9, loss 2.0 %, against 0.4 chosen by
# the lowest median alone in session 18 and 0.8 in session 17); stored in the model with the
# temperature fitted on the validation parts (`mlpslam calibrate`). Empty: the argmax (0.5), the
# model written as trained.
threshold="0.9"
mapfile -t split < <(default_model_split "$data")
"$bin" --quiet train "${split[@]}" \
  --context-features depth_z,depth_robust_z,box_u,box_v,depth_m,group_size,box_e_re,box_e_d \
  --out "$data/trained.txt" --curves "$data/default.curves.csv" --json
if [[ -z $threshold ]]; then
  cp "$data/trained.txt" "$out.tmp" && mv "$out.tmp" "$out"
else
  "$bin" --quiet calibrate --model "$data/trained.txt" "${split[@]}" --threshold "$threshold" --out "$out"
fi

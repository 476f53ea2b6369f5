#!/usr/bin/env bash
# The default model's operating point chosen for the pose (issue 19, item 2), on training streets
# only: the scenarios of the suite at seeds 6-8 (data/suites/threshold_training.txt), never its
# test seeds 1-5, never depot (the street where the prior breaks), never the real drive.
#
#   1. the training streets simulated and run with `none` and `full` (scripts/bench_suite.sh
#      --suite, into build/suite/threshold_training/);
#   2. the model as train_default_model.sh trains it (build/default_model_data/trained.txt: run
#      that script first), its softmax temperature fitted on the training sources' validation
#      parts and each decision threshold t of THRESHOLDS stored with it (`mlpslam calibrate
#      --threshold t`, into build/threshold/models/);
#   3. `full` with each model on every training street (scripts/measure_variants.sh --suite, into
#      build/threshold/runs/);
#   4. scripts/threshold_table.py: per t the median over the streets of the paired ratio
#      ATE(full at t) / ATE(none), wins against t = 0.5, the live F1 and the static-point loss; the
#      t with the lowest median ratio is the choice (docs/data/threshold/choice.json).
#
#   bash scripts/choose_threshold.sh [--jobs N] [THRESHOLD ...]     about 20 min on 2 cores
#
# The chosen t goes into scripts/train_default_model.sh by hand (its THRESHOLD), with the table.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=2
thresholds=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --jobs) jobs="$2"; shift 2 ;;
    *) thresholds+=("$1"); shift ;;
  esac
done
[[ ${#thresholds[@]} -gt 0 ]] || thresholds=(0.3 0.4 0.5 0.6 0.7 0.8)
suite=data/suites/threshold_training.txt
bin=build/release/bin/mlpslam
trained=build/default_model_data/trained.txt
[[ -s $trained ]] || { echo "choose_threshold.sh: $trained missing (bash scripts/train_default_model.sh first)" >&2; exit 1; }
source scripts/sim_datasets.sh
data=build/default_model_data
mapfile -t split < <(default_model_split "$data")
bash scripts/bench_suite.sh --suite "$suite" --jobs "$jobs"
mkdir -p build/threshold/models
variants=()
for t in "${thresholds[@]}"; do
  m=build/threshold/models/t$t.txt
  [[ -s $m ]] || "$bin" --quiet calibrate --model "$trained" "${split[@]}" --threshold "$t" --out "$m"
  variants+=("t$t=--mode full --model $m")
done
bash scripts/measure_variants.sh --suite "$suite" --out build/threshold/runs --jobs "$jobs" "${variants[@]}"
mkdir -p docs/data/threshold
python3 scripts/threshold_table.py --runs build/threshold/runs --suite build/suite/threshold_training \
  --json docs/data/threshold/choice.json

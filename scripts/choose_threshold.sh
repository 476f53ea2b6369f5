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
#   3. `full` with each model on every training street, the belief off (`run --no-belief`: the
#      threshold is the single-frame decision's, chosen first; the belief is chosen on top of it
#      with --belief, below) (scripts/measure_variants.sh --suite, into build/threshold/runs/);
#   4. scripts/threshold_table.py: per t the median over the streets of the paired ratio
#      ATE(full at t) / ATE(none), wins against t = 0.5, the live F1 and the static-point loss; the
#      choice (docs/data/threshold/choice.json): among the t whose pose a paired sign test cannot
#      tell from the lowest median's, the one with the highest live F1 within a 3 % static-point
#      loss (the script's doc says why).
#
#   bash scripts/choose_threshold.sh [--jobs N] [THRESHOLD ...]     about 25 min on 2 cores
#
# The chosen t goes into scripts/train_default_model.sh by hand (its THRESHOLD), with the table.
#
#   bash scripts/choose_threshold.sh --belief [--jobs N] [THRESHOLD ...]     about 33 min on 2 cores
#
# chooses the belief's rule and threshold the same way (issue 19, items 1 and 2; docs/belief.md):
# `full` with the shipped model, the belief off (`off`: `run --no-belief`) and on at each THRESHOLD
# (default -3 -2 -1 0 1 2; the other belief settings at their defaults), once only adding refusals
# (`bT`: `run --belief --belief-threshold T`) and once overruling the frame's verdicts (`oT`: with
# --belief-overrule), on every training street (into build/belief_choice/runs/); then
# threshold_table.py --prefix b,o --pair-with off --admissible-from 0, `off` competing as a row of
# its own (docs/data/belief_choice/choice.json). Thresholds below 0 are run and shown but not
# admissible: there a point or object seen for the first time is refused at a probability below
# the classifier's decision threshold (at -3 and t = 0.9, from p = 0.31), so new points no longer
# start from the single-frame decision (issue 19, item 1). The choice goes into
# DynamicBeliefConfig's defaults by hand.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=2
belief=0
thresholds=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --jobs) jobs="$2"; shift 2 ;;
    --belief) belief=1; shift ;;
    *) thresholds+=("$1"); shift ;;
  esac
done
suite=data/suites/threshold_training.txt
bin=build/release/bin/mlpslam
trained=build/default_model_data/trained.txt
if [[ $belief == 1 ]]; then
  [[ ${#thresholds[@]} -gt 0 ]] || thresholds=(-3 -2 -1 0 1 2)
else
  [[ ${#thresholds[@]} -gt 0 ]] || thresholds=(0.3 0.4 0.5 0.6 0.7 0.8 0.9 0.95)
  [[ -s $trained ]] || { echo "choose_threshold.sh: $trained missing (bash scripts/train_default_model.sh first)" >&2; exit 1; }
fi
bash scripts/bench_suite.sh --suite "$suite" --jobs "$jobs"
if [[ $belief == 1 ]]; then
  runs=build/belief_choice/runs table=(--prefix b,o --pair-with off --admissible-from 0 --json docs/data/belief_choice/choice.json)
  variants=("off=--mode full --no-belief")
  for t in "${thresholds[@]}"; do variants+=("b$t=--mode full --belief --belief-threshold $t"); done
  for t in "${thresholds[@]}"; do variants+=("o$t=--mode full --belief --belief-overrule --belief-threshold $t"); done
else
  runs=build/threshold/runs table=(--json docs/data/threshold/choice.json)
  source scripts/sim_datasets.sh
  mapfile -t split < <(default_model_split build/default_model_data)
  mkdir -p build/threshold/models
  variants=()
  for t in "${thresholds[@]}"; do
    m=build/threshold/models/t$t.txt
    [[ -s $m ]] || "$bin" --quiet calibrate --model "$trained" "${split[@]}" --threshold "$t" --out "$m"
    variants+=("t$t=--mode full --no-belief --model $m")
  done
fi
bash scripts/measure_variants.sh --suite "$suite" --out "$runs" --jobs "$jobs" "${variants[@]}"
mkdir -p docs/data/threshold docs/data/belief_choice
python3 scripts/threshold_table.py --runs "$runs" --suite build/suite/threshold_training "${table[@]}"

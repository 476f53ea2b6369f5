#!/usr/bin/env bash
# The default model against the detector stand-in's boxes (issue 19, docs/detection.md "A model
# trained on detected boxes"): the model before the retraining (data/models/default.txt at commit
# BEFORE, default 04d6470) and the shipped one, `full` with ideal and with noisy boxes, and
# `boxdrop` with noisy boxes, on every scenario and seed of data/suites/default.txt (detector seed
# 1) and on the real drive at start frames 0-4 with detector seeds 1-3, into
# docs/data/detector_model/NAME/REPLICATE/VARIANT.json (the suite's layout: the suite's own `full`,
# `none` and `boxdrop` runs in docs/data/suite/ are the ideal-box baseline beside them). A run
# whose JSON exists is not done again. The table:
#
#   python3 scripts/variant_table.py --runs docs/data/detector_model full full_before=full \
#       full_noisy=full full_before_noisy=full boxdrop_noisy=boxdrop
#
#   bash scripts/measure_detector_model.sh [--out DIR] [--jobs N] [--before COMMIT]   about 25 min on 2 cores
#
# The simulated sequences must exist (bash scripts/bench_suite.sh makes them in build/suite/data).
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/data/detector_model
jobs=2
before=04d6470
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --before) before="$2"; shift 2 ;;
    *) echo "measure_detector_model.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
mkdir -p build
old=build/default_model_$before.txt
git show "$before:data/models/default.txt" > "$old.tmp" && mv "$old.tmp" "$old"
bash scripts/measure_variants.sh --out "$out" --jobs "$jobs" \
  "full_before=--mode full --model $old" \
  "full_noisy=--mode full --detector noisy --detector-seed 1" \
  "full_before_noisy=--mode full --model $old --detector noisy --detector-seed 1" \
  "boxdrop_noisy=--mode boxdrop --detector noisy --detector-seed 1"
# the drive again with detector seeds 2 and 3 (seed 1 above): one noisy spread over 15 runs; and
# the noise taken apart on the drive, `full` with one kind of noise at a time at seeds 1-3:
# misses only, box jitter only, false positives only (the 5 % scale jitter and the 2 % class
# confusion stay in all three)
drive_variants=()
for seed in 2 3; do
  drive_variants+=("full_noisy_seed$seed=--mode full --detector noisy --detector-seed $seed"
    "full_before_noisy_seed$seed=--mode full --model $old --detector noisy --detector-seed $seed"
    "boxdrop_noisy_seed$seed=--mode boxdrop --detector noisy --detector-seed $seed")
done
for seed in 1 2 3; do
  drive_variants+=("full_noisy_misses_seed$seed=--mode full --detector noisy --detector-seed $seed --detector-jitter-px 0 --detector-false-positives 0"
    "full_noisy_jitter_seed$seed=--mode full --detector noisy --detector-seed $seed --detector-miss 0 --detector-false-positives 0"
    "full_noisy_false_positives_seed$seed=--mode full --detector noisy --detector-seed $seed --detector-miss 0 --detector-jitter-px 0")
done
bash scripts/measure_variants.sh --suite data/suites/drive.txt --out "$out" --jobs "$jobs" "${drive_variants[@]}"

#!/usr/bin/env bash
# Far keypoints mono all run and stereo all run beside the default, which checks them per run
# (`--far-stereo auto`, docs/local_map.md "Far points"): `none` and `full` on every scenario and
# seed of data/suites/default.txt and on the real drive at start frames 0-4, into
# docs/data/far_stereo/NAME/REPLICATE/{none,full}_{mono,stereo}.json. The suite's own runs
# (docs/data/suite/) are the `auto` column; scripts/far_stereo_table.py prints the comparison.
#
#   bash scripts/measure_far_stereo.sh [--out DIR] [--jobs N]     about 45 min on 2 cores (220 runs)
#
# The simulated sequences must exist (bash scripts/bench_suite.sh makes them in build/suite/data).
# The flags go to scripts/measure_variants.sh (a later --out wins over the default).
set -euo pipefail
cd "$(dirname "$0")/.."
exec bash scripts/measure_variants.sh --out docs/data/far_stereo "$@" \
  "none_mono=--mode none --far-stereo mono" "none_stereo=--mode none --far-stereo stereo" \
  "full_mono=--mode full --far-stereo mono" "full_stereo=--mode full --far-stereo stereo"

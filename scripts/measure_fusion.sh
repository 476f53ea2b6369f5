#!/usr/bin/env bash
# Point fusion (ORB-SLAM2's SearchInNeighbors, `run --fuse-points`) and fusion with keyframe
# culling (`--fuse-points --cull-keyframes`, the bounded map) beside the suite's own runs
# (docs/local_map.md "A bounded map"): `none` and `full` fused and `full` bounded on every scenario
# and seed of data/suites/default.txt and on the real drive at start frames 0-4, into
# docs/data/fusion/NAME/REPLICATE/VARIANT.json. The comparison:
#
#   python3 scripts/variant_table.py --runs docs/data/fusion none none_fused=none full full_fused=full full_bounded=full
#
#   bash scripts/measure_fusion.sh [--out DIR] [--jobs N]     about 35 min on 2 cores (165 runs)
#
# The simulated sequences must exist (bash scripts/bench_suite.sh makes them in build/suite/data).
# The flags go to scripts/measure_variants.sh (a later --out wins over the default).
set -euo pipefail
cd "$(dirname "$0")/.."
exec bash scripts/measure_variants.sh --out docs/data/fusion "$@" \
  "none_fused=--mode none --fuse-points" "full_fused=--mode full --fuse-points" \
  "full_bounded=--mode full --fuse-points --cull-keyframes"

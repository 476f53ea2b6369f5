#!/usr/bin/env bash
# Evidence over time measured over the evidence suite's streets (docs/belief.md): `full` with the
# belief stage in each VARIANT below, on every scenario and seed of data/suites/default.txt and the
# real drive at start frames 0-4 (scripts/measure_variants.sh does the runs). The suite's own runs
# (docs/data/suite/: `none`, `oracle`, `boxdrop`, and `full`, which has the belief on since
# session 19; before it, without) are the baseline;
# scripts/belief_table.py prints the comparison. A run whose JSON exists is not done again.
#
#   bash scripts/measure_belief.sh [--out DIR] [--jobs N] [VARIANT=FLAGS ...]
#
# The simulated sequences must exist (bash scripts/bench_suite.sh makes them in build/suite/data).
# docs/data/belief/ was measured with far keypoints mono all run (before `--far-stereo auto`):
# its variants reproduce with "--far-stereo mono" among their flags.
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/data/belief
jobs=2
variants=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    *=*) variants+=("$1"); shift ;;
    *) echo "measure_belief.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
# the variants of docs/belief.md's table
# (single_frame: the belief off, the suite's `full` again with this binary)
[[ ${#variants[@]} -gt 0 ]] || variants=("single_frame=--no-belief" "belief=--belief" "overrule=--belief --belief-overrule"
  "belief_points=--belief --belief-object-weight 0" "overrule_points=--belief --belief-overrule --belief-object-weight 0"
  "belief_t-1=--belief --belief-threshold -1" "belief_d09=--belief --belief-decay 0.9 --belief-cap 6")
full=()
for v in "${variants[@]}"; do full+=("${v%%=*}=--mode full ${v#*=}"); done
exec bash scripts/measure_variants.sh --out "$out" --jobs "$jobs" "${full[@]}"

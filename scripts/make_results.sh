#!/usr/bin/env bash
# Rebuilds the measured tables of docs/results.md: every method on the committed real CSVs,
# five seeds each, filtered and unfiltered, K = 1 and K = 5, plus the box-context ablation, the
# K = 1 -> K = 5 generalisation run, and the ROC curves. Writes docs/data/results/*.{md,json}
# and docs/figures/roc_k1_filtered.png. Takes a few minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/bin/mlpslam
out=docs/data/results
mkdir -p "$out" docs/figures
k1=data/kitti_raw_2011_09_26_0001_k1.csv
k5=data/kitti_raw_2011_09_26_0001_k5.csv
filtered=(--drop-ambiguous --min-motion-px 1)
run() {  # name, then classify-eval arguments
  local name=$1; shift
  echo "== $name" >&2
  "$bin" --quiet classify-eval "$@" > "$out/$name.md"
  "$bin" --quiet classify-eval "$@" --json > "$out/$name.json"
}
run k1_filtered --data "$k1" --seeds 5 "${filtered[@]}" --roc "$out/roc_k1_filtered.csv"
run k1_unfiltered --data "$k1" --seeds 5
run k5_filtered --data "$k5" --seeds 5 "${filtered[@]}"
run k5_unfiltered --data "$k5" --seeds 5
run k1_motion2 --data "$k1" --seeds 5 --drop-ambiguous --min-motion-px 2
run k1_to_k5 --train "$k1" --test "$k5" --seeds 5 "${filtered[@]}"
for cf in depth_z depth_z,depth_robust_z box_u,box_v depth_z,depth_robust_z,box_u,box_v depth_m group_size \
          depth_z,depth_robust_z,box_u,box_v,depth_m,group_size; do
  "$bin" --quiet classify-eval --data "$k1" --seeds 5 "${filtered[@]}" --methods mlp+ --context-features "$cf" --json \
    > "$out/ablation_${cf//,/+}.json"
done
py=python3; [[ -x /usr/bin/python3 ]] && py=/usr/bin/python3  # Debian's, with python3-matplotlib
"$py" scripts/plot_roc.py "$out/roc_k1_filtered.csv" docs/figures/roc_k1_filtered.png

#!/usr/bin/env bash
# Rebuilds the simulated-data tables of docs/results.md ("Table 1 on simulated streets" up to the
# context-feature ablation): simulates and labels the training and test sequences of every
# scenario (scripts/sim_datasets.sh: distinct seeds, no test seed ever trained on), then runs
# classify-eval, five seeds each, with the Table 1 filters (--drop-ambiguous --min-motion-px 1):
#
#   sim_table1        every method, fitted on the simulated training sequences, tested on the test sequences
#   real_k1           every method on the real drive alone (--data: its own 70/20/10 split per seed)
#   sim_to_real       fitted on the simulated training sequences, tested on the real drive's test split
#                     (the rows real_k1 scores, seed by seed; the real drive is not trained on)
#   simreal_to_real   fitted on the simulated training sequences plus the real drive's training split
#                     (each split on its own), tested on the real test split (the shipped model's recipe)
#   real_to_sim       fitted on the real drive's training split, tested on the simulated test sequences
#   simreal_to_sim    mlp and mlp+ fitted on both, tested on the simulated test sequences
#   ablation_*        mlp+ with extra inputs after the three errors, in every direction above
#
# and writes docs/data/results/sim_*.json, docs/data/results/sim_tables.md, and the tables between
# the markers in docs/results.md. Needs a built release tree (cmake --preset release && cmake
# --build --preset release --target mlpslam_cli_main). About 15 minutes on 2 cores.
#
#   bash scripts/make_sim_tables.sh            # fresh data in build/sim_data
#   SIM_DATA_REUSE=1 bash scripts/make_sim_tables.sh   # keep CSVs already in build/sim_data
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/sim_datasets.sh
bin=build/release/bin/mlpslam
out=docs/data/results
data=build/sim_data
mkdir -p "$out"
[[ ${SIM_DATA_REUSE:-0} == 1 ]] || rm -rf "$data"
sim_generate "$bin" "$data"
train=$(sim_csvs train "$data")
test=$(sim_csvs test "$data")
real=data/kitti_raw_2011_09_26_0001_k1.csv
common=(--seeds 5 --drop-ambiguous --min-motion-px 1)
py=python3; [[ -x /usr/bin/python3 ]] && py=/usr/bin/python3

run() {  # name, then classify-eval arguments
  local name=$1; shift
  echo "== $name" >&2
  "$bin" --quiet classify-eval "${common[@]}" "$@" --json > "$out/$name.json"
}
run sim_table1 --train "$train" --test "$test"
run sim_real_k1 --data "$real" --no-timings
run sim_to_real --train "$train" --test "$real" --test-part test --no-timings
run sim_simreal_to_real --train "$train" --train "$real" --test "$real" --test-part test --no-timings
run sim_real_to_sim --train "$real" --test "$test" --no-timings
run sim_simreal_to_sim --train "$train" --train "$real" --test "$test" --methods mlp,mlp+ --no-timings
# the ablation: errors only (mlp) and the four geometric inputs (mlp+) are in the runs above
for cf in depth_m group_size depth_m,group_size depth_z,depth_robust_z,box_u,box_v,depth_m,group_size; do
  tag=${cf//,/+}
  [[ $cf == *depth_z* ]] && tag=all_six
  a=(--methods mlp+ --context-features "$cf" --no-timings)
  run "sim_ablation_${tag}_real" --data "$real" "${a[@]}"
  run "sim_ablation_${tag}_sim" --train "$train" --test "$test" "${a[@]}"
  run "sim_ablation_${tag}_sim_to_real" --train "$train" --test "$real" --test-part test "${a[@]}"
  run "sim_ablation_${tag}_simreal_to_real" --train "$train" --train "$real" --test "$real" --test-part test "${a[@]}"
  run "sim_ablation_${tag}_real_to_sim" --train "$real" --test "$test" "${a[@]}"
  run "sim_ablation_${tag}_simreal_to_sim" --train "$train" --train "$real" --test "$test" "${a[@]}"
done
for f in "$data"/csv/*.label.json; do cp "$f" "$out/sim_label_$(basename "$f" .label.json).json"; done

"$py" scripts/sim_tables.py "$out" > "$out/sim_tables.md"
"$py" - "$out/sim_tables.md" docs/results.md <<'PY'
import sys
tables, page = sys.argv[1], sys.argv[2]
begin, end = "<!-- sim tables: begin (scripts/make_sim_tables.sh) -->", "<!-- sim tables: end -->"
text = open(page).read()
if begin not in text or end not in text:
    sys.exit("docs/results.md lacks the sim-table markers")
head, rest = text.split(begin, 1)
_, tail = rest.split(end, 1)
open(page, "w").write(head + begin + "\n\n" + open(tables).read().strip() + "\n\n" + end + tail)
PY
echo "wrote $out/sim_*.json, $out/sim_tables.md and the tables in docs/results.md" >&2

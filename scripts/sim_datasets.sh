# Sourced by scripts/make_sim_tables.sh and scripts/train_default_model.sh: the simulated
# sequences both use, and how they are rendered and labelled. Training and test sequences of every
# scenario have distinct seeds; no test seed is ever a training seed.
#
#   sim_generate BIN DIR [train|test]   renders and labels every sequence (or those of one role)
#                          into DIR (DIR/csv/<name>.csv, the label counts in <name>.label.json);
#                          a CSV that already exists is kept (delete DIR to start again)
#   sim_csvs train|test    the CSVs of one role, comma-separated (one pooled source)

# name scenario seed frames
sim_train_sequences=(
  "train_parked parked 11 160"
  "train_highway highway 12 160"
  "train_junction junction 13 160"
  "train_static static 14 160"
)
sim_test_sequences=(
  "test_parked parked 21 100"
  "test_highway highway 22 100"
  "test_junction junction 23 100"
  "test_static static 24 100"
)

sim_generate() {  # bin dir [role]
  local bin=$1 dir=$2 role=${3:-all} line name scenario seed frames seqs=()
  [[ $role == test ]] || seqs+=("${sim_train_sequences[@]}")
  [[ $role == train ]] || seqs+=("${sim_test_sequences[@]}")
  mkdir -p "$dir/csv"
  for line in "${seqs[@]}"; do
    read -r name scenario seed frames <<<"$line"
    [[ -s "$dir/csv/$name.csv" ]] && continue
    echo "== simulate and label $name ($scenario, seed $seed, $frames frames)" >&2
    "$bin" --quiet simulate --out "$dir/tree" --seq "$name" --scenario "$scenario" --frames "$frames" --seed "$seed" >/dev/null
    "$bin" --quiet label --kitti-odom "$dir/tree" --seq "$name" --out "$dir/csv/$name.csv" --json > "$dir/csv/$name.label.json"
    rm -rf "$dir/tree/sequences/$name" "$dir/tree/poses/$name.txt"
  done
}

sim_csvs() {  # role dir
  local role=$1 dir=$2 line name list=() seqs
  if [[ $role == train ]]; then seqs=("${sim_train_sequences[@]}"); else seqs=("${sim_test_sequences[@]}"); fi
  for line in "${seqs[@]}"; do
    read -r name _ <<<"$line"
    list+=("$dir/csv/$name.csv")
  done
  local IFS=,
  echo "${list[*]}"
}

# Sourced by scripts/make_sim_tables.sh and scripts/train_default_model.sh: the simulated
# sequences both use, and how they are rendered and labelled. Training and test sequences of every
# scenario have distinct seeds; no test seed is ever a training seed.
#
#   sim_generate BIN DIR [ROLE]   renders and labels every sequence of ROLE (train, test,
#                          train_noisy, test_noisy; default train and test) into DIR
#                          (DIR/csv/<name>.csv, the label counts in <name>.label.json); a CSV
#                          that already exists is kept (delete DIR to start again)
#   sim_csvs ROLE DIR      the CSVs of one role, comma-separated (one pooled source)
#   default_model_split DIR  the default model's sources and split flags, one argument a line,
#                          as `mlpslam train` and `mlpslam calibrate` take them
#
# The traffic roles (traffic, traffic_noisy) are the suite's other street kinds (crossing, jam,
# overtake, openroad, onramp; never depot, the street where the prior breaks) at seeds of their
# own (31-35 and 41-45; the suite tests seeds 1-5 and chooses thresholds on 6-8): the default
# model trains on them beside the four streets of Table 1's simulated split, which
# scripts/make_sim_tables.sh keeps as it was.
#
# The *_noisy roles are labelled with the detector stand-in's boxes (`label --detector noisy
# --detector-seed S`, the fifth field): the same truth, the rows and groups a detector gives
# (label/detected_labels.hpp). Their streets have seeds of their own, so no row has a twin with
# ideal boxes in another role.

# name scenario seed frames [detector-seed]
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
sim_train_noisy_sequences=(
  "train_noisy_parked parked 15 160 115"
  "train_noisy_highway highway 16 160 116"
  "train_noisy_junction junction 17 160 117"
  "train_noisy_static static 18 160 118"
)
sim_traffic_sequences=(
  "traffic_crossing crossing 31 160"
  "traffic_jam jam 32 160"
  "traffic_overtake overtake 33 160"
  "traffic_openroad openroad 34 160"
  "traffic_onramp onramp 35 160"
)
sim_traffic_noisy_sequences=(
  "traffic_noisy_crossing crossing 41 160 141"
  "traffic_noisy_jam jam 42 160 142"
  "traffic_noisy_overtake overtake 43 160 143"
  "traffic_noisy_openroad openroad 44 160 144"
  "traffic_noisy_onramp onramp 45 160 145"
)
sim_test_noisy_sequences=(
  "test_noisy_parked parked 25 100 125"
  "test_noisy_highway highway 26 100 126"
  "test_noisy_junction junction 27 100 127"
  "test_noisy_static static 28 100 128"
)

sim_sequences_of() {  # role -> the lines of that role on stdout
  case "$1" in
    train) printf '%s\n' "${sim_train_sequences[@]}" ;;
    test) printf '%s\n' "${sim_test_sequences[@]}" ;;
    train_noisy) printf '%s\n' "${sim_train_noisy_sequences[@]}" ;;
    test_noisy) printf '%s\n' "${sim_test_noisy_sequences[@]}" ;;
    traffic) printf '%s\n' "${sim_traffic_sequences[@]}" ;;
    traffic_noisy) printf '%s\n' "${sim_traffic_noisy_sequences[@]}" ;;
    all) sim_sequences_of train; sim_sequences_of test ;;
    *) echo "sim_datasets.sh: unknown role $1 (train, test, train_noisy, test_noisy, traffic, traffic_noisy)" >&2; return 2 ;;
  esac
}

sim_generate() {  # bin dir [role]
  local bin=$1 dir=$2 role=${3:-all} lines line name scenario seed frames detector detector_flags
  lines=$(sim_sequences_of "$role")
  mkdir -p "$dir/csv"
  while read -r name scenario seed frames detector; do
    [[ -s "$dir/csv/$name.csv" ]] && continue
    detector_flags=()
    [[ -n $detector ]] && detector_flags=(--detector noisy --detector-seed "$detector")
    echo "== simulate and label $name ($scenario, seed $seed, $frames frames${detector:+, noisy boxes seed $detector})" >&2
    "$bin" --quiet simulate --out "$dir/tree" --seq "$name" --scenario "$scenario" --frames "$frames" --seed "$seed" >/dev/null
    "$bin" --quiet label --kitti-odom "$dir/tree" --seq "$name" "${detector_flags[@]}" --out "$dir/csv/$name.csv" --json > "$dir/csv/$name.label.json"
    rm -rf "$dir/tree/sequences/$name" "$dir/tree/poses/$name.txt"
  done <<<"$lines"
}

sim_csvs() {  # role dir
  local role=$1 dir=$2 lines name list=()
  lines=$(sim_sequences_of "$role")
  while read -r name _; do
    list+=("$dir/csv/$name.csv")
  done <<<"$lines"
  local IFS=,
  echo "${list[*]}"
}

default_model_split() {  # dir: the simulated streets (ideal and noisy boxes) pooled, the drive, the filters, the seed
  local dir=$1
  printf '%s\n' --data "$(sim_csvs train "$dir"),$(sim_csvs traffic "$dir"),$(sim_csvs train_noisy "$dir"),$(sim_csvs traffic_noisy "$dir")" \
    --data data/kitti_raw_2011_09_26_0001_k1.csv --drop-ambiguous --min-motion-px 1 --seed 1
}

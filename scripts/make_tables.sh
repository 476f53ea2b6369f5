#!/usr/bin/env bash
# The paper's trajectory and latency tables, measured: runs `mlpslam run` in every filter mode
# on the shared KITTI raw drive and on simulated `junction` and `parked` streets, with ideal boxes
# (the tracklets / the simulator's exact boxes) and with the noisy detector stand-in (three
# detector seeds), evaluates every trajectory with `mlpslam eval` (RPE over 1 frame and over 10),
# and writes
#   docs/data/results/tables_<sequence>.json   every run's JSON, as `mlpslam run --json` gave it
#   docs/data/results/tables.md                Tables 2, 3 and 5 (and the noisy-box table)
#   docs/figures/trajectories_<sequence>.png   every mode against the ground truth
#   docs/figures/run_<sequence>_full_frame_N.png  a labelled frame of `full` (static blue, dynamic yellow)
# and replaces the part of docs/results.md between the markers `<!-- tables:begin -->` and
# `<!-- tables:end -->` with tables.md.
#
#   bash scripts/make_tables.sh            # everything (about 20 minutes on 2 cores)
#   MLPSLAM_TABLE_SEEDS="1" bash scripts/make_tables.sh   # one detector seed only
#   MLPSLAM_TABLE_MODES="none oracle boxdrop boxes mlp full" bash scripts/make_tables.sh  # no rules
#   MLPSLAM_TABLE_SEQUENCES="kitti_0001" bash scripts/make_tables.sh    # the real drive only
#
# Needs a built release tree (cmake --preset release && cmake --build --preset release).
# `full` uses the shipped default model (run without --model), `mlp` the errors-only
# data/models/mlp_kitti_0001_k1.txt; the rules are fitted on the K = 1 CSV's training split.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/bin/mlpslam
[[ -x $bin ]] || { echo "make_tables.sh: $bin not found; build the release preset first" >&2; exit 1; }
model_errors=data/models/mlp_kitti_0001_k1.txt
fit_on=data/kitti_raw_2011_09_26_0001_k1.csv
out=docs/data/results
runs=$(mktemp -d)
trap 'rm -rf "$runs"' EXIT
mkdir -p "$out" docs/figures
py=python3; [[ -x /usr/bin/python3 ]] && py=/usr/bin/python3
read -r -a seeds <<< "${MLPSLAM_TABLE_SEEDS:-1 2 3}"
read -r -a ideal_modes <<< "${MLPSLAM_TABLE_MODES:-none oracle boxdrop boxes mlp full epipolar pointslot cfp}"
noisy_modes=(oracle boxdrop boxes full)   # none and mlp read no boxes

one_run() {  # name gt tag mode detector-args... -- source-args...
  local name=$1 gt=$2 tag=$3 mode=$4; shift 4
  local det=()
  while [[ $1 != -- ]]; do det+=("$1"); shift; done
  shift
  local extra=()
  case $mode in
    mlp) extra=(--model "$model_errors") ;;
    epipolar|pointslot|cfp) extra=(--fit-on "$fit_on") ;;
  esac
  local base="$runs/${name}__${tag}__${mode}"
  echo "== $name $tag $mode" >&2
  "$bin" --quiet run --threads 1 "$@" --mode "$mode" "${extra[@]}" "${det[@]}" --out "$base.txt" --json > "$base.json"
  "$bin" --quiet eval --gt "$gt" --est "$base.txt" --rpe-step 10 --json > "$base.eval10.json"
}

run_sequence() {  # name gt figure-frame source-args...
  local name=$1 gt=$2 figure=$3; shift 3
  for m in "${ideal_modes[@]}"; do
    local fig=()
    [[ $m == full ]] && fig=(--figure "$figure" --figure-out "docs/figures/run_${name}_full_frame_${figure}.png")
    one_run "$name" "$gt" ideal "$m" --detector ideal "${fig[@]}" -- "$@"
  done
  for s in "${seeds[@]}"; do
    for m in "${noisy_modes[@]}"; do
      one_run "$name" "$gt" "noisy$s" "$m" --detector noisy --detector-seed "$s" -- "$@"
    done
  done
  local plots=()
  for m in none oracle boxdrop boxes mlp full; do
    [[ -f $runs/${name}__ideal__$m.txt ]] && plots+=("$m=$runs/${name}__ideal__$m.txt")
  done
  "$py" scripts/plot_trajectories.py --gt "$gt" --out "docs/figures/trajectories_${name}.png" \
    --title "$name: stereo VO with a local map, every filter mode (ideal boxes)" "${plots[@]}" >/dev/null
}

read -r -a sequences <<< "${MLPSLAM_TABLE_SEQUENCES:-kitti_0001 sim_junction sim_parked}"
for name in "${sequences[@]}"; do
  case $name in
    kitti_0001)
      run_sequence kitti_0001 ../shared/data/kitti_raw/reference/2011_09_26_drive_0001_cam0_poses.txt 53 \
        --kitti-raw ../shared/data/kitti_raw/2011_09_26 --drive 2011_09_26_drive_0001_sync ;;
    sim_*)
      scenario=${name#sim_}
      "$bin" --quiet simulate --out "$runs/sim" --seq "$scenario" --scenario "$scenario" --frames 120 --seed 1 >/dev/null
      run_sequence "$name" "$runs/sim/poses/$scenario.txt" 40 --kitti-odom "$runs/sim" --seq "$scenario" ;;
    *) echo "make_tables.sh: unknown sequence '$name' (kitti_0001, sim_junction, sim_parked, sim_highway, sim_static)" >&2; exit 2 ;;
  esac
done
"$py" scripts/make_tables.py --runs "$runs" --out "$out" --seeds "${seeds[@]}" \
  --sequences "${sequences[@]}" --results docs/results.md
echo "wrote $out/tables.md, $out/tables_*.json, docs/figures/trajectories_*.png and docs/results.md" >&2

#!/usr/bin/env bash
# The frame-to-frame trajectory table (docs/results.md, "Trajectories"): runs `mlpslam run
# --tracker frame` in every filter mode on the shared KITTI raw drive (gap 1) and on simulated
# sequences, evaluates each trajectory, and writes the trajectory table
# (markdown + JSON) to docs/data/results/trajectory_*.{md,json}, a trajectory plot per sequence
# to docs/figures/ and a labelled frame of `full` (static blue, dynamic yellow).
#
#   bash scripts/make_trajectory_table.sh
#
# `full` uses data/models/mlp_plus_kitti_0001_k1.txt, `mlp` the errors-only
# data/models/mlp_kitti_0001_k1.txt, the rules are fitted on the K = 1 CSV's training split. Needs a
# built release tree (cmake --preset release && cmake --build --preset release). About ten minutes
# on 2 cores. The default tracker (local map + local BA) has its tables in scripts/make_tables.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/bin/mlpslam
model_plus=data/models/mlp_plus_kitti_0001_k1.txt
model_errors=data/models/mlp_kitti_0001_k1.txt
fit_on=data/kitti_raw_2011_09_26_0001_k1.csv
out=docs/data/results
runs=$(mktemp -d)
trap 'rm -rf "$runs"' EXIT
mkdir -p "$out" docs/figures
py=python3; [[ -x /usr/bin/python3 ]] && py=/usr/bin/python3
modes=(none oracle boxdrop boxes full mlp epipolar pointslot cfp)

run_sequence() {  # name, gt file, figure frame, then the source arguments of `mlpslam run`
  local name=$1 gt=$2 figure=$3; shift 3
  local plots=()
  for m in "${modes[@]}"; do
    echo "== $name $m" >&2
    local extra=()
    case $m in
      full) extra=(--model "$model_plus" --figure "$figure" --figure-out "docs/figures/run_${name}_full_frame_${figure}.png") ;;
      mlp) extra=(--model "$model_errors") ;;
      epipolar|pointslot|cfp) extra=(--fit-on "$fit_on") ;;
    esac
    "$bin" --quiet run --threads 1 "$@" --tracker frame --mode "$m" "${extra[@]}" --out "$runs/${name}_$m.txt" --json > "$runs/${name}_$m.json"
    plots+=("$m=$runs/${name}_$m.txt")
  done
  "$py" scripts/plot_trajectories.py --gt "$gt" --out "docs/figures/trajectories_${name}.png" \
    --title "$name: frame-to-frame stereo VO, every filter mode" "${plots[@]:0:6}" >/dev/null
  "$py" - "$runs" "$name" "${modes[@]}" > "$out/trajectory_${name}.md" <<'PY'
import json, sys
runs, name, modes = sys.argv[1], sys.argv[2], sys.argv[3:]
rows = []
print("| mode | ATE m | RPE m/frame | RPE deg/frame | t_err % | failed frames | fine-pose inliers | filter ms (median / p90) | live in-box acc % | live candidates: points, acc %, bal. acc %, F1 % |")
print("|---|---|---|---|---|---|---|---|---|---|")
def bal(c):
    r1 = c["tp"] / (c["tp"] + c["fn"]) if c["tp"] + c["fn"] else 0
    r0 = c["tn"] / (c["tn"] + c["fp"]) if c["tn"] + c["fp"] else 0
    return 50 * (r1 + r0)
out = {}
for m in modes:
    j = json.load(open("%s/%s_%s.json" % (runs, name, m)))
    out[m] = j
    ll = j.get("live_labels", {})
    cand = ll.get("candidates", {}); inb = ll.get("in_box", {})
    t = j.get("t_err_pct")
    print("| %s | %.3f | %.4f | %.4f | %s | %d | %.0f | %.2f / %.2f | %s | %s |" % (
        m, j["ate_rmse_m"], j["rpe_trans_m"], j["rpe_rot_deg"], "%.2f" % t if t is not None else "n/a",
        len(j["failures"]), j["mean_fine_inliers"], j["ms"]["filter_overhead"]["median"], j["ms"]["filter_overhead"]["p90"],
        "%.1f" % (100 * inb["accuracy"]) if inb.get("points") else "-",
        "%d, %.1f, %.1f, %.1f" % (cand["points"], 100 * cand["accuracy"], bal(cand), 100 * cand["f1"])
        if m in ("full", "mlp", "epipolar", "pointslot", "cfp") and cand.get("points") else "-"))
json.dump(out, open("%s/%s_all.json" % (runs, name), "w"))
PY
  cp "$runs/${name}_all.json" "$out/trajectory_${name}.json"
}

run_sequence kitti_0001 ../shared/data/kitti_raw/reference/2011_09_26_drive_0001_cam0_poses.txt 53 \
  --kitti-raw ../shared/data/kitti_raw/2011_09_26 --drive 2011_09_26_drive_0001_sync
for scenario in junction parked; do
  "$bin" --quiet simulate --out "$runs/sim" --seq "$scenario" --scenario "$scenario" --frames 120 --seed 1 >/dev/null
  run_sequence "sim_$scenario" "$runs/sim/poses/$scenario.txt" 40 --kitti-odom "$runs/sim" --seq "$scenario"
done
echo "wrote $out/trajectory_*.md and docs/figures/trajectories_*.png" >&2

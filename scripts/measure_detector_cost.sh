#!/usr/bin/env bash
# What detector noise costs each box mode on the shared KITTI raw drive: `mlpslam run` in the
# modes none, oracle, boxdrop, boxes, full with --detector ideal and with --detector noisy for
# three detector seeds (default noise: 10 % misses, 5 px jitter, 0.05 false positives per box),
# one run at a time; then the box modes again with heavy noise (30 % misses, 10 px jitter, 0.2
# false positives per box) to show the cost where it is large enough to see. Writes
# docs/data/results/detector_cost.{md,json}.
#
#   bash scripts/measure_detector_cost.sh [seed ...]      (default seeds: 1 2 3)
#
# Same invocation as scripts/make_trajectory_table.sh (full: data/models/mlp_plus_kitti_0001_k1.txt).
# Needs a built release tree. About 10 minutes on 2 shared cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/bin/mlpslam
model_plus=data/models/mlp_plus_kitti_0001_k1.txt
out=docs/data/results
seeds=("${@:-1 2 3}")
read -r -a seeds <<< "${seeds[*]}"
runs=$(mktemp -d)
trap 'rm -rf "$runs"' EXIT
mkdir -p "$out"
py=python3; [[ -x /usr/bin/python3 ]] && py=/usr/bin/python3
modes=(none oracle boxdrop boxes full)
source_args=(--kitti-raw ../shared/data/kitti_raw/2011_09_26 --drive 2011_09_26_drive_0001_sync)

for m in "${modes[@]}"; do
  extra=()
  [[ $m == full ]] && extra=(--model "$model_plus")
  for d in ideal "${seeds[@]}"; do
    det=(--detector ideal); [[ $d != ideal ]] && det=(--detector noisy --detector-seed "$d")
    echo "== $m ${det[*]}" >&2
    "$bin" --quiet run --threads 1 "${source_args[@]}" --mode "$m" "${extra[@]}" "${det[@]}" \
      --out "$runs/${m}_$d.txt" --json > "$runs/${m}_$d.json"
  done
done
heavy=(--detector-miss 0.3 --detector-jitter-px 10 --detector-false-positives 0.2)
for m in oracle boxdrop boxes full; do
  extra=()
  [[ $m == full ]] && extra=(--model "$model_plus")
  for d in "${seeds[@]}"; do
    echo "== $m heavy --detector-seed $d" >&2
    "$bin" --quiet run --threads 1 "${source_args[@]}" --mode "$m" "${extra[@]}" --detector noisy --detector-seed "$d" "${heavy[@]}" \
      --out "$runs/${m}_heavy_$d.txt" --json > "$runs/${m}_heavy_$d.json"
  done
done

"$py" - "$runs" "${seeds[@]}" > "$out/detector_cost.md" <<'PY'
import json, statistics, sys
runs, seeds = sys.argv[1], sys.argv[2:]
modes = ["none", "oracle", "boxdrop", "boxes", "full"]
out = {}
print("| mode | ATE ideal m | ATE noisy m, seeds %s | noisy median m | noisy spread (max - min) m | median cost m (%%) | failed frames ideal / noisy |" % ", ".join(seeds))
print("|---|---|---|---|---|---|---|")
for m in modes:
    ideal = json.load(open("%s/%s_ideal.json" % (runs, m)))
    noisy = [json.load(open("%s/%s_%s.json" % (runs, m, s))) for s in seeds]
    a = [j["ate_rmse_m"] for j in noisy]
    med = statistics.median(a)
    out[m] = {"ideal": ideal, "noisy": dict(zip(seeds, noisy))}
    print("| %s | %.4f | %s | %.4f | %.4f | %+.4f (%+.0f %%) | %d / %s |" % (
        m, ideal["ate_rmse_m"], ", ".join("%.4f" % x for x in a), med, max(a) - min(a),
        med - ideal["ate_rmse_m"], 100 * (med / ideal["ate_rmse_m"] - 1), len(ideal["failures"]),
        ", ".join(str(len(j["failures"])) for j in noisy)))
print()
print("Detector stand-in over the drive, per seed (the same for every mode):")
print()
print("| seed | true boxes | detections | missed | false positives | tracker boxes | of them on false positives | coasting | track ids |")
print("|---|---|---|---|---|---|---|---|---|")
for s in seeds:
    d = out["boxes"]["noisy"][s]["detector"]
    print("| %s | %d | %d | %d | %d | %d | %d | %d | %d |" % (s, d["truth_boxes"], d["detections"], d["missed"],
          d["false_positives"], d["output_boxes"], d["output_false"], d["output_coasting"], d["tracks"]))
print()
print("Heavy noise (`--detector-miss 0.3 --detector-jitter-px 10 --detector-false-positives 0.2`):")
print()
print("| mode | ATE ideal m | ATE heavy m, seeds %s | heavy median m | spread m | median cost m (%%) | tracker boxes / on false positives / coasting (seed %s) |" % (", ".join(seeds), seeds[0]))
print("|---|---|---|---|---|---|---|")
for m in ["oracle", "boxdrop", "boxes", "full"]:
    heavy = [json.load(open("%s/%s_heavy_%s.json" % (runs, m, s))) for s in seeds]
    out[m]["heavy"] = dict(zip(seeds, heavy))
    a = [j["ate_rmse_m"] for j in heavy]
    med, i = statistics.median(a), out[m]["ideal"]["ate_rmse_m"]
    d = heavy[0]["detector"]
    print("| %s | %.4f | %s | %.4f | %.4f | %+.4f (%+.0f %%) | %d / %d / %d |" % (m, i, ", ".join("%.4f" % x for x in a),
          med, max(a) - min(a), med - i, 100 * (med / i - 1), d["output_boxes"], d["output_false"], d["output_coasting"]))
json.dump(out, open("%s/all.json" % runs, "w"))
PY
cp "$runs/all.json" "$out/detector_cost.json"
cat "$out/detector_cost.md"

#!/usr/bin/env bash
# How the local-map VO scales (issue 21): per-frame time and resident memory against the sequence
# length (500, 1,500, 5,000 frames of one simulated parked street driven once, seed 9) and against
# the ORB feature count (1,000, 2,000, 4,000 at 500 frames). Mode full with the shipped model,
# Ceres local BA, --threads 1 (the same bytes every run). One simulation of the longest length;
# the shorter runs are its first frames (`run --frames N`), so every length sees the same street.
#
#   bash scripts/measure_scaling.sh           runs in docs/data/scaling/ (run JSON + per-frame CSV),
#                                             the table docs/data/scaling/scaling.md and the figure
#                                             docs/figures/scaling.png
#   --quick                                   200/400 frames, 1,000/2,000 features, into build/scaling/
#   --bounded                                 with --fuse-points --cull-keyframes (point fusion and
#                                             keyframe culling), files *_bounded.*
#
# The 5,000-frame simulation takes about 4 minutes and 2.5 GB in build/scaling/data (kept for
# the next run); the runs about 15 minutes. Progress on stderr. Needs build/release/bin/mlpslam.
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; }
lengths=(500 1500 5000) features=(1000 2000 4000) feature_frames=500
out=docs/data/scaling figure=docs/figures/scaling.png suffix="" extra=()
while (($#)); do
  case $1 in
    --quick) lengths=(200 400) features=(1000 2000) feature_frames=200 out=build/scaling/quick figure=build/scaling/quick/scaling.png ;;
    --bounded) suffix=_bounded extra=(--fuse-points --cull-keyframes) ;;
    -h|--help) usage; exit 0 ;;
    *) echo "measure_scaling.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
  shift
done
bin=build/release/bin/mlpslam
[[ -x $bin ]] || { echo "measure_scaling.sh: $bin not found: cmake --preset release && cmake --build build/release --target mlpslam_cli_main" >&2; exit 2; }
longest=${lengths[-1]}
data=build/scaling/data/parked_s9_f$longest
mkdir -p "$out" "$(dirname "$figure")" build/scaling/data
if [[ ! -f $data/poses/00.txt ]]; then
  echo "measure_scaling.sh: simulating parked seed 9, $longest frames into $data" >&2
  rm -rf "$data.tmp"
  "$bin" simulate --out "$data.tmp" --seq 00 --scenario parked --seed 9 --frames "$longest" >/dev/null
  mv "$data.tmp" "$data"
fi
one_run() {  # name, frames, features
  local name=$1$suffix
  echo "measure_scaling.sh: $name ($2 frames, $3 features)" >&2
  "$bin" run --threads 1 --kitti-odom "$data" --seq 00 --mode full --frames "$2" --features "$3" ${extra[@]+"${extra[@]}"} \
    --out "$out/$name.txt" --frames-csv "$out/$name.csv" --json > "$out/$name.json.tmp"
  mv "$out/$name.json.tmp" "$out/$name.json"
  rm -f "$out/$name.txt"
}
for n in "${lengths[@]}"; do one_run "length_$n" "$n" 2000; done
for f in "${features[@]}"; do
  [[ $f == 2000 && $feature_frames == "${lengths[0]}" ]] && { cp "$out/length_${feature_frames}$suffix.json" "$out/features_$f$suffix.json"; cp "$out/length_${feature_frames}$suffix.csv" "$out/features_$f$suffix.csv"; continue; }
  one_run "features_$f" "$feature_frames" "$f"
done
/usr/bin/python3 scripts/plot_scaling.py --dir "$out" --suffix "$suffix" --figure "$figure" \
  --lengths "${lengths[@]}" --features "${features[@]}" > "$out/scaling$suffix.md"
cat "$out/scaling$suffix.md"

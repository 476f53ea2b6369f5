#!/usr/bin/env bash
# Evidence over time measured over the evidence suite's streets (docs/belief.md): `full` with the
# belief stage in each VARIANT below, on every scenario and seed of data/suites/default.txt and the
# real drive at start frames 0-4, one `mlpslam run --json` each, two at a time. The suite's own runs
# (docs/data/suite/, `full` without the belief, `none`, `oracle`, `boxdrop`) are the baseline;
# scripts/belief_table.py prints the comparison. A run whose JSON exists is not done again.
#
#   bash scripts/measure_belief.sh [--out DIR] [--jobs N] [VARIANT=FLAGS ...]
#
# The simulated sequences must exist (bash scripts/bench_suite.sh makes them in build/suite/data).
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
[[ ${#variants[@]} -gt 0 ]] || variants=("single_frame=" "belief=--belief" "overrule=--belief --belief-overrule"
  "belief_points=--belief --belief-object-weight 0" "overrule_points=--belief --belief-overrule --belief-object-weight 0"
  "belief_t-1=--belief --belief-threshold -1" "belief_d09=--belief --belief-decay 0.9 --belief-cap 6")
bin=build/release/bin/mlpslam
data=build/suite/data
raw=../shared/data/kitti_raw/2011_09_26
drive=2011_09_26_drive_0001_sync
[[ -x $bin ]] || { echo "measure_belief.sh: $bin not built (cmake --build --preset release)" >&2; exit 1; }
[[ -d $raw/$drive ]] || { echo "measure_belief.sh: the drive is not at $raw/$drive" >&2; exit 1; }
traj=build/belief/trajectories
mkdir -p "$traj"
jobs_file=$(mktemp)
trap 'rm -f "$jobs_file"' EXIT
while read -r kind name seeds frames _; do
  [[ $kind == scenario ]] || continue
  IFS=- read -r lo hi <<<"$seeds"
  for s in $(seq "$lo" "$hi"); do
    seqdir=$data/${name}_s${s}_f${frames}
    [[ -d $seqdir ]] || { echo "measure_belief.sh: $seqdir missing (run scripts/bench_suite.sh first)" >&2; exit 1; }
    for v in "${variants[@]}"; do
      vname=${v%%=*}; flags=${v#*=}
      json=$out/$name/$s/$vname.json
      [[ -s $json ]] && continue
      echo "mkdir -p $out/$name/$s && $bin --quiet run --threads 1 --kitti-odom $seqdir --seq 00 --mode full $flags --json --out $traj/$name-$s-$vname.txt > $json.tmp && mv $json.tmp $json" >>"$jobs_file"
    done
  done
done < data/suites/default.txt
for first in 0 1 2 3 4; do
  for v in "${variants[@]}"; do
    vname=${v%%=*}; flags=${v#*=}
    json=$out/$drive/$first/$vname.json
    [[ -s $json ]] && continue
    echo "mkdir -p $out/$drive/$first && $bin --quiet run --threads 1 --kitti-raw $raw --drive $drive --first $first --mode full $flags --json --out $traj/drive-$first-$vname.txt > $json.tmp && mv $json.tmp $json" >>"$jobs_file"
  done
done
total=$(wc -l <"$jobs_file")
echo "measure_belief.sh: $total runs, $jobs at a time" >&2
start=$SECONDS
xargs -P "$jobs" -I{} sh -c "{}" <"$jobs_file"
echo "measure_belief.sh: done in $((SECONDS - start)) s" >&2

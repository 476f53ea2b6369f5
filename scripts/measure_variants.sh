#!/usr/bin/env bash
# Runs `mlpslam run` with each VARIANT's flags on every scenario and seed of a suite file
# (data/suites/default.txt unless --suite) and on its real drive at its start frames, one
# `mlpslam run --threads 1 --json` each, N at a time, into OUT/NAME/REPLICATE/VARIANT.json (the
# suite's layout, so the suite's own runs in docs/data/suite/ are the baseline beside them). A run
# whose JSON exists is not done again, unless its sequence was rendered again by another
# simulator version since (the sequence's simulator.txt is kept beside its runs).
#
#   bash scripts/measure_variants.sh --out DIR [--jobs N] [--suite FILE] VARIANT=FLAGS [VARIANT=FLAGS ...]
#
# FLAGS are `mlpslam run` flags and name the mode (e.g. "none_mono=--mode none --far-stereo mono").
# The simulated sequences must exist (bash scripts/bench_suite.sh makes them in build/suite/data).
# Used by scripts/measure_belief.sh (docs/belief.md) and scripts/measure_far_stereo.sh
# (docs/local_map.md).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/run_stamps.sh
out=""
jobs=2
suite=data/suites/default.txt
variants=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --suite) suite="$2"; shift 2 ;;
    *=*) variants+=("$1"); shift ;;
    *) echo "measure_variants.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n $out ]] || { echo "measure_variants.sh: --out DIR is required" >&2; exit 2; }
[[ ${#variants[@]} -gt 0 ]] || { echo "measure_variants.sh: give at least one VARIANT=FLAGS" >&2; exit 2; }
bin=build/release/bin/mlpslam
data=build/suite/data
[[ -x $bin ]] || { echo "measure_variants.sh: $bin not built (cmake --build --preset release)" >&2; exit 1; }
[[ -f $suite ]] || { echo "measure_variants.sh: no suite file $suite" >&2; exit 2; }
traj=build/variants/trajectories
mkdir -p "$traj"
jobs_file=$(mktemp)
trap 'rm -f "$jobs_file"' EXIT
queue() {  # NAME REPLICATE TAG VARIANT INPUT_FLAGS...: the variant's run, unless its JSON exists
  local name=$1 rep=$2 tag=$3 v=$4 vname flags json
  shift 4
  vname=${v%%=*} flags=${v#*=} json=$out/$name/$rep/$vname.json
  [[ -s $json ]] && return 0
  echo "mkdir -p $out/$name/$rep && $bin --quiet run --threads 1 $* $flags --json --out $traj/$tag-$rep-$vname.txt > $json.tmp && mv $json.tmp $json" >>"$jobs_file"
}
while read -r kind name seeds frames _; do
  if [[ $kind == drive ]]; then  # drive DATE_DIR DRIVE FIRSTS PURPOSE
    raw=../shared/data/kitti_raw/$name drive=$seeds
    [[ -d $raw/$drive ]] || { echo "measure_variants.sh: the drive is not at $raw/$drive" >&2; exit 1; }
    IFS=- read -r lo hi <<<"$frames"
    for first in $(seq "$lo" "${hi:-$lo}"); do
      for v in "${variants[@]}"; do queue "$drive" "$first" drive "$v" --kitti-raw "$raw" --drive "$drive" --first "$first"; done
    done
    continue
  fi
  [[ $kind == scenario ]] || continue
  IFS=- read -r lo hi <<<"$seeds"
  for s in $(seq "$lo" "${hi:-$lo}"); do
    seqdir=$data/${name}_s${s}_f${frames}
    [[ -d $seqdir ]] || { echo "measure_variants.sh: $seqdir missing (run scripts/bench_suite.sh --suite $suite first)" >&2; exit 1; }
    drop_stale_runs "$out/$name/$s" "$seqdir/sequences/00/simulator.txt" measure_variants.sh
    keep_stamp "$out/$name/$s" "$seqdir/sequences/00/simulator.txt"
    for v in "${variants[@]}"; do queue "$name" "$s" "$name" "$v" --kitti-odom "$seqdir" --seq 00; done
  done
done < "$suite"
total=$(wc -l <"$jobs_file")
echo "measure_variants.sh: $total runs, $jobs at a time" >&2
start=$SECONDS
xargs -P "$jobs" -I{} sh -c "{}" <"$jobs_file"
echo "measure_variants.sh: done in $((SECONDS - start)) s" >&2

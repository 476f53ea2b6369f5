#!/usr/bin/env bash
# ORB-SLAM2 on every simulated sequence of a suite file, untouched by default (the reference of
# the robustness issue's target, "none's median ATE at most 1.25 x ORB-SLAM2 unmodified on the
# same sequences", docs/local_map.md) or with the filters inside it (--modes oracle boxdrop ...:
# the suite's purposes checked on ORB-SLAM2, docs/suite.md); tables in docs/data/orbslam2/.
#
#   scripts/orbslam2_suite.sh BUILD_DIR [--suite data/suites/default.txt] [--runs 1] [--out docs/data/orbslam2]
#                             [--modes "unmodified"] [--scenarios "crossing jam ..."]
#
# BUILD_DIR is scripts/orbslam2_host.sh's (built on the first call: the peers' source and
# vocabulary from ../shared/peers/orbslam2). The sequences must be simulated already
# (scripts/bench_suite.sh puts them in build/suite/data/NAME_sS_fF). For each one (of the
# --scenarios named, default all) and each of --modes (orbslam2_host.sh's: unmodified is the
# untouched build, oracle, boxdrop, ... the filters inside it), a mode whose
# OUT/NAME_sS_fF/MODE already holds --runs runs is kept; otherwise its runs are done one at a
# time (ORB-SLAM2 paced at the frame rate, as stereo_kitti), and only each run's run.json and the
# sequence's summary.json are kept (the trajectories and logs are deleted), with the sequence's
# simulator.txt: when the sequence is rendered again by another simulator version, its runs are
# done again. Progress on stderr;
# then the table of scripts/orbslam2_suite_table.py.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
source "$repo/scripts/run_stamps.sh"
usage() { sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
[ $# -ge 1 ] || usage
build=$1
shift
suite="$repo/data/suites/default.txt" runs=1 out="$repo/docs/data/orbslam2" modes=unmodified scenarios=""
while [ $# -gt 0 ]; do
  case $1 in
    --suite) suite=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --modes) modes=$2; shift 2 ;;
    --scenarios) scenarios=$2; shift 2 ;;
    *) echo "orbslam2_suite.sh: unknown option $1" >&2; usage ;;
  esac
done
case $runs in ''|*[!0-9]*|0) echo "orbslam2_suite.sh: --runs must be a positive number, got '$runs'" >&2; exit 2 ;; esac
[ -f "$suite" ] || { echo "orbslam2_suite.sh: no suite file $suite" >&2; exit 2; }
peers="$repo/../shared/peers/orbslam2"
data="$repo/build/suite/data"

# NAME SEEDS FRAMES per scenario line; SEEDS as 1-5 or 1,3,7
sequences=()
while read -r kind name seeds frames _; do
  [ "$kind" = scenario ] || continue
  [ -z "$scenarios" ] || [[ " $scenarios " == *" $name "* ]] || continue
  list=()
  IFS=',' read -ra parts <<< "$seeds"
  for p in "${parts[@]}"; do
    if [[ $p == *-* ]]; then list+=($(seq "${p%-*}" "${p#*-}")); else list+=("$p"); fi
  done
  for s in "${list[@]}"; do sequences+=("${name}_s${s}_f${frames}"); done
done < <(sed 's/#.*//' "$suite")
[ ${#sequences[@]} -gt 0 ] || { echo "orbslam2_suite.sh: no scenario lines in $suite${scenarios:+ named $scenarios}" >&2; exit 2; }

bash "$repo/scripts/orbslam2_host.sh" "$peers/ORB_SLAM2-f2e6f51.tar.gz" "$peers/vocabulary.txt.gz" "$build" --build-only
start=$SECONDS k=0
for seq in "${sequences[@]}"; do
  k=$((k + 1))
  stamp="$data/$seq/sequences/00/simulator.txt"
  drop_stale_runs "$out/$seq" "$stamp" "[$k/${#sequences[@]}] $seq"
  for mode in $modes; do
    have=0
    [ -d "$out/$seq/$mode" ] && have=$(find "$out/$seq/$mode" -name run.json | wc -l)
    if [ "$have" -ge "$runs" ]; then
      echo "[$k/${#sequences[@]}] $seq $mode: $have runs kept" >&2
      continue
    fi
    [ -d "$data/$seq/sequences/00" ] || { echo "orbslam2_suite.sh: $data/$seq not simulated (scripts/bench_suite.sh)" >&2; exit 1; }
    # the runs already there are kept: run numbers continue after them
    work=$(mktemp -d)
    bash "$repo/scripts/orbslam2_host.sh" "$peers/ORB_SLAM2-f2e6f51.tar.gz" "$peers/vocabulary.txt.gz" "$build" \
      --odometry "$data/$seq" --sequence 00 --modes "$mode" --runs $((runs - have)) --out "$work" 2>> "$build/suite.log" >/dev/null
    mkdir -p "$out/$seq/$mode"
    keep_stamp "$out/$seq" "$stamp"
    n=$have
    for r in $(seq 1 $((runs - have))); do
      n=$((n + 1))
      mkdir -p "$out/$seq/$mode/$n"
      cp "$work/$mode/$r/run.json" "$out/$seq/$mode/$n/run.json"
    done
    rm -rf "$work"
    "$build/runner-hosted/run_orbslam2" --summarise "$out/$seq" --quiet > /dev/null
    ate=$(python3 -c "import json,sys; print(round(json.load(open(sys.argv[1]))[sys.argv[2]]['ate_median_m'], 3))" "$out/$seq/summary.json" "$mode")
    echo "[$k/${#sequences[@]}] $seq: ORB-SLAM2 $mode ATE median $ate m (elapsed $((SECONDS - start)) s)" >&2
  done
done
python3 "$repo/scripts/orbslam2_suite_table.py" --orbslam2 "$out" --suite-runs "$repo/docs/data/suite"

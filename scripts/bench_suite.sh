#!/usr/bin/env bash
# The evidence suite: simulates every scenario of a suite file at its seeds, runs `mlpslam run` in
# every mode of the suite on each sequence and on the real drive at its start frames, and writes
# the report (medians, ranges, paired comparisons of full, box plots, checks; `mlpslam suite`).
#
#   bash scripts/bench_suite.sh              data/suites/default.txt: runs in docs/data/suite/, report
#                                            docs/results_suite.md, box plots in docs/figures/suite/
#   bash scripts/bench_suite.sh --quick      data/suites/quick.txt: runs, report.md and plots in build/suite/quick/
#   bash scripts/bench_suite.sh --suite F    any suite file: runs, report.md and plots in build/suite/<F's name>/
#   --jobs N                                 jobs at a time (default 2)
#
# Simulated sequences and trajectories go to build/suite/data/. Resumable: a run whose JSON is
# complete, or a sequence already simulated, is not done again (delete the runs folder to start
# over). Builds nothing: needs build/release/bin/mlpslam. Exits with the report's status (1 when
# a purpose check fails or a run is missing, 2 for a bad suite file).
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; }
suite=data/suites/default.txt
quick=0 jobs=2 suite_given=0
while (($#)); do
  case $1 in
    --quick) quick=1 ;;
    --suite) [[ $# -ge 2 ]] || { echo "bench_suite.sh: --suite needs a file" >&2; exit 2; }
             suite=$2 suite_given=1; shift ;;
    --jobs) [[ $# -ge 2 ]] || { echo "bench_suite.sh: --jobs needs a number" >&2; exit 2; }
            jobs=$2; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "bench_suite.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
  shift
done
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "bench_suite.sh: --jobs needs a positive whole number, got '$jobs'" >&2; exit 2; }
((quick && suite_given)) && { echo "bench_suite.sh: --quick and --suite exclude each other" >&2; exit 2; }
((quick)) && suite=data/suites/quick.txt
[[ -f $suite ]] || { echo "bench_suite.sh: no suite file '$suite'" >&2; exit 2; }
bin=build/release/bin/mlpslam
[[ -x $bin ]] || {
  echo "bench_suite.sh: $bin not found: build it first:" >&2
  echo "  cmake --preset release && cmake --build build/release --target mlpslam_cli_main -j1" >&2
  exit 1
}

data=build/suite/data
if ((quick)); then
  runs=build/suite/quick report=build/suite/quick/report.md figures=build/suite/quick summary=build/suite/quick/summary.json
elif [[ $(realpath "$suite") == "$(realpath data/suites/default.txt)" ]]; then
  runs=docs/data/suite report=docs/results_suite.md figures=docs/figures/suite summary=docs/data/suite/summary.json
else
  name=$(basename "$suite"); name=${name%.*}
  runs=build/suite/$name report=build/suite/$name/report.md figures=build/suite/$name summary=build/suite/$name/summary.json
fi
mkdir -p "$data" "$runs" "$figures" "$(dirname "$report")"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

start=$(date +%s)
"$bin" suite plan --suite "$suite" --data "$data" --runs "$runs" --binary "$bin" > "$work/plan.txt"
awk '/^# simulate$/ {p = "sim"; next} /^# run$/ {p = "run"; next} /^#/ || /^$/ {next}
     p == "sim" {print > sim} p == "run" {print > run}' sim="$work/simulate.txt" run="$work/run.txt" "$work/plan.txt"
touch "$work/simulate.txt" "$work/run.txt"

# One job: "k<TAB>command" (the phase, its job count, the start time and the log folder in the
# environment) -> runs the command, its stderr kept in a log shown when it fails.
job() {
  local k=${1%%$'\t'*} cmd=${1#*$'\t'} total=$SUITE_TOTAL phase=$SUITE_PHASE start=$SUITE_START logs=$SUITE_LOGS
  local t0 t1 status=0
  t0=$(date +%s)
  echo "[$k/$total] $phase ${cmd##* } ..." >&2
  bash -c "$cmd" 2> "$logs/$phase-$k.log" || status=$?
  t1=$(date +%s)
  if ((status == 0)); then
    echo "[$k/$total] $phase done in $((t1 - t0)) s (elapsed $((t1 - start)) s): ${cmd##* }" >&2
  else
    echo "[$k/$total] $phase FAILED (status $status) after $((t1 - t0)) s: $cmd" >&2
    sed 's/^/    /' "$logs/$phase-$k.log" | tail -n 20 >&2
    return 1
  fi
}
export -f job

failed=0
run_phase() {  # phase list
  local phase=$1 list=$2 n
  n=$(wc -l < "$list")
  if ((n == 0)); then
    echo "bench_suite.sh: no $phase job to do" >&2
    return 0
  fi
  echo "bench_suite.sh: $n $phase jobs, $jobs at a time" >&2
  mkdir -p "$work/logs"
  awk '{printf "%d\t%s%c", NR, $0, 0}' "$list" |
    SUITE_TOTAL=$n SUITE_PHASE=$phase SUITE_START=$start SUITE_LOGS=$work/logs \
      xargs -0 -P "$jobs" -n 1 bash -c 'job "$1"' _ || failed=1
}
run_phase simulate "$work/simulate.txt"
run_phase run "$work/run.txt"
((failed)) && echo "bench_suite.sh: some jobs failed (see above); the report names the runs they left missing" >&2

status=0
"$bin" suite report --suite "$suite" --runs "$runs" --out "$report" --figures "$figures" --json "$summary" || status=$?
echo "bench_suite.sh: report $report, box plots in $figures, summary $summary ($(($(date +%s) - start)) s, status $status)" >&2
exit "$status"

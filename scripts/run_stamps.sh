# Sourced by scripts/orbslam2_suite.sh and scripts/measure_variants.sh: the runs on a simulated
# sequence are kept beside a copy of the sequence's simulator stamp (sequences/00/simulator.txt,
# sim::simulator_version), so that runs on a sequence rendered again by another simulator version
# are known to be stale and done again.

# drop_stale_runs DIR STAMP WHO: when DIR exists and its simulator.txt differs from STAMP (a copy
# missing counts as different), deletes DIR and says so on stderr, WHO first. When STAMP itself
# is missing (the sequence is not there) DIR is left alone: nothing says its runs are stale.
drop_stale_runs() {
  local dir=$1 stamp=$2 who=$3
  [[ -f $stamp ]] || return 0
  if [[ -d $dir ]] && ! cmp -s "$stamp" "$dir/simulator.txt"; then
    echo "$who: $dir ran on another simulator version than $stamp: done again" >&2
    rm -rf "${dir:?}"
  fi
}

# keep_stamp DIR STAMP: STAMP copied to DIR/simulator.txt (DIR made if missing); fails, saying
# so, when the sequence has no stamp (rendered before stamps: bash scripts/bench_suite.sh renders
# it again).
keep_stamp() {
  [[ -f $2 ]] || { echo "no simulator stamp $2: render the sequence again (bash scripts/bench_suite.sh)" >&2; return 1; }
  mkdir -p "$1" && cp "$2" "$1/simulator.txt"
}

#!/usr/bin/env bash
# ORB-SLAM2 with mlpslam's filters inside it, beside ORB-SLAM2 untouched (issue 20; docs/frontend_adapter.md).
#
#   scripts/orbslam2_host.sh SRC_DIR_OR_TARBALL VOCABULARY BUILD_DIR [options]
#
# 1. Builds, headless, two ORB-SLAM2 trees under BUILD_DIR from SRC (a tarball or a source folder
#    of ORB-SLAM2 f2e6f51), each with ../shared/peers/orbslam2/debian12-headless.patch:
#    `plain/ORB_SLAM2` untouched, `hosted/ORB_SLAM2` with mlpslam's hook calls inserted where
#    examples/orbslam2/hooks.txt says (one call per place, nothing of ORB-SLAM2 removed) and
#    examples/orbslam2/orbslam2_hooks.cpp built into its libORB_SLAM2; then the driver
#    run_orbslam2 against each (runner-plain/, runner-hosted/). A tree already built is kept
#    (--rebuild builds again). About 5 minutes per tree on 2 cores.
# 2. Runs a sequence (default: the shared KITTI raw drive) in each mode, --runs times (ORB-SLAM2
#    is not deterministic: threads), one run at a time, the modes interleaved (run 1 of each, then
#    run 2, ...), paced at the frame rate as stereo_kitti:
#    OUT/MODE/RUN/{trajectory.txt,run.json}; then OUT/summary.json and a table on stdout (median,
#    min-max ATE; ORB-SLAM2's tracking time per frame; lost frames; the filters' time per frame).
#    Mode `unmodified` is the untouched build; the others run in the hosted one.
#
# Options:
#   --kitti-raw DIR --drive NAME        a KITTI raw drive (default: ../shared/data/kitti_raw/2011_09_26,
#                                       2011_09_26_drive_0001_sync)
#   --odometry ROOT --sequence NAME     a KITTI odometry sequence (boxes from its labels.txt, as
#                                       `mlpslam simulate` writes)
#   --settings YAML                     ORB-SLAM2 settings (default: the peers' file for the drive, or
#                                       sim_stereo.yaml with --odometry)
#   --modes "unmodified none ..."       default: unmodified none oracle boxdrop boxes mlp full
#   --runs N                            default 5
#   --out DIR                           default BUILD_DIR/runs/SEQUENCE
#   --model F / --model-without-boxes F the MLP of full / of mlp (defaults: data/models/default.txt, the shipped model `run` uses,
#                                       data/models/mlp_kitti_0001_k1.txt)
#   --fit-on CSV                        the rules' training CSV (default data/kitti_raw_2011_09_26_0001_k1.csv)
#   --hosted-flags "FLAGS"              more flags for run_orbslam2 in the hosted modes (e.g. "--no-belief":
#                                       full without evidence over time, as up to session 18)
#   --frames N                          run the first N frames only
#   --build-only                        build, run nothing
#   --rebuild                           build the trees again
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
peers="$repo/../shared/peers/orbslam2"
usage() { sed -n '2,37p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
[ $# -ge 3 ] || usage
src=$1 vocabulary=$2 build=$3
shift 3
kitti_raw="$repo/../shared/data/kitti_raw/2011_09_26" drive=2011_09_26_drive_0001_sync
odometry="" sequence="" settings="" out="" frames=0 build_only=0 rebuild=0 runs=5 hosted_flags=
modes="unmodified none oracle boxdrop boxes mlp full"
model="$repo/data/models/default.txt" model_nb="$repo/data/models/mlp_kitti_0001_k1.txt"
fit_on="$repo/data/kitti_raw_2011_09_26_0001_k1.csv"
while [ $# -gt 0 ]; do
  case $1 in
    --kitti-raw) kitti_raw=$2; shift 2 ;;
    --drive) drive=$2; shift 2 ;;
    --odometry) odometry=$2; shift 2 ;;
    --sequence) sequence=$2; shift 2 ;;
    --settings) settings=$2; shift 2 ;;
    --modes) modes=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --model) model=$2; shift 2 ;;
    --model-without-boxes) model_nb=$2; shift 2 ;;
    --fit-on) fit_on=$2; shift 2 ;;
    --hosted-flags) hosted_flags=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --build-only) build_only=1; shift ;;
    --rebuild) rebuild=1; shift ;;
    *) echo "orbslam2_host.sh: unknown option $1" >&2; usage ;;
  esac
done
[ -e "$src" ] || { echo "orbslam2_host.sh: no ORB-SLAM2 source at $src" >&2; exit 2; }
[ -f "$vocabulary" ] || { echo "orbslam2_host.sh: no vocabulary at $vocabulary" >&2; exit 2; }
[ -f "$peers/debian12-headless.patch" ] || { echo "orbslam2_host.sh: no build patch at $peers/debian12-headless.patch" >&2; exit 2; }
case $runs in ''|*[!0-9]*|0) echo "orbslam2_host.sh: --runs must be a positive number, got '$runs'" >&2; exit 2 ;; esac
mkdir -p "$build"
build=$(cd "$build" && pwd)
jobs=${JOBS:-2}
log="$build/build.log"

need=()
command -v cmake >/dev/null || need+=(cmake)
command -v g++ >/dev/null || need+=(g++)
for p in libopencv-dev libeigen3-dev libboost-dev nlohmann-json3-dev libcli11-dev libpugixml-dev; do
  dpkg -s "$p" >/dev/null 2>&1 || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then apt-get update -q && apt-get install -y -q "${need[@]}"; fi

# Inserts the hook calls of examples/orbslam2/hooks.txt into the tree $1; fails naming the anchor
# whose count is not the expected one (another ORB-SLAM2 version).
insert_hooks() {
  local tree=$1 file anchor where which total text
  while IFS='|' read -r file anchor where which total text; do
    file=$(echo "$file" | xargs) where=$(echo "$where" | xargs) which=$(echo "$which" | xargs) total=$(echo "$total" | xargs)
    anchor=$(echo "$anchor" | sed 's/^ *//; s/ *$//') text=$(echo "$text" | sed 's/^ *//; s/ *$//')
    awk -v anchor="$anchor" -v where="$where" -v which="$which" -v total="$total" -v text="$text" -v name="$file" '
      function trim(s) { sub(/^[ \t]+/, "", s); sub(/[ \t\r]+$/, "", s); return s }
      BEGIN { n = split(which, w, ","); for (k = 1; k <= n; ++k) pick[w[k]] = 1 }
      { line[NR] = $0; if (trim($0) == anchor) hit[++count] = NR }
      END {
        if (count != total) { printf "hooks: %s: %d lines \"%s\", expected %d\n", name, count, anchor, total > "/dev/stderr"; exit 3 }
        for (k = 1; k <= count; ++k) if (which == "all" || (k in pick)) at[hit[k]] = 1
        for (i = 1; i <= NR; ++i) {
          if ((i in at) && where == "before") print text
          print line[i]
          if ((i in at) && where == "after") print text
        }
      }' "$tree/$file" > "$tree/$file.hooked"
    mv "$tree/$file.hooked" "$tree/$file"
  done < <(grep -v '^#' "$repo/examples/orbslam2/hooks.txt" | grep -v '^\s*$')
  printf '\ninclude("%s/examples/orbslam2/orbslam2_host.cmake")\n' "$repo" >> "$tree/CMakeLists.txt"
}

build_tree() {  # $1 = plain | hosted
  local dest="$build/$1"
  # a tree is kept when built with this script's hooks.txt (the hosted one is then rebuilt
  # incrementally: the hooks' code and the library's headers may have changed)
  local stamp="untouched"
  [ "$1" = hosted ] && stamp=$(cksum < "$repo/examples/orbslam2/hooks.txt")
  if [ $rebuild = 0 ] && [ -f "$dest/ORB_SLAM2/lib/libORB_SLAM2.so" ] && [ "$(cat "$dest/.built" 2>/dev/null)" = "$stamp" ]; then
    echo "ORB-SLAM2 ($1): kept $dest/ORB_SLAM2" >&2
    if [ "$1" = hosted ]; then
      make -C "$dest/ORB_SLAM2/build" -j"$jobs" >>"$log" 2>&1 ||
        { echo "orbslam2_host.sh: rebuilding $dest/ORB_SLAM2 failed; the end of $log:" >&2; tail -30 "$log" >&2; exit 1; }
    fi
  else
    echo "ORB-SLAM2 ($1): building in $dest (log: $log)" >&2
    rm -rf "$dest" && mkdir -p "$dest"
    if [ -d "$src" ]; then cp -r "$src" "$dest/ORB_SLAM2"; else tar -xzf "$src" -C "$dest"; fi
    [ -d "$dest/ORB_SLAM2" ] || { echo "orbslam2_host.sh: $src does not unpack to ORB_SLAM2/" >&2; exit 1; }
    (cd "$dest" && patch -s -p1 -d ORB_SLAM2 < "$peers/debian12-headless.patch")
    [ "$1" = hosted ] && insert_hooks "$dest/ORB_SLAM2"
    for d in Thirdparty/DBoW2 Thirdparty/g2o .; do
      mkdir -p "$dest/ORB_SLAM2/$d/build"
      (cd "$dest/ORB_SLAM2/$d/build" && cmake .. -DCMAKE_BUILD_TYPE=Release >>"$log" 2>&1 && make -j"$jobs" >>"$log" 2>&1) ||
        { echo "orbslam2_host.sh: building $dest/ORB_SLAM2/$d failed; the end of $log:" >&2; tail -30 "$log" >&2; exit 1; }
    done
    echo "$stamp" > "$dest/.built"
  fi
  local hooks=OFF
  [ "$1" = hosted ] && hooks=ON
  cmake -S "$repo/examples/orbslam2" -B "$build/runner-$1" -DORB_SLAM2_DIR="$dest/ORB_SLAM2" \
    -DMLPSLAM_ORBSLAM2_HOOKS=$hooks -DCMAKE_BUILD_TYPE=Release >>"$log" 2>&1 &&
    cmake --build "$build/runner-$1" -j"$jobs" >>"$log" 2>&1 ||
    { echo "orbslam2_host.sh: building run_orbslam2 ($1) failed; the end of $log:" >&2; tail -30 "$log" >&2; exit 1; }
}

build_tree plain
build_tree hosted
# the vocabulary as BUILD_DIR/vocabulary.txt (unpacked when gzipped)
if [ ! -e "$build/vocabulary.txt" ] || [ "$vocabulary" -nt "$build/vocabulary.txt" ]; then
  case $vocabulary in
    *.gz) gzip -dc "$vocabulary" > "$build/vocabulary.txt.tmp" && mv "$build/vocabulary.txt.tmp" "$build/vocabulary.txt" ;;
    *) ln -sfn "$(cd "$(dirname "$vocabulary")" && pwd)/$(basename "$vocabulary")" "$build/vocabulary.txt" ;;
  esac
fi
vocabulary="$build/vocabulary.txt"
[ $build_only = 1 ] && { echo "built: $build/runner-plain/run_orbslam2, $build/runner-hosted/run_orbslam2" >&2; exit 0; }

# absolute paths: each run works in its own folder
for v in model model_nb fit_on; do [ -e "${!v}" ] && printf -v "$v" '%s' "$(cd "$(dirname "${!v}")" && pwd)/$(basename "${!v}")"; done
[ -n "$settings" ] && settings="$(cd "$(dirname "$settings")" && pwd)/$(basename "$settings")"
if [ -n "$odometry" ]; then
  [ -d "$odometry/sequences/$sequence" ] || { echo "orbslam2_host.sh: no sequence $odometry/sequences/$sequence" >&2; exit 2; }
  odometry=$(cd "$odometry" && pwd)
  seq_args=(--odometry "$odometry" --sequence "$sequence") name=$(basename "$odometry")_$sequence
  [ -n "$settings" ] || settings="$peers/sim_stereo.yaml"
else
  [ -d "$kitti_raw/$drive" ] || { echo "orbslam2_host.sh: no drive $kitti_raw/$drive" >&2; exit 2; }
  kitti_raw=$(cd "$kitti_raw" && pwd)
  seq_args=(--kitti-raw "$kitti_raw" --drive "$drive") name=$drive
  [ -n "$settings" ] || settings="$peers/kitti_raw_2011_09_26.yaml"
fi
[ -n "$out" ] || out="$build/runs/$name"
mkdir -p "$out"
out=$(cd "$out" && pwd)
for mode in $modes; do
  case $mode in
    full) [ -f "$model" ] || { echo "orbslam2_host.sh: mode full needs --model, no file $model" >&2; exit 2; } ;;
    mlp) [ -f "$model_nb" ] || { echo "orbslam2_host.sh: mode mlp needs --model-without-boxes, no file $model_nb" >&2; exit 2; } ;;
    epipolar|pointslot|cfp) [ -f "$fit_on" ] || { echo "orbslam2_host.sh: mode $mode needs --fit-on, no file $fit_on" >&2; exit 2; } ;;
  esac
done
frame_args=()
[ "$frames" != 0 ] && frame_args=(--frames "$frames")
# run r of every mode, then run r + 1: interleaved, so that a drift of the machine over the
# minutes of a batch spreads over the modes instead of shifting one of them
for r in $(seq 1 "$runs"); do
for mode in $modes; do
  runner="$build/runner-hosted/run_orbslam2"
  [ "$mode" = unmodified ] && runner="$build/runner-plain/run_orbslam2"
  extra=()
  case $mode in
    full) extra=(--model "$model") ;;
    mlp) extra=(--model "$model_nb") ;;
    epipolar|pointslot|cfp) extra=(--fit-on "$fit_on") ;;
  esac
  # shellcheck disable=SC2206  # word-split on purpose: a list of flags
  [ "$mode" != unmodified ] && [ -n "$hosted_flags" ] && extra+=($hosted_flags)
  {
    dir="$out/$mode/$r"
    mkdir -p "$dir"
    (cd "$dir" && "$runner" --vocabulary "$vocabulary" --settings "$settings" "${seq_args[@]}" "${frame_args[@]}" \
      --mode "$mode" "${extra[@]}" --seed "$r" --out "$dir" --quiet > "$dir/orbslam2.log" 2> "$dir/stderr.log") ||
      { echo "orbslam2_host.sh: $mode run $r failed; see $dir/stderr.log:" >&2; tail -5 "$dir/stderr.log" >&2; exit 1; }
    echo "$mode $r/$runs: $(tail -1 "$dir/stderr.log")" >&2
  }
done
done
"$build/runner-hosted/run_orbslam2" --summarise "$out" --plot "$out/ate.png" --quiet

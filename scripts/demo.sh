#!/usr/bin/env bash
# The README's main job, with nothing to download but Debian packages: installs what is missing
# (scripts/install_deps.sh: apt-get update + install), builds the command line, and runs
# `mlpslam demo`: it simulates the suite scenarios jam and depot at three seeds each, runs the
# stereo VO with the filters none, oracle, boxdrop and full (the shipped default model, embedded
# in the program) on every sequence, prints the ATE and the live classification score of every
# run and the median and range per scenario and mode, and writes a trajectory plot and a labelled
# frame (static points blue, dynamic yellow) to mlpslam-demo/. Extra options go to the demo, e.g.
# `bash scripts/demo.sh --frames 120 --seeds 5 --out-dir /tmp/demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target mlpslam_cli_main
build/release/bin/mlpslam demo "$@"

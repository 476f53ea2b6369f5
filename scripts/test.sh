#!/usr/bin/env bash
# The README's test command (and CI's, .ci/run): installs what is missing, builds the release
# preset once (tests, tools, benchmarks, examples: one build tree), runs every test, then runs
# each reader's libFuzzer harness for 20 s under ASan + UBSan (scripts/fuzz.sh; a crash fails).
# The unit tests under ASan + UBSan in their own tree are scripts/sanitize.sh (run it before a
# submission that touches memory handling; it is not part of this command, to build the tests once).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
bash scripts/install_deps.sh
cmake --preset release >/dev/null
cmake --build --preset release
ctest --preset release
bash scripts/fuzz.sh "${MLPSLAM_FUZZ_SECONDS:-20}"
echo "scripts/test.sh: $((SECONDS - start)) s" >&2

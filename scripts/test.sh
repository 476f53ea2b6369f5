#!/usr/bin/env bash
# The README's test command: installs what is missing, builds the release preset once, runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake --preset release >/dev/null
cmake --build --preset release
ctest --preset release

#!/usr/bin/env bash
# Unit tests under ASan + UBSan (tests tagged [slow] left out), in their own build tree.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake --preset sanitize >/dev/null
cmake --build --preset sanitize
ctest --preset sanitize

#!/usr/bin/env bash
# The test command: installs missing Debian packages, builds, and runs the whole suite twice:
# optimised (preset "release") and under AddressSanitizer + UndefinedBehaviorSanitizer (preset
# "sanitize"). Incremental on a second run. Exits non-zero on any failure or sanitizer report.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
experiments/setup/ensure-deps.sh
for preset in release sanitize; do
  echo "== pkmlab tests: preset $preset"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset"
  ctest --preset "$preset"
done

#!/usr/bin/env bash
# The test command: installs missing Debian packages, builds, and runs the suite twice: every
# test optimised (preset "release"), then under AddressSanitizer + UndefinedBehaviorSanitizer
# (preset "sanitize") the tests labelled "sanitize" (the levels unit and fault: the libraries,
# the configuration property test and the command's fault paths; tests/CMakeLists.txt).
# Incremental on a second run. Exits non-zero on any failure or sanitizer report. Prints the time
# of each phase at its end.
#
#   tests/run.sh           everything (the README's test command; CI runs it)
#   tests/run.sh --quick   the release build's unit tests only (ctest -L unit), for the
#                          edit-compile-test loop; it says what it skips
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
quick=0
case "${1:-}" in
  "") ;;
  --quick) quick=1 ;;
  -h | --help)
    sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
    exit 0
    ;;
  *)
    echo "tests/run.sh: unknown option '$1' (--quick, --help, or none)" >&2
    exit 2
    ;;
esac

phases=()
start=$SECONDS
summary() {
  local p
  echo "== pkmlab tests: time of each phase"
  for p in "${phases[@]}"; do echo "  $p"; done
  printf '  %-34s %5d s\n' "total" $((SECONDS - start))
}
# phase NAME COMMAND...: runs it, records its time (since PHASE_T0 when set); on failure names the
# phase and stops.
phase() {
  local name=$1 t0=${PHASE_T0:-$SECONDS} rc=0
  shift
  echo "== pkmlab tests: $name"
  "$@" || rc=$?
  phases+=("$(printf '%-34s %5d s%s' "$name" $((SECONDS - t0)) \
    "$([ $rc -eq 0 ] || echo "  FAILED (exit $rc)")")")
  if [ $rc -ne 0 ]; then
    summary
    echo "pkmlab tests: phase '$name' failed (exit $rc)" >&2
    exit $rc
  fi
}

quiet() { "$@" >/dev/null; }

phase "Debian packages" experiments/setup/ensure-deps.sh
if [ $quick -eq 1 ]; then
  phase "configure (release)" quiet cmake --preset release
  phase "build (release, unit tests)" cmake --build --preset release --target pkmlab_unit_tests
  phase "test (release, -L unit)" ctest --preset release -L '^unit$'
  summary
  echo "pkmlab tests --quick: skipped the integration, regression, cli, fault, python and install" \
    "levels of the release build and the whole ASan + UBSan pass; tests/run.sh runs them all"
  exit 0
fi
# The release tests run while the sanitize build compiles (both take the 2 cores; the release
# tests' serial parts, such as packaging, would otherwise leave one idle): their output goes to
# build/release/ctest.log, printed when they end.
release_tests() {
  local rc=0
  ctest --preset release >build/release/ctest.log 2>&1 || rc=$?
  if [ $rc -eq 0 ]; then
    echo "== pkmlab tests: release: $(grep -m1 'tests passed' build/release/ctest.log)"
  else
    cat build/release/ctest.log  # with the failed tests' output (outputOnFailure)
  fi
  return $rc
}
phase "configure (release)" quiet cmake --preset release
phase "build (release)" cmake --build --preset release
release_tests &
release_pid=$!
trap 'kill $release_pid 2>/dev/null || true' EXIT  # a failed sanitize build stops them too
release_t0=$SECONDS
phase "configure (sanitize)" quiet cmake --preset sanitize
phase "build (sanitize)" cmake --build --preset sanitize
PHASE_T0=$release_t0 phase "test (release, beside the build)" wait $release_pid
phase "test (sanitize)" ctest --preset sanitize
summary

#!/usr/bin/env bash
# The test command: installs missing Debian packages, builds, and runs the suite twice: every
# test optimised (preset "release"), then under AddressSanitizer + UndefinedBehaviorSanitizer
# (preset "sanitize") the tests labelled "sanitize" (unit, regression, cli: the libraries, the
# configuration property test and the pkmlab command; tests/CMakeLists.txt). Incremental on a
# second run (and through ccache when it is installed). Exits non-zero on any failure or
# sanitizer report. Prints the time of each phase at its end.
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
# phase NAME COMMAND...: runs it, records its time; on failure names the phase and stops.
phase() {
  local name=$1 t0=$SECONDS rc=0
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
  echo "pkmlab tests --quick: skipped the regression, cli, python and install levels of the" \
    "release build and the whole ASan + UBSan pass; tests/run.sh runs them all"
  exit 0
fi
for preset in release sanitize; do
  phase "configure ($preset)" quiet cmake --preset "$preset"
  phase "build ($preset)" cmake --build --preset "$preset"
  phase "test ($preset)" ctest --preset "$preset"
done
summary

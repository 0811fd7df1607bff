#!/usr/bin/env bash
# One command-line test case: cli_case.sh PKMLAB CASE. Bad input must give a clear message that
# names the field or value, a non-zero exit, and no output file.
set -u
pkmlab=$1
case_name=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL [$case_name]: $*"; exit 1; }

# expect_error MESSAGE_PART... -- ARGS: runs pkmlab ARGS, wants exit != 0, every MESSAGE_PART in
# stderr, and nothing written under $tmp/out.
expect_error() {
  local parts=()
  while [ "$1" != "--" ]; do parts+=("$1"); shift; done
  shift
  local err rc
  err=$("$pkmlab" "$@" 2>&1 >/dev/null); rc=$?
  [ $rc -ne 0 ] || fail "exit code 0 for: $*"
  for p in "${parts[@]}"; do
    grep -qF -- "$p" <<<"$err" || fail "message lacks '$p': $err"
  done
  if [ -d "$tmp/out" ] && [ -n "$(find "$tmp/out" -type f)" ]; then
    fail "output written despite the error: $(find "$tmp/out" -type f)"
  fi
  echo "ok [$case_name]: $err"
}

write() { cat > "$tmp/$1"; }

case "$case_name" in
  help)
    out=$("$pkmlab" --help) || fail "--help exited non-zero"
    for sub in kinematics inverse-dynamics report; do
      grep -q "$sub" <<<"$out" || fail "--help does not list $sub"
    done
    "$pkmlab" inverse-dynamics --help >/dev/null || fail "subcommand --help failed"
    ;;
  unreachable_point)
    expect_error "unreachable" "0.9" -- kinematics --point 0 0.9 0 ;;
  malformed_toml)
    printf '[machine]\na = = 0.3\n' | write bad.toml
    expect_error "bad.toml:2:" -- inverse-dynamics --config "$tmp/bad.toml" --out "$tmp/out/f.csv" ;;
  unknown_key)
    printf '[machine]\nlegg = 0.4\n' | write bad.toml
    expect_error "bad.toml:2:" "unknown key" "machine.legg" -- \
      inverse-dynamics --config "$tmp/bad.toml" --out "$tmp/out/f.csv" ;;
  wrong_type)
    printf '[masses]\nm_p = "heavy"\n' | write bad.toml
    expect_error "masses.m_p" "heavy" -- \
      inverse-dynamics --config "$tmp/bad.toml" --out "$tmp/out/f.csv" ;;
  out_of_range)
    printf '[masses]\nm_l = -0.906\n' | write bad.toml
    expect_error "masses.m_l" "-0.906" "positive" -- \
      inverse-dynamics --config "$tmp/bad.toml" --out "$tmp/out/f.csv" ;;
  leg_too_short)
    printf '[machine]\nl = 0.1\n' | write bad.toml
    expect_error "machine.l" "too short" -- \
      inverse-dynamics --config "$tmp/bad.toml" --out "$tmp/out/f.csv" ;;
  bad_w)
    expect_error "--w" "1.5" "[0, 1]" -- inverse-dynamics --w 1.5 --out "$tmp/out/f.csv" ;;
  missing_config)
    expect_error "nope.toml" -- inverse-dynamics --config "$tmp/nope.toml" --out "$tmp/out/f.csv" ;;
  good_run)
    "$pkmlab" inverse-dynamics --out "$tmp/out/f.csv" >/dev/null || fail "good run failed"
    head -n 1 "$tmp/out/f.csv" | grep -qx 't,f1_prototype,f2_prototype,f3_prototype,f1_model,f2_model,f3_model' \
      || fail "wrong header: $(head -n 1 "$tmp/out/f.csv")"
    rows=$(($(wc -l < "$tmp/out/f.csv") - 1))
    [ "$rows" -eq 2001 ] || fail "expected 2001 rows at 1 kHz over [0, 2] s, got $rows"
    [ -f "$tmp/out/run.json" ] || fail "no run.json beside the output"
    grep -q '"pkmlab_version"' "$tmp/out/run.json" || fail "run.json lacks the version"
    if grep -qiE 'nan|inf' "$tmp/out/f.csv"; then fail "non-finite value in the output"; fi
    ;;
  simulate_ok)
    out=$("$pkmlab" simulate --config experiments/configs/simulate_pbrc.toml --out "$tmp/out/sim") \
      || fail "simulate failed: $out"
    [ -f "$tmp/out/sim/timeseries.csv" ] && [ -f "$tmp/out/sim/metrics.json" ] \
      && [ -f "$tmp/out/sim/run.json" ] || fail "missing outputs"
    grep -q '"status": "ok"' "$tmp/out/sim/metrics.json" || fail "metrics.json not ok"
    ;;
  simulate_blowup)
    # Absurd gains make the loop blow up: exit 3, the partial time series under another name,
    # metrics.json saying failed with the time and the state, no timeseries.csv.
    printf '[simulation]\ncontrol = "sampled"\ncontrol_rate_hz = 1000\n[controller]\ntype = "pd_gravity"\nkp = 1e8\nkd = 0\n' | write blow.toml
    err=$("$pkmlab" simulate --config "$tmp/blow.toml" --out "$tmp/out/blow" 2>&1 >/dev/null); rc=$?
    [ $rc -eq 3 ] || fail "exit code $rc, expected 3: $err"
    grep -q "t = " <<<"$err" || fail "message lacks the time: $err"
    [ ! -f "$tmp/out/blow/timeseries.csv" ] || fail "a failed run wrote timeseries.csv"
    [ -f "$tmp/out/blow/timeseries.failed.csv" ] || fail "no timeseries.failed.csv"
    grep -q '"status": "failed"' "$tmp/out/blow/metrics.json" || fail "metrics.json not failed"
    echo "ok [$case_name]: $err"
    ;;
  unknown_controller)
    printf '[controller]\ntype = "lqr"\n' | write bad.toml
    expect_error "controller.type" "lqr" "idc" -- simulate --config "$tmp/bad.toml" --out "$tmp/out/s" ;;
  bad_gain)
    printf '[controller]\ntype = "pbrc"\neps = -0.5\n' | write bad.toml
    expect_error "controller.eps" "-0.5" -- simulate --config "$tmp/bad.toml" --out "$tmp/out/s" ;;
  table2_unknown_row)
    printf '[table2]\nrows = ["idc", "mpc"]\n[controllers.idc]\ntype = "idc"\n' | write bad.toml
    expect_error "controllers.mpc" -- table2 --config "$tmp/bad.toml" --out "$tmp/out/t2" ;;
  *) fail "unknown case" ;;
esac
exit 0

#!/usr/bin/env bash
# One command-line test case: cli_case.sh PKMLAB CASE. Bad input must give a clear message that
# names the field or value, a non-zero exit, and no output file.
pkmlab=$1
case_name=$2
# The temporary folder $tmp, fail, write and expect_error (every run under `timeout`).
# shellcheck source=tests/cli/fault_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"

# refuses_config COMMAND OUT TOML MESSAGE_PART...: with the configuration TOML (printf escapes) as
# $tmp/bad.toml, `pkmlab COMMAND --config $tmp/bad.toml --out $tmp/out/OUT` is refused with every
# MESSAGE_PART in its message and writes nothing (expect_error).
refuses_config() {
  local cmd=$1 out=$2 text=$3
  shift 3
  printf '%b' "$text" | write bad.toml
  expect_error "$@" -- "$cmd" --config "$tmp/bad.toml" --out "$tmp/out/$out"
}

# The first line of a configuration that extends the shipped file $1 (its keys then override).
extending() { printf 'extends = "%s/experiments/configs/%s"\n' "$PWD" "$1"; }

case "$case_name" in
  help)
    out=$("$pkmlab" --help) || fail "--help exited non-zero"
    for sub in kinematics inverse-dynamics report validate-model optimise-w-control optimise-gains; do
      grep -q "$sub" <<<"$out" || fail "--help does not list $sub"
    done
    "$pkmlab" inverse-dynamics --help >/dev/null || fail "subcommand --help failed"
    ;;
  unreachable_point)
    expect_error "unreachable" "0.9" -- kinematics --point 0 0.9 0 ;;
  kinematics_point)
    # At home (0, h0, 0), h0 = sqrt(l^2 - (a - b)^2): the sliders at zero and the actuator
    # singularity measure of the closed form |lambda| = |(b - a) cos(alpha) - h0 sin(alpha)| / l
    # (Table 1: a = 0.336, b = 0.152, l = 0.4, alpha = 30 deg), as the command prints them.
    read -r h0 lam < <(awk 'BEGIN { a = 0.336; b = 0.152; l = 0.4; al = atan2(1, 1) * 4 / 6;
      h0 = sqrt(l * l - (a - b) * (a - b)); lam = ((b - a) * cos(al) - h0 * sin(al)) / l;
      printf "%.15g %.6g\n", h0, (lam < 0 ? -lam : lam) }')
    out=$("$pkmlab" kinematics --point 0 "$h0" 0) || fail "kinematics --point at home failed: $out"
    grep -qF "min |lambda_i| = $lam," <<<"$out" || fail "expected 'min |lambda_i| = $lam,' in: $out"
    qline=$(grep '^q (m)' <<<"$out") || fail "no q line in: $out"
    awk -F'[][,]' '{ for (i = 2; i <= 4; ++i) if ($i > 1e-6 || $i < -1e-6) exit 1 }' <<<"$qline" \
      || fail "the sliders are not at zero at home: $qline"
    echo "ok [$case_name]: $(grep -F 'min |lambda_i|' <<<"$out")" ;;
  malformed_toml)
    refuses_config inverse-dynamics f.csv '[machine]\na = = 0.3\n' "bad.toml:2:" ;;
  unknown_key)
    refuses_config inverse-dynamics f.csv '[machine]\nlegg = 0.4\n' \
      "bad.toml:2:" "unknown key" "machine.legg" ;;
  wrong_type)
    refuses_config inverse-dynamics f.csv '[masses]\nm_p = "heavy"\n' "masses.m_p" "heavy" ;;
  out_of_range)
    refuses_config inverse-dynamics f.csv '[masses]\nm_l = -0.906\n' \
      "masses.m_l" "-0.906" "positive" ;;
  leg_too_short)
    refuses_config inverse-dynamics f.csv '[machine]\nl = 0.1\n' "machine.l" "too short" ;;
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
    [ -f "$tmp/out/f.csv.run.json" ] || fail "no f.csv.run.json beside the output"
    grep -q '"pkmlab_version"' "$tmp/out/f.csv.run.json" || fail "f.csv.run.json lacks the version"
    [ ! -e "$tmp/out/run.json" ] || fail "a folder's run.json written by a single-file command"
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
  bad_plant)
    expect_error "--plant" "ode45" "simbody" -- simulate --plant ode45 --out "$tmp/out/s" ;;
  unknown_controller)
    refuses_config simulate s '[controller]\ntype = "lqr"\n' "controller.type" "lqr" "idc" ;;
  bad_gain)
    refuses_config simulate s '[controller]\ntype = "pbrc"\neps = -0.5\n' "controller.eps" "-0.5" ;;
  table2_unknown_row)
    refuses_config table2 t2 '[table2]\nrows = ["idc", "mpc"]\n[controllers.idc]\ntype = "idc"\n' \
      "controllers.mpc" ;;
  mc_negative_sigma)
    { extending montecarlo_default.toml; printf '[vary.initial_position]\nsigma_mm = -0.2\n'; } \
      | write bad.toml
    expect_error "bad.toml:" "vary.initial_position.sigma_mm" "-0.2" "non-negative" -- \
      montecarlo --config "$tmp/bad.toml" --out "$tmp/out/mc" ;;
  mc_unknown_controller)
    { extending montecarlo_default.toml; printf '[controllers.pbrc]\ntype = "lqr"\n'; } | write bad.toml
    expect_error "controllers.pbrc.type" "lqr" "idc" -- \
      montecarlo --config "$tmp/bad.toml" --out "$tmp/out/mc"
    { extending montecarlo_default.toml; printf '[study]\ncontrollers = ["idc", "mpc"]\n'; } \
      | write bad2.toml
    expect_error "study.controllers" "controllers.mpc" -- \
      montecarlo --config "$tmp/bad2.toml" --out "$tmp/out/mc" ;;
  mc_zero_trials)
    { extending montecarlo_default.toml; printf '[study]\ntrials = 0\n'; } | write bad.toml
    expect_error "study.trials" "0" "at least 1" -- \
      montecarlo --config "$tmp/bad.toml" --out "$tmp/out/mc"
    expect_error "--trials 0" "not an integer in [1, " -- montecarlo --trials 0 --out "$tmp/out/mc" ;;
  validate_bad_algorithm)
    printf '[optimise_w.minimax.global]\nalgorithm = "GN_FOO"\n' | write bad.toml
    expect_error "bad.toml:2:" "optimise_w.minimax.global.algorithm" "GN_FOO" "unknown algorithm" -- \
      validate-model --config "$tmp/bad.toml" --results "$tmp/out"
    printf '[optimise_w_per_leg.rms.local]\nalgorithm = "LD_LBFGS"\n' | write bad2.toml
    expect_error "optimise_w_per_leg.rms.local.algorithm" "needs gradients" -- \
      validate-model --config "$tmp/bad2.toml" --results "$tmp/out" ;;
  validate_empty_box)
    printf '[optimise_w]\nlower = 0.8\nupper = 0.2\n' | write bad.toml
    expect_error "optimise_w.upper" "0.2" "empty" -- \
      validate-model --config "$tmp/bad.toml" --results "$tmp/out" ;;
  validate_good_run)
    # Small budgets: the command's outputs, their provenance, and the same bytes on a second run.
    cat > "$tmp/small.toml" <<'TOML'
[validation]
rate_hz = 100.0
fig5_points = 11
com_tolerance = 1e-3
[optimise_w.minimax]
global = { algorithm = "GN_DIRECT_L", max_evaluations = 20 }
local = { algorithm = "LN_COBYLA", max_evaluations = 40, xtol_abs = 1e-8, initial_step = 0.01 }
[optimise_w_per_leg.minimax]
global = { algorithm = "GN_DIRECT_L", max_evaluations = 40 }
local = { algorithm = "LN_COBYLA", max_evaluations = 60, xtol_abs = 1e-6, initial_step = 0.01 }
[optimise_w_per_leg.rms]
global = { algorithm = "GN_DIRECT_L", max_evaluations = 40 }
local = { algorithm = "LN_BOBYQA", max_evaluations = 60, xtol_abs = 1e-6, initial_step = 0.01 }
TOML
    "$pkmlab" validate-model --config "$tmp/small.toml" --results "$tmp/out" >/dev/null \
      || fail "validate-model failed"
    o="$tmp/out"
    for f in optimisation/w.json optimisation/w_per_leg.json optimisation/w/run.json \
             optimisation/w/history_minimax.csv model_validation/deviation/run.json \
             model_validation/deviation/fig4_forces.csv model_validation/deviation/fig5_range.csv \
             model_validation/deviation/fig6_optimal.csv figures/fig4.png figures/fig5.pdf \
             figures/fig6.png figures/convergence_w.png; do
      [ -s "$o/$f" ] || fail "missing $f"
    done
    for k in '"w"' '"deviation_min_percent"' '"deviation_max_percent"' '"algorithm"' \
             '"evaluations"' '"stopping_reason"' '"seed"' '"pkmlab_version"' '"leg_com_fraction_for_target"'; do
      grep -q "$k" "$o/optimisation/w.json" || fail "w.json lacks $k"
    done
    head -n 1 "$o/optimisation/w/history_minimax.csv" \
      | grep -qx 'evaluation,stage,w,objective,feasible,best_feasible_objective' \
      || fail "history header: $(head -n 1 "$o/optimisation/w/history_minimax.csv")"
    rows=$(($(wc -l < "$o/model_validation/deviation/fig4_forces.csv") - 1))
    [ "$rows" -eq 201 ] || fail "expected 201 samples at 100 Hz, got $rows"
    sums=$(cd "$o" && find . -name '*.json' -o -name '*.csv' | sort | xargs sha256sum)
    "$pkmlab" validate-model --config "$tmp/small.toml" --results "$tmp/out" >/dev/null \
      || fail "second run failed"
    [ "$sums" = "$(cd "$o" && find . -name '*.json' -o -name '*.csv' | sort | xargs sha256sum)" ] \
      || fail "a second run with the same configuration wrote other bytes"
    ;;
  gains_unknown_controller)
    expect_error "--controller lqr" "idc, ridc, pbrc" -- \
      optimise-gains --controller lqr --results "$tmp/out" ;;
  gains_unconstrained_algorithm)
    sed '0,/^global = { algorithm = "GN_ORIG_DIRECT_L"/s//global = { algorithm = "GN_DIRECT_L"/' \
      experiments/configs/optimise_gains.toml | write bad.toml
    expect_error "optimise_gains.idc.global.algorithm" "GN_DIRECT_L" \
      "does not handle nonlinear inequality constraints" "GN_ORIG_DIRECT_L" -- \
      optimise-gains --controller idc --config "$tmp/bad.toml" --results "$tmp/out" ;;
  gains_bad_bounds)
    sed 's/^zeta = { lower = 0.3, upper = 3.0 }/zeta = { lower = 3.0, upper = 0.3 }/' \
      experiments/configs/optimise_gains.toml | write bad.toml
    expect_error "optimise_gains.idc.zeta.upper" "0.3" "must exceed lower" -- \
      optimise-gains --controller idc --config "$tmp/bad.toml" --results "$tmp/out"
    sed 's/^eps = { lower = 0.01, upper = 2.0, scale = "log" }/eps = { lower = 0.0, upper = 2.0, scale = "log" }/' \
      experiments/configs/optimise_gains.toml | write bad2.toml
    expect_error "optimise_gains.ridc.eps.lower" "positive on a log scale" -- \
      optimise-gains --controller ridc --config "$tmp/bad2.toml" --results "$tmp/out" ;;
  gains_unknown_parameter)
    sed -e 's/^parameters = \["omega_n_hz", "zeta"\]/parameters = ["omega_n_hz", "zetta"]/' \
        -e '0,/^zeta = {/s//zetta = {/' experiments/configs/optimise_gains.toml | write bad.toml
    expect_error "optimise_gains.idc.parameters" "'controllers.idc.zetta' cannot be optimised" -- \
      optimise-gains --controller idc --config "$tmp/bad.toml" --results "$tmp/out" ;;
  w_control_bad_points)
    printf '[controller]\ntype = "pbrc"\n[fig15]\npoints = 1\n' | write bad.toml
    expect_error "fig15.points" "1" "[2, 1001]" -- \
      optimise-w-control --config "$tmp/bad.toml" --results "$tmp/out" ;;
  table2_convergence)
    # Issue 22: --convergence runs every row again at rtol and atol / 10. On the realistic 3-PRC
    # (realistic.toml, its IDC and PBRC rows at x0.8) the stable IDC loop's metrics move by less
    # than their limits, and PBRC's limit cycle is reported as such, with its spread.
    { extending realistic.toml; printf '[table2]\nrows = ["idc", "pbrc"]\nuncertainty_factors = [0.8]\n'; } \
      | write conv.toml
    out=$("$pkmlab" table2 --config "$tmp/conv.toml" --out "$tmp/c" --convergence) \
      || fail "table2 --convergence failed: $out"
    python3 - "$tmp/c" <<'PY' || fail "convergence.json does not say what it should"
import json, sys
rows = {r["controller"]: r for r in json.load(open(sys.argv[1] + "/convergence.json"))}
idc, pbrc = rows["IDC"], rows["PBRC"]
assert idc["status"] == "converged", idc
for name, m in idc["metrics"].items():
    assert m["within"] and m["change"] <= m["limit"], (name, m)
assert pbrc["status"] == "limit_cycle" and not pbrc["converged"], pbrc
t2 = {r["controller"]: r for r in json.load(open(sys.argv[1] + "/table2.json"))}
assert t2["IDC"]["convergence"]["status"] == "converged"
print("ok: IDC", idc["summary"], "| PBRC", pbrc["summary"])
PY
    grep -q "^| PBRC | 0.8 | limit_cycle |" "$tmp/c/convergence.md" \
      || fail "convergence.md does not name PBRC's limit cycle: $(cat "$tmp/c/convergence.md")"
    echo "ok [$case_name]" ;;
  effects_cases)
    # pkmlab effects assembles each case from the configuration: its ideal case must be the
    # Table 2 of the same file without the [effects.*] sections, and each effect's case the Table
    # 2 of the file with that section alone (run here by pkmlab table2, byte for byte).
    base='[simulation]\nt_end = 0.3\n[metrics]\nforced_response_lead_s = 1.0\n[table2]\nrows = ["idc", "pd"]\nuncertainty_factors = [0.8]\n[controllers.idc]\ntype = "idc"\nlabel = "IDC"\nomega_n_hz = 3.0\nzeta = 1.0\n[controllers.pd]\ntype = "pd_gravity"\nlabel = "PD+G"\nomega_n_hz = 3.0\nzeta = 1.0\n'
    friction='[effects.friction]\nviscous = 10.0\ncoulomb = 4.0\nsmoothing_velocity = 1e-4\n'
    payload='[effects.payload]\nmass_kg = 0.5\ntime_s = 0.1\n'
    force_limit='[effects.actuator]\nforce_limit = 30.0\n'
    printf '%b' "$base$friction$payload$force_limit" | write all.toml
    printf '%b' "$base" | write ideal.toml
    printf '%b' "$base$friction" | write friction.toml
    printf '%b' "$base$force_limit" | write actuator.toml
    "$pkmlab" effects --config "$tmp/all.toml" --out "$tmp/e" >/dev/null || fail "effects failed"
    for c in ideal friction actuator; do
      "$pkmlab" table2 --config "$tmp/$c.toml" --out "$tmp/t_$c" >/dev/null \
        || fail "table2 on $c.toml failed"
      cmp "$tmp/e/$c/table2.csv" "$tmp/t_$c/table2.csv" \
        || fail "case $c differs from table2 on $c.toml: $(diff "$tmp/e/$c/table2.csv" "$tmp/t_$c/table2.csv")"
    done
    head -n 1 "$tmp/e/actuator/table2.csv" | grep -q ',saturated_s$' \
      || fail "no saturated_s column with the force limit on"
    if head -n 1 "$tmp/e/friction/table2.csv" | grep -q saturated; then
      fail "a saturated_s column without a force limit"
    fi
    for f in friction payload actuator realistic; do
      [ -s "$tmp/e/figures/effect_$f.png" ] && [ -s "$tmp/e/figures/effect_$f.pdf" ] \
        || fail "no figure for $f"
    done
    [ ! -e "$tmp/e/figures/effect_ideal.png" ] || fail "a figure of the ideal case alone"
    rows=$(($(wc -l < "$tmp/e/effects.csv") - 1))
    [ "$rows" -eq 10 ] || fail "effects.csv has $rows rows, expected 5 cases x 2 controllers"
    expect_error "no [effects.*] section" -- effects --config "$tmp/ideal.toml" --out "$tmp/out/e"
    [ ! -e "$tmp/out/e" ] || fail "a refused configuration created its output folder"
    ;;
  hexapod_commands)
    # The 6-DOF machine through the point commands. At home (p = (0, 0, 0.39), R = I) every leg
    # has the closed-form length L = sqrt(r_b^2 + r_p^2 - 2 r_b r_p cos 20 deg + z^2) (its joints
    # 20 deg apart in azimuth); the forward kinematics of six such lengths is home again.
    hex=experiments/configs/hexapod.toml
    L=$(awk 'BEGIN { rb = 0.120; rp = 0.095; z = 0.39; c = cos(20 * atan2(1, 1) / 45);
      printf "%.9f", sqrt(rb * rb + rp * rp - 2 * rb * rp * c + z * z) }')
    out=$("$pkmlab" kinematics --config "$hex" --point 0 0 0.39 0 0 0) \
      || fail "hexapod kinematics --point at home failed: $out"
    qline=$(grep '^q (m)' <<<"$out") || fail "no q line in: $out"
    awk -F'[][,]' -v L="$L" '{ if (NF != 8) exit 1; for (i = 2; i <= 7; ++i)
      if ($i - L > 1e-9 || L - $i > 1e-9) exit 1 }' <<<"$qline" \
      || fail "the six legs are not at L = $L at home: $qline"
    [ "$(grep -c '^J row' <<<"$out")" -eq 6 ] || fail "not six rows of J: $out"
    out=$("$pkmlab" kinematics --config "$hex" --joints "$L" "$L" "$L" "$L" "$L" "$L" \
      --guess 0.002 -0.001 0.392 1 -1 2) || fail "hexapod forward kinematics failed: $out"
    awk -F'[][,]' '/^p \(m\)/ { if ($2 * $2 + $3 * $3 > 1e-20 || $4 - 0.39 > 1e-9 ||
      0.39 - $4 > 1e-9) exit 1; ok = 1 } END { exit !ok }' <<<"$out" \
      || fail "forward kinematics of the home lengths is not home: $out"
    expect_error "--point" "six numbers" "got 3" -- kinematics --config "$hex" --point 0 0 0.39
    expect_error "--joints" "six numbers" -- kinematics --config "$hex" --joints 0.38 0.38 0.38
    "$pkmlab" kinematics --config "$hex" --trajectory --out "$tmp/k.csv" >/dev/null \
      || fail "hexapod kinematics --trajectory failed"
    head -n 1 "$tmp/k.csv" | grep -qx 't,px,py,pz,roll_deg,pitch_deg,yaw_deg,L1,L2,L3,L4,L5,L6,L1_dot,L2_dot,L3_dot,L4_dot,L5_dot,L6_dot,min_abs_lambda,cond_J' \
      || fail "wrong header: $(head -n 1 "$tmp/k.csv")"
    "$pkmlab" inverse-dynamics --config "$hex" --out "$tmp/f.csv" >/dev/null \
      || fail "hexapod inverse-dynamics failed"
    head -n 1 "$tmp/f.csv" | grep -q '^t,f1_prototype,.*,f6_prototype,f1_model,.*,f6_model$' \
      || fail "wrong header: $(head -n 1 "$tmp/f.csv")"
    # The studies not yet sized for orientation refuse the machine, naming it.
    printf '[machine]\ntype = "hexapod"\n' | write hex.toml
    for sub in workspace-w; do
      expect_error "machine.type" "hexapod" "$sub handles machines whose task space is R^3" \
        -- "$sub" --config "$tmp/hex.toml" --results "$tmp/out/r"
    done
    ;;
  *) fail "unknown case" ;;
esac
exit 0

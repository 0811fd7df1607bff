#!/usr/bin/env bash
# pkmlab crosscheck end to end (short run): every output file is written, the summary holds its
# fields, and a bad option writes nothing. Usage: crosscheck_cli.sh PKMLAB
set -u
pkmlab=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL [crosscheck]: $*"; exit 1; }

"$pkmlab" crosscheck --rate 100 --duration 0.2 --out "$tmp/cc" >/dev/null || fail "run failed"
for f in forces.csv forward.csv energy.csv crosscheck.json run.json \
         forces_difference.png forces_difference.pdf forward_difference.png forward_difference.pdf; do
  [ -s "$tmp/cc/$f" ] || fail "missing or empty: $f"
done
[ "$(($(wc -l < "$tmp/cc/forces.csv") - 1))" -eq 201 ] || fail "expected 201 force samples"
# The numbers themselves are checked by test_simbody; here only that the summary holds them.
for key in max_rel_diff_prescribed max_rel_diff_solved own_integrator_max_position_diff_m \
           same_integrator_max_position_diff_m relative_drift constraint_error_m; do
  grep -q "\"$key\"" "$tmp/cc/crosscheck.json" || fail "crosscheck.json lacks $key"
done
grep -q '"pkmlab_version"' "$tmp/cc/run.json" || fail "run.json lacks the version"
# The hexapod (6 legs, a pose with orientation): its forces' six columns, its rotations reported.
"$pkmlab" crosscheck --config experiments/configs/hexapod.toml --rate 100 --duration 0.2 \
  --out "$tmp/hx" >/dev/null || fail "hexapod run failed"
head -1 "$tmp/hx/forces.csv" | grep -q "f6_simbody_solved" || fail "hexapod forces.csv lacks f6"
for key in own_integrator_max_rotation_diff_rad same_integrator_max_rotation_diff_rad; do
  grep -q "\"$key\"" "$tmp/hx/crosscheck.json" || fail "hexapod crosscheck.json lacks $key"
done
if "$pkmlab" crosscheck --duration -1 --out "$tmp/bad" 2>/dev/null; then fail "bad --duration accepted"; fi
[ ! -e "$tmp/bad" ] || fail "output written despite the error"
echo "ok [crosscheck]"

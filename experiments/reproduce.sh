#!/usr/bin/env bash
# The main job: installs missing Debian packages, builds (preset "release"), and writes the whole
# reproduction into results/, ending with results/REPORT.md. Incremental on a second run.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
experiments/setup/ensure-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target pkmlab   # the program only (tests/run.sh builds the rest)
pkmlab=build/release/experiments/pkmlab
# A study whose closed loops may fail by design (the realistic machine's effects alone, the
# paper's 6 Hz mode) exits 3 and marks each failed loop in its outputs: that is its finding.
loops_may_fail() { "$@" || [ $? -eq 3 ]; }
config=experiments/configs/paper.toml
"$pkmlab" kinematics --config "$config" --trajectory --out results/kinematics/trajectory.csv
"$pkmlab" draw --config "$config" --trajectory --out results/draw/prc3   # pictures (REPORT.md)
"$pkmlab" inverse-dynamics --config "$config" --w 0.58 --out results/model_validation/forces.csv
"$pkmlab" table2 --config experiments/configs/table2.toml --out results/table2
"$pkmlab" crosscheck --config "$config" --out results/crosscheck
"$pkmlab" table2 --config experiments/configs/table2.toml --plant simbody --out results/table2_simbody
make -f Makefile.plots PKMLAB="$pkmlab" RESULTS=results figures
"$pkmlab" montecarlo --config experiments/configs/montecarlo_default.toml --out results/montecarlo/default
"$pkmlab" validate-model --config experiments/configs/model_validation.toml --results results
"$pkmlab" optimise-w-control --config experiments/configs/optimise_w_control.toml --results results
# Adaptive control, identification and w across the workspace (docs/MODEL.md section 8).
"$pkmlab" adaptive --config experiments/configs/adaptive.toml --results results
"$pkmlab" adaptive --config experiments/configs/adaptive_exciting.toml \
  --results results/adaptive_exciting   # theta^ converging (gain normalised by the regressor)
"$pkmlab" identify --config experiments/configs/identify.toml --results results
"$pkmlab" workspace-w --config experiments/configs/workspace_w.toml --results results
for controller in idc ridc pbrc; do
  "$pkmlab" optimise-gains --controller "$controller" \
    --config experiments/configs/optimise_gains.toml --results results
done
# The Delta robot (docs/MODEL.md section 6): the same methodology, every result under results/delta.
delta=experiments/configs/delta.toml
"$pkmlab" kinematics --config "$delta" --trajectory --out results/delta/kinematics/trajectory.csv
"$pkmlab" draw --config "$delta" --trajectory --out results/draw/delta
"$pkmlab" inverse-dynamics --config "$delta" --w 0.5 --out results/delta/model_validation/forces.csv
"$pkmlab" validate-model --config experiments/configs/delta_validation.toml --results results/delta
"$pkmlab" table2 --config experiments/configs/delta_table2.toml --out results/delta/table2
"$pkmlab" table2 --config experiments/configs/delta_table2.toml --plant simbody \
  --out results/delta/table2_simbody
"$pkmlab" crosscheck --config "$delta" --out results/delta/crosscheck
make -f Makefile.plots PKMLAB="$pkmlab" RESULTS=results delta-figures
"$pkmlab" adaptive --config experiments/configs/delta_adaptive.toml --results results/delta
"$pkmlab" identify --config experiments/configs/delta_identify.toml --results results/delta
"$pkmlab" workspace-w --config experiments/configs/delta_workspace_w.toml --results results/delta
for controller in idc ridc pbrc; do
  "$pkmlab" optimise-gains --controller "$controller" \
    --config experiments/configs/delta_gains.toml --results results/delta
done
"$pkmlab" montecarlo --config experiments/configs/delta_montecarlo.toml --out results/delta/montecarlo/delta
# The realistic machine (docs/MODEL.md section 7): Table 2 beside the ideal one, each effect alone,
# Monte Carlo with the effects drawn, the gains with the structural mode in the plant, the
# paper's 6 Hz as a drive mode; then the Delta's.
loops_may_fail "$pkmlab" table2 --config experiments/configs/realistic.toml \
  --out results/realistic/table2
loops_may_fail "$pkmlab" effects --config experiments/configs/realistic.toml \
  --out results/realistic/effects
loops_may_fail "$pkmlab" table2 --config experiments/configs/mode_6hz.toml \
  --out results/realistic/mode_6hz
"$pkmlab" montecarlo --config experiments/configs/montecarlo_realistic.toml \
  --out results/realistic/montecarlo
for controller in idc pbrc; do
  "$pkmlab" optimise-gains --controller "$controller" \
    --config experiments/configs/optimise_gains_realistic.toml --results results/realistic
done
loops_may_fail "$pkmlab" table2 --config experiments/configs/delta_realistic.toml \
  --out results/delta/realistic/table2
loops_may_fail "$pkmlab" effects --config experiments/configs/delta_realistic.toml \
  --out results/delta/realistic/effects
for controller in idc pbrc; do
  "$pkmlab" optimise-gains --controller "$controller" \
    --config experiments/configs/delta_gains_realistic.toml --results results/delta/realistic
done
"$pkmlab" montecarlo --config experiments/configs/delta_montecarlo_realistic.toml \
  --out results/delta/realistic/montecarlo
# Speed (wall clock of this machine: reported, not reproducible).
"$pkmlab" bench --out results/bench
"$pkmlab" report --results results --out results/REPORT.md

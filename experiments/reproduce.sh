#!/usr/bin/env bash
# The main job: installs missing Debian packages, builds (preset "release"), and writes the whole
# reproduction into results/, ending with results/REPORT.md. Incremental on a second run. Each
# machine's results go under results/<machine>/ (its registry name: prc3, delta); what belongs
# to no machine (bench/, logs/, timings.json, REPORT.md) at the top.
#
# Each step prints its number, its share of the expected total and the time left, from the last
# run's times (results/timings.csv) or, on a first run, from experiments/setup/reference_timings.csv
# (a run on 2 cores). Each step's output also goes to results/logs/<NN>_<step>.log; a failed step
# names itself and its log and stops the run. The times of this run are written to
# results/timings.csv (after every step: REPORT.md's line reads the steps before the report).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
pkmlab=build/release/experiments/pkmlab
config=experiments/configs/paper.toml
delta=experiments/configs/delta.toml
hexapod=experiments/configs/hexapod.toml
# A study whose closed loops may fail by design (the realistic machine's effects alone, the
# paper's 6 Hz mode) exits 3 and marks each failed loop in its outputs: that is its finding.
loops_may_fail() { "$@" || [ $? -eq 3 ]; }
# The gains by NLopt (optimise-gains) of each CONTROLLER, one step each ("<PREFIX>gains_<c>"):
# gains_steps PREFIX CONFIG RESULTS CONTROLLER...
gains_steps() {
  local prefix=$1 gains_config=$2 results=$3 controller
  shift 3
  for controller in "$@"; do
    step "${prefix}gains_$controller" "$pkmlab" optimise-gains --controller "$controller" \
      --config "$gains_config" --results "$results"
  done
}
# A machine's point commands, one step each ("<PREFIX>kinematics", "<PREFIX>draw",
# "<PREFIX>inverse_dynamics"): IK along its trajectory, its pictures, its inverse dynamics at the
# model's w. point_steps PREFIX CONFIG RESULTS W
point_steps() {
  local prefix=$1 machine_config=$2 results=$3 w=$4
  step "${prefix}kinematics" "$pkmlab" kinematics --config "$machine_config" --trajectory \
    --out "$results/kinematics/trajectory.csv"
  step "${prefix}draw" "$pkmlab" draw --config "$machine_config" --trajectory --out "$results/draw"
  step "${prefix}inverse_dynamics" "$pkmlab" inverse-dynamics --config "$machine_config" \
    --w "$w" --out "$results/model_validation/forces.csv"
}

# The steps, in order: step KEY COMMAND... (KEY names the step in the times and the logs).
steps() {
  step deps experiments/setup/ensure-deps.sh
  step configure cmake --preset release
  step build cmake --build --preset release --target pkmlab  # tests/run.sh builds the rest
  point_steps "" "$config" results/prc3 0.58
  step table2 "$pkmlab" table2 --config experiments/configs/table2.toml --out results/prc3/table2
  step crosscheck "$pkmlab" crosscheck --config "$config" --out results/prc3/crosscheck
  step table2_simbody "$pkmlab" table2 --config experiments/configs/table2.toml --plant simbody \
    --out results/prc3/table2_simbody
  step figures make -f Makefile.plots PKMLAB="$pkmlab" RESULTS=results figures
  step montecarlo "$pkmlab" montecarlo --config experiments/configs/montecarlo_default.toml \
    --out results/prc3/montecarlo/default
  step validate_model "$pkmlab" validate-model --config experiments/configs/model_validation.toml \
    --results results/prc3
  step optimise_w_control "$pkmlab" optimise-w-control \
    --config experiments/configs/optimise_w_control.toml --results results/prc3
  # Adaptive control, identification and w across the workspace (docs/MODEL.md section 8).
  step adaptive "$pkmlab" adaptive --config experiments/configs/adaptive.toml --results results/prc3
  step adaptive_exciting "$pkmlab" adaptive --config experiments/configs/adaptive_exciting.toml \
    --results results/prc3/adaptive_exciting  # theta^ converging (gain normalised by the regressor)
  step identify "$pkmlab" identify --config experiments/configs/identify.toml --results results/prc3
  step workspace_w "$pkmlab" workspace-w --config experiments/configs/workspace_w.toml \
    --results results/prc3
  gains_steps "" experiments/configs/optimise_gains.toml results/prc3 idc ridc pbrc
  # The Delta robot (docs/MODEL.md section 6): the same methodology, every result under
  # results/delta/.
  point_steps delta_ "$delta" results/delta 0.5
  step delta_validate_model "$pkmlab" validate-model \
    --config experiments/configs/delta_validation.toml --results results/delta
  step delta_table2 "$pkmlab" table2 --config experiments/configs/delta_table2.toml \
    --out results/delta/table2
  step delta_table2_simbody "$pkmlab" table2 --config experiments/configs/delta_table2.toml \
    --plant simbody --out results/delta/table2_simbody
  step delta_crosscheck "$pkmlab" crosscheck --config "$delta" --out results/delta/crosscheck
  step delta_figures make -f Makefile.plots PKMLAB="$pkmlab" RESULTS=results delta-figures
  step delta_adaptive "$pkmlab" adaptive --config experiments/configs/delta_adaptive.toml \
    --results results/delta
  step delta_identify "$pkmlab" identify --config experiments/configs/delta_identify.toml \
    --results results/delta
  step delta_workspace_w "$pkmlab" workspace-w --config experiments/configs/delta_workspace_w.toml \
    --results results/delta
  gains_steps "delta_" experiments/configs/delta_gains.toml results/delta idc ridc pbrc
  step delta_montecarlo "$pkmlab" montecarlo --config experiments/configs/delta_montecarlo.toml \
    --out results/delta/montecarlo/default
  # The Gough-Stewart platform (docs/MODEL.md section 10) under results/hexapod/: its point
  # commands, the model validation (and, on three altered prototypes, which part of the legs'
  # dynamics the point masses miss), Table 2 on both plants, adaptive control, Fig. 15, Monte
  # Carlo and the gains under the machine's limits.
  point_steps hexapod_ "$hexapod" results/hexapod 0.5
  step hexapod_validate_model "$pkmlab" validate-model \
    --config experiments/configs/hexapod_validation.toml --results results/hexapod
  for legs in no_leg_inertia coms_at_joints lumped_legs; do
    step "hexapod_validate_$legs" "$pkmlab" validate-model \
      --config "experiments/configs/hexapod_validation_$legs.toml" \
      --results "results/hexapod/legs/$legs"
  done
  step hexapod_table2 "$pkmlab" table2 --config experiments/configs/hexapod_table2.toml \
    --out results/hexapod/table2
  step hexapod_table2_simbody "$pkmlab" table2 --config experiments/configs/hexapod_table2.toml \
    --plant simbody --out results/hexapod/table2_simbody
  step hexapod_crosscheck "$pkmlab" crosscheck --config "$hexapod" \
    --out results/hexapod/crosscheck
  step hexapod_figures make -f Makefile.plots PKMLAB="$pkmlab" RESULTS=results hexapod-figures
  step hexapod_adaptive "$pkmlab" adaptive --config experiments/configs/hexapod_adaptive.toml \
    --results results/hexapod
  step hexapod_identify "$pkmlab" identify --config experiments/configs/hexapod_identify.toml \
    --results results/hexapod
  step hexapod_optimise_w_control "$pkmlab" optimise-w-control \
    --config experiments/configs/hexapod_w_control.toml --results results/hexapod
  step hexapod_montecarlo "$pkmlab" montecarlo --config experiments/configs/hexapod_montecarlo.toml \
    --out results/hexapod/montecarlo/default
  gains_steps "hexapod_" experiments/configs/hexapod_gains.toml results/hexapod idc ridc pbrc
  # The realistic machine (docs/MODEL.md section 7): Table 2 beside the ideal one, each effect
  # alone, Monte Carlo with the effects drawn, the gains with the structural mode in the plant,
  # the paper's 6 Hz as a drive mode; then the Delta's.
  step realistic_table2 loops_may_fail "$pkmlab" table2 --config experiments/configs/realistic.toml \
    --out results/prc3/realistic/table2 --convergence
  step realistic_effects loops_may_fail "$pkmlab" effects \
    --config experiments/configs/realistic.toml --out results/prc3/realistic/effects
  step mode_6hz loops_may_fail "$pkmlab" table2 --config experiments/configs/mode_6hz.toml \
    --out results/prc3/realistic/mode_6hz
  step realistic_montecarlo "$pkmlab" montecarlo \
    --config experiments/configs/montecarlo_realistic.toml --out results/prc3/realistic/montecarlo \
    --convergence 16
  gains_steps "realistic_" experiments/configs/optimise_gains_realistic.toml \
    results/prc3/realistic idc pbrc
  step delta_realistic_table2 loops_may_fail "$pkmlab" table2 \
    --config experiments/configs/delta_realistic.toml --out results/delta/realistic/table2 \
    --convergence
  step delta_realistic_effects loops_may_fail "$pkmlab" effects \
    --config experiments/configs/delta_realistic.toml --out results/delta/realistic/effects
  gains_steps "delta_realistic_" experiments/configs/delta_gains_realistic.toml \
    results/delta/realistic idc pbrc
  step delta_realistic_montecarlo "$pkmlab" montecarlo \
    --config experiments/configs/delta_montecarlo_realistic.toml \
    --out results/delta/realistic/montecarlo --convergence 16
  # The realistic hexapod (docs/MODEL.md section 10.9): Table 2 with every effect and each
  # effect alone.
  step hexapod_realistic_table2 loops_may_fail "$pkmlab" table2 \
    --config experiments/configs/hexapod_realistic.toml --out results/hexapod/realistic/table2 \
    --convergence
  step hexapod_realistic_effects loops_may_fail "$pkmlab" effects \
    --config experiments/configs/hexapod_realistic.toml --out results/hexapod/realistic/effects
  # Speed (wall clock of this machine: reported, not reproducible).
  step bench "$pkmlab" bench --out results/bench
  step report "$pkmlab" report --results results --out results/REPORT.md
}

source experiments/setup/progress.sh
progress_run steps

#include "experiments/studies/montecarlo/study.hpp"

#include <fmt/core.h>

#include <algorithm>

#include "core/errors.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/tracking_io.hpp"
#include "experiments/io/trials_csv.hpp"

namespace pkmlab {

struct Study::Worker {
  ClosedLoopSimulator sim;
  TrackingOutcome outcome;  // reused: no allocation when trials repeat
};

namespace {

// The drawn effects' columns of trials.csv (their names do not depend on the trial).
std::vector<std::string> effect_columns(const StudyConfig& cfg) {
  std::vector<std::string> names;
  for (const auto& cell : trial_effect_cells(cfg.vary.effects, cfg.sim.effects))
    names.emplace_back(cell.first);
  return names;
}

}  // namespace

Study::Study(const TomlTable& root, StudyConfig config, int workers)
    : cfg_(std::move(config)),
      root_(root),
      scenario_(cfg_.sim),
      model_(scenario_.controller_model(cfg_.controller_mass_factor)),
      columns_(trial_csv_columns(scenario_.machine()->parameters().specs(), effect_columns(cfg_),
                                 cfg_.sim.effects.plant.actuator.force_limit > 0.0,
                                 cfg_.sim.sim.mode == ControlMode::Sampled,
                                 scenario_.machine()->task_space().has_orientation())) {
  if (workers < 1) throw Error("Study: need at least one worker");
  for (const StudyController& c : cfg_.controllers)
    specs_.push_back(read_controller(root_.sub("controllers").sub(c.key)));
  for (std::size_t c = 0; c < cfg_.controllers.size(); ++c)
    controllers_.push_back(build(c, {}, {}));
  for (int w = 0; w < workers; ++w) workers_.push_back(std::make_unique<Worker>());
  if (cfg_.robust_design) {
    // Every gain of the search box must make a controller: check the corners now.
    const RobustDesignConfig& rd = *cfg_.robust_design;
    for (std::size_t c = 0; c < cfg_.controllers.size(); ++c)
      if (cfg_.controllers[c].key == rd.controller) {
        build(c, rd.parameters, rd.lower, "robust_design.lower");
        build(c, rd.parameters, rd.upper, "robust_design.upper");
      }
  }
}

Study::~Study() = default;

std::unique_ptr<Controller> Study::build(std::size_t c, const std::vector<std::string>& names,
                                         const std::vector<double>& values,
                                         const char* field) const {
  const std::string& key = cfg_.controllers.at(c).key;
  const TomlTable sec = root_.sub("controllers").sub(key);
  ControllerContext ctx = scenario_.context(cfg_.controller_mass_factor);
  ctx.model = model_;
  if (names.empty()) return build_controller(sec, specs_.at(c), ctx);
  // The section's typed parameters with the overridden values: the same validation as the file.
  ControllerSpec spec = specs_.at(c);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!spec.has_key(names[i]))
      throw ConfigError(root_.file(), 0, 0, "robust_design.parameters", "",
                        "'" + names[i] + "' is not a parameter of controllers." + key);
    try {
      spec.set(names[i], values.at(i));
    } catch (const ParameterError& e) {
      throw ConfigError(root_.file(), 0, 0, field, ParameterError::format_value(values.at(i)),
                        "element " + std::to_string(i) + " (" + names[i] + "): " + e.what());
    }
  }
  return build_controller(sec, spec, ctx);
}

void Study::override_controller(std::size_t c, const std::vector<std::string>& names,
                                const std::vector<double>& values) {
  controllers_.at(c) = build(c, names, values);
}

void Study::reset_controllers() {
  for (std::size_t c = 0; c < cfg_.controllers.size(); ++c) controllers_[c] = build(c, {}, {});
}

TrialDraw Study::draw(std::uint64_t seed, std::int64_t k) const {
  const Perturbations& p = cfg_.vary;
  const ParameterSet& nominal = machine().parameters();
  const auto value = [&](const Distribution& dist, std::uint64_t purpose) {
    rng::CounterRng r = trial_rng(seed, k, purpose);
    return dist.sample(r);
  };
  TrialDraw d;
  d.trial = k;
  d.parameters = nominal;
  for (const ParameterDraw& pd : p.parameters) {
    const ParameterSpec& spec = nominal.specs()[pd.index];
    const double nom = nominal.at(pd.index);
    if (spec.draw == DrawMode::Relative) {
      // A heavier body of the same shape has a proportionally larger inertia.
      double v = nom;
      if (!spec.scales_with.empty())
        v = nom * (d.parameters[spec.scales_with] / nominal[spec.scales_with]);
      d.parameters.set(pd.index, v * (1.0 + value(*pd.dist, spec.stream)));
    } else if (pd.dist) {
      d.parameters.set(pd.index, value(*pd.dist, spec.stream));
    }
  }
  d.payload_kg = value(p.payload_kg, kStreamPayload);
  d.payload_gyration_m = p.payload_gyration_m;
  d.initial_offset = TaskVector::Zero(machine().nv());
  rng::CounterRng r0 = trial_rng(seed, k, kStreamInitialPosition);
  for (int i = 0; i < 3; ++i) d.initial_offset(i) = p.initial_position_m.sample(r0);
  if (const int rot = machine().task_space().rotations_from(); rot >= 0) {
    rng::CounterRng r1 = trial_rng(seed, k, kStreamInitialOrientation);
    for (int i = rot; i < rot + 3; ++i) d.initial_offset(i) = p.initial_orientation_rad.sample(r1);
  }
  d.noise_key = trial_rng(seed, k, kStreamNoise).next();
  d.effects = draw_effects(cfg_.sim.effects, p.effects, seed, k);
  for (const auto& cell : trial_effect_cells(p.effects, d.effects))
    d.effect_values.push_back(cell.second);
  const double true_total = machine().moving_mass(d.parameters, d.payload_kg);
  d.moving_mass_error_percent =
      100.0 * (true_total / model_->moving_mass(model_->parameters(), 0.0) - 1.0);
  return d;
}

MachinePtr Study::true_machine(const TrialDraw& d) const {
  return machine().with_parameters(
      machine().with_payload(d.parameters, d.payload_kg, d.payload_gyration_m));
}

SimulationOptions Study::options(const TrialDraw& d) const {
  SimulationOptions o = scenario_.options_with(d.effects.sensing);
  o.initial_position_offset = d.initial_offset;
  if (cfg_.vary.noise_sigma_m > 0.0)
    o.sensor.noise = JointNoise{cfg_.vary.noise_sigma_m, cfg_.vary.noise_hold_s, d.noise_key};
  return o;
}

TrialOutcome Study::run(int w, std::size_t c, const TrialDraw& d, TrackingOutcome* keep,
                        const SimulationOptions* opt) {
  TrialOutcome o;
  o.sampled = cfg_.sim.sim.mode == ControlMode::Sampled;
  Scenario::Plants plants;
  try {
    plants = scenario_.plants_for(true_machine(d), d.effects.plant);
  } catch (const ParameterError& e) {
    o.reason = "invalid_parameters";
    o.failed_in = "machine";
    o.message = e.what();
    return o;
  }
  Worker& wk = *workers_.at(static_cast<std::size_t>(w));
  TrackingOutcome& t = wk.outcome;
  scenario_.track(wk.sim, plants, *controllers_.at(c), opt != nullptr ? *opt : options(d), t);
  o.ok = t.ok();
  o.run = t.run.stats;
  if (t.forced) o.forced = t.forced->stats;
  if (!o.ok) {
    o.reason = t.reason();
    o.failed_in = t.failed_in();
    o.message =
        t.failed_in() == "forced_response" ? t.forced->failure_message : t.failure_message();
    o.failure_t = t.failure_t();
  }
  o.metrics = t.metrics;
  o.peak_force_N = peak_force(t.run);
  o.saturated_s = t.saturated_s;
  o.stability = t.stability;
  o.margin = t.margin;
  if (keep) *keep = t;
  return o;
}

ConvergenceResult Study::check_convergence(int w, std::size_t c, const TrialDraw& d,
                                           const ConvergenceLimits& limits) {
  // The trial's loop as run() runs it (a machine that is not physical leaves both outcomes
  // failed), then again with the tighter tolerance.
  const SimulationOptions o = options(d), tight_options = tightened(o, limits);
  TrackingOutcome base, tight;
  base.run.ok = tight.run.ok = false;
  run(w, c, d, &base);
  run(w, c, d, &tight, &tight_options);
  return compare_convergence(base, tight, o.output_rate_hz, limits);
}

std::string Study::csv_rows(int w, std::uint64_t seed, std::int64_t k) {
  const TrialDraw d = draw(seed, k);
  std::string out;
  for (std::size_t c = 0; c < cfg_.controllers.size(); ++c) {
    out += trial_csv_row(d, cfg_.controllers[c].key, run(w, c, d));
    out += '\n';
  }
  return out;
}

}  // namespace pkmlab

#include "experiments/config/study.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "experiments/config/limits.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab {

namespace {

// A relative error in percent: "uniform" center_percent +- half_width_percent, "normal"
// mean_percent, sigma_percent; returned as a fraction. A uniform range must keep the quantity
// positive; a normal one may not (such a draw makes the trial fail as invalid_parameters).
Distribution read_relative(const TomlTable& sec) {
  if (!sec.present()) return Distribution::fixed(0.0);
  const std::string kind = sec.choice("distribution", {"fixed", "uniform", "normal"});
  if (kind == "fixed") return Distribution::fixed(0.0);
  if (kind == "uniform") {
    const double c = sec.number_in("center_percent", -99.0, 1e4, 0.0);
    const double h = sec.non_negative("half_width_percent");
    if (!(c - h > -100.0))
      throw sec.error("half_width_percent",
                      fmt::format("the lower end {} % leaves a non-positive value", c - h));
    return Distribution::uniform((c - h) / 100.0, (c + h) / 100.0);
  }
  const double mean = sec.number_in("mean_percent", -99.0, 1e4, 0.0);
  const double sigma = sec.non_negative("sigma_percent");
  return Distribution::normal(mean / 100.0, sigma / 100.0);
}

// An absolute quantity with the keys low<suffix>/high<suffix> or mean<suffix>/sigma<suffix>.
std::optional<Distribution> read_absolute(const TomlTable& sec, const std::string& suffix,
                                          double lo_limit, double hi_limit) {
  if (!sec.present()) return std::nullopt;
  const std::string kind = sec.choice("distribution", {"fixed", "uniform", "normal"});
  if (kind == "fixed") return std::nullopt;
  if (kind == "uniform") {
    const double lo = sec.number_in("low" + suffix, lo_limit, hi_limit);
    const double hi = sec.number_in("high" + suffix, lo_limit, hi_limit);
    if (hi < lo) throw sec.error("high" + suffix, fmt::format("must be >= low{} ({})", suffix, lo));
    return Distribution::uniform(lo, hi);
  }
  const double mean = sec.number_in("mean" + suffix, lo_limit, hi_limit);
  const double sigma = sec.non_negative("sigma" + suffix);
  return Distribution::normal(mean, sigma);
}

// Zero-mean error of each axis: "uniform" half_width<unit> or "normal" sigma<unit>, times
// `scale` (to SI).
Distribution read_axis_error(const TomlTable& sec, const std::string& unit, double scale) {
  if (!sec.present()) return Distribution::fixed(0.0);
  const std::string kind = sec.choice("distribution", {"fixed", "uniform", "normal"});
  if (kind == "fixed") return Distribution::fixed(0.0);
  if (kind == "uniform") {
    const double h = sec.non_negative("half_width" + unit) * scale;
    return Distribution::uniform(-h, h);
  }
  return Distribution::normal(0.0, sec.non_negative("sigma" + unit) * scale);
}

bool plain_key(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

RobustDesignConfig read_robust_design(const TomlTable& sec, const TomlTable& ctrls,
                                      const StudyConfig& study) {
  RobustDesignConfig rd;
  rd.controller = sec.string("controller");
  const bool known = std::any_of(study.controllers.begin(), study.controllers.end(),
                                 [&](const StudyController& c) { return c.key == rd.controller; });
  if (!known) throw sec.error("controller", "must be one of study.controllers");
  rd.parameters = sec.string_set("parameters");
  const std::set<std::string> unique(rd.parameters.begin(), rd.parameters.end());
  if (unique.size() != rd.parameters.size()) throw sec.error("parameters", "repeats a parameter");
  for (const std::string& p : rd.parameters)
    if (p == "type" || p == "label" || p == "bounds" || !plain_key(p))
      throw sec.error("parameters", fmt::format("'{}' is not a numeric gain of the controller", p));
  const std::size_t n = rd.parameters.size();
  rd.lower = sec.number_list("lower");
  rd.upper = sec.number_list("upper");
  if (rd.lower.size() != n)
    throw sec.error("lower", fmt::format("needs {} values, one per parameter", n));
  if (rd.upper.size() != n)
    throw sec.error("upper", fmt::format("needs {} values, one per parameter", n));
  rd.log_scale = sec.choice("scale", {"log", "linear"}, "log") == "log";
  for (std::size_t i = 0; i < n; ++i) {
    if (!(rd.upper[i] > rd.lower[i]))
      throw sec.error("upper",
                      fmt::format("upper[{}] must exceed lower[{}] = {}", i, i, rd.lower[i]));
    if (rd.log_scale && !(rd.lower[i] > 0.0))
      throw sec.error("lower", "must be positive with scale = \"log\"");
  }
  if (sec.contains("start")) {
    rd.start = sec.number_list("start");
    if (rd.start.size() != n)
      throw sec.error("start", fmt::format("needs {} values, one per parameter", n));
    for (std::size_t i = 0; i < n; ++i)
      if (!(rd.start[i] >= rd.lower[i] && rd.start[i] <= rd.upper[i]))
        throw sec.error("start", fmt::format("start[{}] lies outside [lower, upper]", i));
  }
  if (rd.start.empty()) {
    // The controller section's own values, when it writes them all within the box.
    const TomlTable cs = ctrls.sub(rd.controller);
    for (std::size_t i = 0; i < n; ++i) {
      const toml::node* v = cs.contains(rd.parameters[i]) ? cs.node(rd.parameters[i]) : nullptr;
      const std::optional<double> x = v ? v->value<double>() : std::nullopt;
      if (!x || !(*x >= rd.lower[i] && *x <= rd.upper[i])) {
        rd.start.clear();
        break;
      }
      rd.start.push_back(*x);
    }
  }
  rd.trials = sec.integer_in("trials", 1, 1000000, 48);
  rd.max_evaluations = static_cast<int>(sec.integer_in("max_evaluations", 1, 100000, 40));
  if (sec.contains("max_peak_force_N")) rd.max_peak_force_N = sec.positive("max_peak_force_N");
  rd.algorithm = sec.string("algorithm", rd.max_peak_force_N ? "LN_COBYLA" : "LN_SBPLX");
  const std::string why = algorithm_problem(rd.algorithm, rd.max_peak_force_N.has_value());
  if (!why.empty()) throw sec.error("algorithm", why);
  rd.initial_step = sec.number_in("initial_step", 1e-6, 1.0, 0.25);
  rd.xtol_abs = sec.number_in("xtol_abs", 0.0, 1.0, 1e-3);
  rd.validate = sec.boolean("validate", true);
  return rd;
}

}  // namespace

StudyConfig read_study_config(const TomlTable& root) {
  StudyConfig cfg;
  cfg.sim = read_simulation_config(root);
  if (cfg.sim.plant != "rigid" && cfg.sim.plant != "simplified")
    throw root.sub("simulation")
        .error("plant", "a Monte-Carlo study draws the rigid-body or the simplified plant");
  const TomlTable st = root.sub("study");
  if (!st.present()) throw ConfigError::missing(root.file(), "study");
  cfg.name = st.string("name");
  if (!plain_key(cfg.name) || !is_file_name(cfg.name))
    throw st.error("name",
                   "must be a plain name (letters, digits, '_' and '-'): it names a folder");
  cfg.trials = st.integer("trials");
  if (cfg.trials < 1) throw st.error("trials", "must be at least 1");
  if (cfg.trials > limits::kMaxTrials)
    throw st.error("trials", fmt::format("must be at most {}", limits::kMaxTrials));
  const std::int64_t seed = st.integer("seed");
  if (seed < 0) throw st.error("seed", "must be non-negative");
  cfg.seed = static_cast<std::uint64_t>(seed);
  cfg.controller_mass_factor = st.number_in("controller_mass_factor", 0.01, 100.0, 1.0);
  // The machine's own trajectory (Eq. 21 for the 3-PRC, D1 for the Delta).
  const std::string path = cfg.sim.machine.machine->default_trajectory()->name();
  st.choice("trajectory", {std::string_view(path)}, path);
  const std::vector<std::string> keys = st.string_set("controllers");
  const TomlTable ctrls = root.sub("controllers");
  std::set<std::string> seen;
  for (const std::string& k : keys) {
    if (!plain_key(k)) throw st.error("controllers", fmt::format("'{}' is not a plain name", k));
    if (!seen.insert(k).second) throw st.error("controllers", fmt::format("'{}' repeats", k));
    if (!ctrls.contains(k))
      throw st.error("controllers", fmt::format("no section [controllers.{}] in the file", k));
    cfg.controllers.push_back({k, ctrls.sub(k).string("label", k)});
  }

  const TomlTable v = root.sub("vary");
  Perturbations& p = cfg.vary;
  const ParameterSpecs& specs = cfg.sim.machine.machine->parameters().specs();
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const ParameterSpec& spec = specs[i];
    if (spec.draw == DrawMode::None) continue;
    ParameterDraw d{i, std::nullopt};
    const TomlTable sec = v.sub(spec.vary_key);
    if (spec.draw == DrawMode::Relative) {
      d.dist = read_relative(sec);
    } else {
      const bool fraction = spec.kind == ParameterKind::Fraction;
      d.dist = read_absolute(sec, "", fraction ? 0.0 : -1e12, fraction ? 1.0 : 1e12);
    }
    if (cfg.sim.plant == "simplified" && spec.name.rfind("prototype.", 0) == 0 && d.dist &&
        !d.dist->zero_width())
      throw v.error(spec.vary_key,
                    "the prototype's parameters vary only on the rigid-body plant "
                    "(simulation.plant = \"rigid\")");
    p.parameters.push_back(d);
  }
  const bool orientation = cfg.sim.machine.machine->task_space().has_orientation();
  const TomlTable payload = v.sub("payload");
  p.payload_kg = read_absolute(payload, "_kg", -1e3, 1e3).value_or(Distribution::fixed(0));
  if (payload.contains("radius_of_gyration_mm")) {
    if (cfg.sim.machine.machine->platform_inertia_parameters().empty())
      throw payload.error("radius_of_gyration_mm",
                          "the machine's platform does not turn: a payload's inertia has no "
                          "effect on it");
    p.payload_gyration_m = payload.number_in("radius_of_gyration_mm", 0.0, 1e4) * 1e-3;
  }
  p.initial_position_m = read_axis_error(v.sub("initial_position"), "_mm", 1e-3);
  if (v.sub("initial_orientation").present() && !orientation)
    throw v.error("initial_orientation", "the machine's task space has no orientation");
  p.initial_orientation_rad = read_axis_error(v.sub("initial_orientation"), "_deg", kPi / 180.0);
  const TomlTable noise = v.sub("measurement_noise");
  if (noise.present()) {
    p.noise_sigma_m = noise.non_negative("sigma_um") * 1e-6;
    p.noise_hold_s = noise.number_in("hold_ms", 1e-3, 1e3, 1.0) * 1e-3;
    if (p.noise_sigma_m > 0.0 && cfg.sim.sim.sensor.exact_state)
      throw noise.error("sigma_um", "measurement noise needs simulation.sensor = \"joints\"");
  }

  // The effects' values (config/effects.hpp), each only when its effect is on.
  const EffectsConfig& ec = cfg.sim.effects;
  // `needs`: what must be on, as the configuration names it.
  const auto effect_draw = [&](const char* key, bool on, const char* needs) {
    const TomlTable sec = v.sub(key);
    if (sec.present() && !on)
      throw v.error(key, fmt::format("draws an effect that is off: needs {}", needs));
    return read_relative(sec);
  };
  EffectDraws& ed = p.effects;
  ed.friction = effect_draw("friction", ec.plant.actuated.enabled(), "[effects.friction]");
  ed.passive_friction = effect_draw(
      "passive_friction", ec.plant.passive_rotation.enabled() || ec.plant.passive_slide.enabled(),
      "[effects.passive_friction]");
  ed.actuator_bandwidth = effect_draw("actuator_bandwidth", ec.plant.actuator.bandwidth_hz > 0.0,
                                      "effects.actuator.bandwidth_hz");
  ed.mode_frequency =
      effect_draw("mode_frequency", ec.plant.mode.enabled(), "[effects.structural_mode]");
  ed.mode_damping =
      effect_draw("mode_damping", ec.plant.mode.enabled(), "[effects.structural_mode]");
  ed.encoder_resolution =
      effect_draw("encoder_resolution", ec.sensing.resolution > 0.0,
                  "effects.sensing.counts_per_m or effects.sensing.counts_per_rad");
  if (const TomlTable dl = v.sub("delay_periods"); dl.present()) {
    if (!ec.sensing.on) throw v.error("delay_periods", "needs [effects.sensing]");
    if (dl.choice("distribution", {"fixed", "uniform"}) == "uniform") {
      ed.delay_low = static_cast<int>(dl.integer_in("low", 0, effects::kMaxDelayPeriods));
      ed.delay_high =
          static_cast<int>(dl.integer_in("high", ed.delay_low, effects::kMaxDelayPeriods));
    }
  }

  const TomlTable rd = root.sub("robust_design");
  if (rd.present()) cfg.robust_design = read_robust_design(rd, ctrls, cfg);
  return cfg;
}

}  // namespace pkmlab

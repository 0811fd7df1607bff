#include "experiments/sim_config.hpp"

#include <cmath>
#include <functional>
#include <utility>

#include "core/controllers/idc.hpp"
#include "core/controllers/pbrc.hpp"
#include "core/controllers/pd_gravity.hpp"
#include "core/controllers/ridc.hpp"
#include "solvers/simbody/simbody_plant.hpp"

namespace pkmlab {

SimulationConfig read_simulation_config(const TomlTable& root) {
  SimulationConfig cfg;
  cfg.machine = read_machine_config(root);
  const TomlTable s = root.sub("simulation");
  SimulationOptions& o = cfg.sim;
  o.t_end = s.positive("t_end", 2.0);
  o.output_rate_hz = s.positive("output_rate_hz", 1000.0);
  o.mode = s.choice("control", {"continuous", "sampled"}, "continuous") == "continuous"
               ? ControlMode::Continuous
               : ControlMode::Sampled;
  o.control_rate_hz = s.positive("control_rate_hz", 1000.0);
  o.integrator.method =
      s.choice("method", {"adams", "bdf"}, "adams") == "adams" ? OdeMethod::Adams : OdeMethod::Bdf;
  o.integrator.rtol = s.number_in("rtol", 1e-14, 1e-2, 1e-8);
  o.integrator.atol = s.number_in("atol", 1e-16, 1e-2, 1e-10);
  o.integrator.max_steps = static_cast<long>(s.integer_in("max_steps", 1, 100000000, 100000));
  o.integrator.max_step = s.non_negative("max_step", 0.0);
  o.max_steps_per_second = s.positive("max_steps_per_second", 20000.0);
  o.sensor.exact_state = s.choice("sensor", {"joints", "exact"}, "joints") == "exact";
  o.sensor.fk.tol = s.number_in("fk_tol", 1e-16, 1e-6, 1e-14);
  o.sensor.fk.max_iter = static_cast<int>(s.integer_in("fk_max_iter", 1, 1000, 50));
  cfg.plant = s.choice("plant", {"rigid", "simplified", "simbody"}, "rigid");
  const TomlTable m = root.sub("metrics");
  cfg.forced_lead_s = m.positive("forced_response_lead_s", 10.0);
  cfg.settle_fraction = m.number_in("settle_fraction", 1e-6, 0.5, 0.02);
  return cfg;
}

void set_plant(SimulationConfig& cfg, const std::string& plant, const std::string& what) {
  if (plant != "rigid" && plant != "simplified" && plant != "simbody")
    throw Error(what + " " + plant + ": must be \"rigid\", \"simplified\" or \"simbody\"");
  cfg.plant = plant;
}

std::unique_ptr<Plant> make_plant(const SimulationConfig& cfg, const Geometry& geom) {
  if (cfg.plant == "simplified") {
    SimplifiedModel truth = cfg.machine.model;
    truth.masses = cfg.machine.machine.masses;
    return std::make_unique<SimplifiedPlant>(geom, truth);
  }
  // The Simbody multibody model of the same prototype (issue 6; solvers/simbody/).
  if (cfg.plant == "simbody") return std::make_unique<SimbodyPlant>(geom, cfg.machine.prototype);
  return std::make_unique<RigidBodyPlant>(geom, cfg.machine.prototype);
}

ControllerModel controller_model(const SimulationConfig& cfg, const Geometry& geom,
                                 double uncertainty_factor) {
  ControllerModel cm;
  cm.geom = &geom;
  cm.model = cfg.machine.model;
  cm.model.masses = cfg.machine.machine.masses.scaled(uncertainty_factor);
  return cm;
}

namespace {

// Calls `fn`, reporting a ParameterError as a ConfigError at the section's key it names
// ("ridc.eps" -> key "eps" of the section).
template <class F>
auto with_field_errors(const TomlTable& sec, F&& fn) {
  try {
    return fn();
  } catch (const ParameterError& e) {
    std::string key = e.field();
    const auto dot = key.rfind('.');
    if (dot != std::string::npos) key = key.substr(dot + 1);
    if (sec.contains(key)) throw sec.error(key, e.what());
    throw sec.error_at_path(sec.field(key), ParameterError::format_value(e.value()), e.what());
  }
}

IdcGains read_idc_gains(const TomlTable& sec) {
  IdcGains g;
  g.omega_n = 2 * kPi * sec.positive("omega_n_hz", 3.0);
  g.zeta = sec.positive("zeta", 1.0);
  return g;
}

std::unique_ptr<Controller> make_idc(const TomlTable& sec, const ControllerContext& ctx) {
  const IdcGains g = read_idc_gains(sec);
  return with_field_errors(
      sec, [&] { return std::make_unique<InverseDynamicsController>(ctx.model, g); });
}

std::unique_ptr<Controller> make_ridc(const TomlTable& sec, const ControllerContext& ctx) {
  RidcParams p;
  p.pd = read_idc_gains(sec);
  const std::string bounds = sec.choice("bounds", {"paper1", "paper2", "computed"}, "paper1");
  if (bounds == "computed") {
    const int samples = static_cast<int>(sec.integer_in("bound_samples", 2, 1000000, 2001));
    p.bounds = with_field_errors(sec, [&] {
      return compute_ridc_bounds(*ctx.geom, ctx.true_prototype, ctx.model, *ctx.trajectory, 0.0,
                                 ctx.t_end, samples);
    });
  } else {
    p.bounds = RidcBounds::paper(bounds == "paper1" ? 1 : 2);
  }
  // Any bound may be overridden by hand.
  p.bounds.X_M = sec.non_negative("X_M", p.bounds.X_M);
  p.bounds.alpha = sec.non_negative("alpha", p.bounds.alpha);
  p.bounds.M_M = sec.non_negative("M_M", p.bounds.M_M);
  p.bounds.Phi = sec.non_negative("Phi", p.bounds.Phi);
  p.eps = sec.positive("eps", 0.2);
  p.P_scale = sec.positive("P_scale", 10.0);
  return with_field_errors(
      sec, [&] { return std::make_unique<RobustInverseDynamicsController>(ctx.model, p); });
}

std::unique_ptr<Controller> make_pbrc(const TomlTable& sec, const ControllerContext& ctx) {
  PbrcParams p;
  p.K = sec.positive("K", 150.0);
  p.Lambda = sec.positive("Lambda", 200.0);
  p.d = sec.non_negative("d", 1.17);
  p.eps = sec.positive("eps", 0.5);
  return with_field_errors(
      sec, [&] { return std::make_unique<PassivityBasedRobustController>(ctx.model, p); });
}

std::unique_ptr<Controller> make_pd(const TomlTable& sec, const ControllerContext& ctx) {
  const IdcGains g = read_idc_gains(sec);
  return with_field_errors(sec, [&]() -> std::unique_ptr<Controller> {
    if (sec.contains("kp") || sec.contains("kd")) {
      PdGravityGains pg = PdGravityGains::from_idc(ctx.model, g);
      pg.kp = sec.non_negative("kp", pg.kp);
      pg.kd = sec.non_negative("kd", pg.kd);
      return std::make_unique<PdGravityController>(ctx.model, pg);
    }
    return std::make_unique<PdGravityController>(ctx.model, g);
  });
}

using Factory = std::unique_ptr<Controller> (*)(const TomlTable&, const ControllerContext&);

// The controllers pkmlab knows. A new controller: one file in core/controllers/ and one line here.
const std::vector<std::pair<std::string, Factory>>& registry() {
  static const std::vector<std::pair<std::string, Factory>> r = {
      {"idc", &make_idc},
      {"ridc", &make_ridc},
      {"pbrc", &make_pbrc},
      {"pd_gravity", &make_pd},
  };
  return r;
}

}  // namespace

std::vector<std::string> controller_types() {
  std::vector<std::string> out;
  for (const auto& [name, f] : registry()) out.push_back(name);
  return out;
}

std::unique_ptr<Controller> make_controller(const TomlTable& section,
                                            const ControllerContext& ctx) {
  const std::string type = section.string("type");
  for (const auto& [name, factory] : registry())
    if (name == type) return factory(section, ctx);
  std::string list;
  for (const auto& n : controller_types()) list += (list.empty() ? "" : ", ") + ("\"" + n + "\"");
  throw section.error("type", "unknown controller; known: " + list);
}

}  // namespace pkmlab

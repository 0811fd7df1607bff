#include "experiments/montecarlo_study.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <sstream>

#include "core/errors.hpp"
#include "experiments/io.hpp"
#include "experiments/tracking_io.hpp"

namespace pkmlab {

namespace {

toml::table parse_toml(std::string_view text, const std::string& file) {
#if TOML_EXCEPTIONS
  return toml::parse(text, file);
#else
  toml::parse_result res = toml::parse(text, file);
  if (!res) throw Error(file + ": " + std::string(res.error().description()));
  return std::move(res).table();
#endif
}

}  // namespace

struct Study::Worker {
  ClosedLoopSimulator sim;
  std::vector<std::unique_ptr<Controller>> controllers;
  SimulationResult run_buf, forced_buf;
};

Study::Study(const TomlTable& root, StudyConfig config, int workers)
    : cfg_(std::move(config)),
      root_(root),
      geom_(Geometry::make(cfg_.sim.machine.machine)),
      traj_(std::make_unique<HelixTrajectory>(geom_.h0())) {
  if (workers < 1) throw Error("Study: need at least one worker");
  model_ = controller_model(cfg_.sim, geom_, cfg_.controller_mass_factor);
  for (int w = 0; w < workers; ++w) {
    auto wk = std::make_unique<Worker>();
    for (std::size_t c = 0; c < cfg_.controllers.size(); ++c)
      wk->controllers.push_back(build(c, {}, {}));
    workers_.push_back(std::move(wk));
  }
  if (cfg_.robust_design) {
    // Every gain of the search box must make a controller: check the corners now.
    const RobustDesignConfig& rd = *cfg_.robust_design;
    for (std::size_t c = 0; c < cfg_.controllers.size(); ++c)
      if (cfg_.controllers[c].key == rd.controller) {
        build(c, rd.parameters, rd.lower);
        build(c, rd.parameters, rd.upper);
      }
  }
}

Study::~Study() = default;

std::unique_ptr<Controller> Study::build(std::size_t c, const std::vector<std::string>& names,
                                         const std::vector<double>& values) const {
  const ControllerContext ctx{&geom_, model_, cfg_.sim.machine.prototype, traj_.get(),
                              cfg_.sim.sim.t_end};
  const std::string& key = cfg_.controllers.at(c).key;
  if (names.empty()) return make_controller(root_.sub("controllers").sub(key), ctx);
  // The section with the overridden values, as a TOML document of its own: the same factory
  // and validation as for the study file.
  const toml::table doc = parse_toml(root_.source_text(), root_.file());
  const toml::table* sec = doc.at_path("controllers." + key).as_table();
  if (!sec) throw Error("robust design: no section [controllers." + key + "]");
  std::ostringstream text;
  text << "[c]\n";
  for (const auto& [k, v] : *sec) {
    const std::string name(k.str());
    if (name == "label" || std::find(names.begin(), names.end(), name) != names.end()) continue;
    text << name << " = " << TomlTable::describe(v) << "\n";
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    text << names[i] << " = " << format_double(values[i]) << "\n";
  const TomlTable t = TomlTable::parse(text.str(), "robust_design (controllers." + key + ")");
  auto ctrl = make_controller(t.sub("c"), ctx);
  try {
    t.finish();
  } catch (const ConfigError& e) {
    throw ConfigError(root_.file(), 0, 0, "robust_design.parameters", "",
                      "'" + e.field().substr(2) + "' is not a parameter of controllers." + key);
  }
  return ctrl;
}

void Study::override_controller(std::size_t c, const std::vector<std::string>& names,
                                const std::vector<double>& values) {
  for (auto& w : workers_) w->controllers.at(c) = build(c, names, values);
}

void Study::reset_controllers() {
  for (auto& w : workers_)
    for (std::size_t c = 0; c < cfg_.controllers.size(); ++c) w->controllers[c] = build(c, {}, {});
}

TrialDraw Study::draw(std::uint64_t seed, std::int64_t k) const {
  const Perturbations& p = cfg_.vary;
  const Masses& nom = cfg_.sim.machine.machine.masses;
  const RigidBodyModel& proto = cfg_.sim.machine.prototype;
  const auto value = [&](const Distribution& dist, std::uint64_t purpose) {
    rng::CounterRng r = trial_rng(seed, k, purpose);
    return dist.sample(r);
  };
  TrialDraw d;
  d.trial = k;
  d.masses.m_p = nom.m_p * (1.0 + value(p.m_p, kStreamMp));
  d.masses.m_s = nom.m_s * (1.0 + value(p.m_s, kStreamMs));
  d.masses.m_l = nom.m_l * (1.0 + value(p.m_l, kStreamMl));
  d.payload_kg = value(p.payload_kg, kStreamPayload);
  d.leg_com_fraction =
      p.leg_com_fraction ? value(*p.leg_com_fraction, kStreamLegCom) : proto.leg_com_fraction;
  // A heavier leg of the same shape has a proportionally larger inertia.
  d.leg_inertia = proto.leg_inertia * (d.masses.m_l / nom.m_l) *
                  (1.0 + value(p.leg_inertia, kStreamLegInertia));
  rng::CounterRng r0 = trial_rng(seed, k, kStreamInitialPosition);
  for (int i = 0; i < 3; ++i) d.initial_offset_m(i) = p.initial_position_m.sample(r0);
  d.noise_key = trial_rng(seed, k, kStreamNoise).next();
  const Masses& mc = model_.model.masses;
  const double true_total = d.masses.m_p + d.payload_kg + 3.0 * d.masses.m_s + 3.0 * d.masses.m_l;
  d.moving_mass_error_percent = 100.0 * (true_total / (mc.m_p + 3.0 * mc.m_s + 3.0 * mc.m_l) - 1.0);
  return d;
}

std::unique_ptr<Plant> Study::true_plant(const TrialDraw& d) const {
  Masses m = d.masses;
  m.m_p += d.payload_kg;
  if (cfg_.sim.plant == "simplified") {
    SimplifiedModel truth = cfg_.sim.machine.model;
    truth.masses = m;
    return std::make_unique<SimplifiedPlant>(geom_, truth);
  }
  RigidBodyModel truth = cfg_.sim.machine.prototype;
  truth.masses = m;
  truth.leg_com_fraction = d.leg_com_fraction;
  truth.leg_inertia = d.leg_inertia;
  return std::make_unique<RigidBodyPlant>(geom_, truth);
}

SimulationOptions Study::options(const TrialDraw& d) const {
  SimulationOptions o = cfg_.sim.sim;
  o.initial_position_offset = d.initial_offset_m;
  if (cfg_.vary.noise_sigma_m > 0.0)
    o.sensor.noise = JointNoise{cfg_.vary.noise_sigma_m, cfg_.vary.noise_hold_s, d.noise_key};
  return o;
}

TrialOutcome Study::run(int w, std::size_t c, const TrialDraw& d, TrackingOutcome* keep) {
  TrialOutcome o;
  std::unique_ptr<Plant> plant;
  try {
    plant = true_plant(d);
  } catch (const ParameterError& e) {
    o.reason = "invalid_parameters";
    o.failed_in = "machine";
    o.message = e.what();
    return o;
  }
  Worker& wk = *workers_.at(static_cast<std::size_t>(w));
  Controller& ctrl = *wk.controllers.at(c);
  const SimulationOptions opt = options(d);
  // As run_tracking (solvers/tracking.hpp): the run, then the forced response (the same loop
  // started forced_lead_s earlier on the desired state), then the metrics; the forced response's
  // forces are not recorded (only its errors enter the metrics).
  SimulationResult& run = wk.run_buf;
  SimulationResult& forced = wk.forced_buf;
  wk.sim.run(*plant, ctrl, *traj_, opt, run);
  o.run = run.stats;
  bool forced_ran = false;
  if (!run.ok) {
    o.reason = run.failure_kind;
    o.failed_in = "run";
    o.message = run.failure_message;
    o.failure_t = run.failure_t;
  } else {
    SimulationOptions pre = opt;
    pre.t_start = opt.t_start - cfg_.sim.forced_lead_s;
    pre.initial_position_offset.setZero();
    pre.initial_velocity_offset.setZero();
    pre.record_forces = false;
    wk.sim.run(*plant, ctrl, *traj_, pre, forced);
    forced_ran = true;
    o.forced = forced.stats;
    if (!forced.ok) {
      o.reason = forced.failure_kind;
      o.failed_in = "forced_response";
      o.message = forced.failure_message;
      o.failure_t = forced.failure_t;
    } else {
      try {
        o.metrics = table2_metrics(error_series(run), error_series(forced),
                                   MetricsOptions{cfg_.sim.settle_fraction});
        o.ok = true;
      } catch (const Error& e) {
        o.reason = "metrics";
        o.failed_in = "metrics";
        o.message = e.what();
      }
    }
  }
  o.peak_force_N = peak_force(run);
  if (keep) {
    keep->run = run;
    keep->forced.reset();
    if (forced_ran) keep->forced = forced;
    keep->metrics = o.metrics;
  }
  return o;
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

const std::vector<std::string>& trial_csv_columns() {
  static const std::vector<std::string> cols = {"trial",
                                                "controller",
                                                "status",
                                                "reason",
                                                "failed_in",
                                                "failure_t_s",
                                                "m_p_kg",
                                                "m_s_kg",
                                                "m_l_kg",
                                                "payload_kg",
                                                "moving_mass_error_percent",
                                                "leg_com_fraction",
                                                "leg_inertia_kg_m2",
                                                "x0_error_x_mm",
                                                "x0_error_y_mm",
                                                "x0_error_z_mm",
                                                "settled",
                                                "t_s_s",
                                                "e_max_mm",
                                                "e_tol_mm",
                                                "edot_max_mm_s",
                                                "edot_tol_mm_s",
                                                "peak_force_N",
                                                "steps",
                                                "rhs_evals",
                                                "error_test_fails",
                                                "nonlin_conv_fails",
                                                "fk_calls",
                                                "fk_iterations",
                                                "forced_steps",
                                                "forced_rhs_evals"};
  return cols;
}

std::string trial_csv_header() {
  std::string h;
  for (const std::string& c : trial_csv_columns()) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

std::string trial_csv_row(const TrialDraw& d, const std::string& key, const TrialOutcome& o) {
  const auto num = [](double v) { return format_double(v); };
  std::string s = std::to_string(d.trial) + "," + key + "," + (o.ok ? "ok" : "failed") + "," +
                  o.reason + "," + o.failed_in + "," + (o.ok ? "" : num(o.failure_t)) + ",";
  s += num(d.masses.m_p) + "," + num(d.masses.m_s) + "," + num(d.masses.m_l) + "," +
       num(d.payload_kg) + "," + num(d.moving_mass_error_percent) + "," + num(d.leg_com_fraction) +
       "," + num(d.leg_inertia) + ",";
  for (int i = 0; i < 3; ++i) s += num(1e3 * d.initial_offset_m(i)) + ",";
  if (o.metrics) {
    const Table2Metrics& m = *o.metrics;
    s += std::string(m.t_s ? "1" : "0") + "," + (m.t_s ? num(*m.t_s) : "") + "," +
         num(1e3 * m.e_max) + "," + num(1e3 * m.e_tol) + "," + num(1e3 * m.edot_max) + "," +
         num(1e3 * m.edot_tol) + ",";
  } else {
    s += ",,,,,,";
  }
  s += (o.ok ? num(o.peak_force_N) : "") + ",";
  s += fmt::format("{},{},{},{},{},{},{},{}", o.run.steps, o.run.rhs_evals, o.run.error_test_fails,
                   o.run.nonlin_conv_fails, o.run.fk_calls, o.run.fk_iterations, o.forced.steps,
                   o.forced.rhs_evals);
  return s;
}

}  // namespace pkmlab

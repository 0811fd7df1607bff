#include "tests/config_property/config_readers.hpp"

#include <map>
#include <memory>
#include <vector>

#include "experiments/config/controllers.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/config/optimisation.hpp"
#include "experiments/config/simulation.hpp"
#include "experiments/config/study.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/config/trajectories.hpp"
#include "experiments/scenario.hpp"
#include "experiments/studies/montecarlo/study.hpp"
#include "experiments/studies/table2.hpp"
#include "experiments/studies/validation_study.hpp"
#include "experiments/studies/workspace_w.hpp"
#include "solvers/optimise.hpp"

namespace pkmlab::config_property {

const std::set<std::string> kCommonSections = {
    "machine", "masses",  "prototype",  "model",      "arm",         "drive",      "simulation",
    "metrics", "effects", "trajectory", "controller", "controllers", "uncertainty"};

Reader reader_of(const std::string& stem) {
  static const std::map<std::string, Reader> m = {
      {"paper", Reader::Machine},
      {"delta", Reader::Machine},
      {"simulate_pbrc", Reader::Simulate},
      {"table2", Reader::Table2},
      {"delta_table2", Reader::Table2},
      {"realistic", Reader::Table2},  // also pkmlab effects' (the same reading)
      {"delta_realistic", Reader::Table2},
      {"mode_6hz", Reader::Table2},
      {"montecarlo_default", Reader::MonteCarlo},
      {"delta_montecarlo", Reader::MonteCarlo},
      {"montecarlo_realistic", Reader::MonteCarlo},
      {"delta_montecarlo_realistic", Reader::MonteCarlo},
      {"model_validation", Reader::Validation},
      {"delta_validation", Reader::Validation},
      {"adaptive", Reader::Adaptive},
      {"delta_adaptive", Reader::Adaptive},
      {"optimise_w_control", Reader::WControl},
      {"workspace_w", Reader::WorkspaceW},
      {"delta_workspace_w", Reader::WorkspaceW},
      {"hexapod", Reader::Machine},
      {"hexapod_table2", Reader::Table2},
      {"hexapod_validation", Reader::Validation},
      {"hexapod_validation_no_leg_inertia", Reader::Validation},
      {"hexapod_validation_coms_at_joints", Reader::Validation},
      {"hexapod_validation_lumped_legs", Reader::Validation},
      {"hexapod_adaptive", Reader::Adaptive},
      {"hexapod_identify", Reader::Common},
      {"hexapod_w_control", Reader::WControl},
  };
  const auto it = m.find(stem);
  return it == m.end() ? Reader::Common : it->second;
}

namespace {

void read_controller_sections(const TomlTable& root, const Scenario& sc, double factor) {
  const TomlTable one = root.sub("controller");
  if (one.present()) {
    (void)one.string("label", "");
    (void)sc.controller(one, factor);
  }
  const TomlTable all = root.sub("controllers");
  if (!all.present()) return;
  const toml::table* t = root.node("controllers")->as_table();
  for (const auto& [k, v] : *t) {
    const TomlTable sec = all.sub(k.str());
    (void)sec.string("label", "");
    (void)sc.controller(sec, factor);
  }
}

}  // namespace

void validate(Reader reader, const std::string& text, const std::string& name) {
  if (reader == Reader::Machine) {
    (void)parse_machine_config(text, name);
    return;
  }
  const TomlTable root = TomlTable::parse(text, name);
  switch (reader) {
    case Reader::Machine:
      break;
    case Reader::Simulate: {  // as cmd_simulate.cpp
      const SimulationConfig cfg = read_simulation_config(root);
      const double factor = read_uncertainty_factor(root);
      const Scenario scenario(cfg);
      const TomlTable sec = root.sub("controller");
      if (!sec.present()) throw ConfigError::missing(root.file(), "controller");
      (void)scenario.controller(sec, factor);
      root.finish();
      break;
    }
    case Reader::Table2: {  // as cmd_table2.cpp
      const SimulationConfig cfg = read_simulation_config(root);
      const Table2Study study(root, cfg);
      root.finish();
      break;
    }
    case Reader::MonteCarlo: {  // as studies/montecarlo/run.cpp
      const StudyConfig cfg = read_study_config(root);
      const Study study(root, cfg, 1);
      root.finish();
      break;
    }
    case Reader::Validation: {  // as cmd_validate_model.cpp
      (void)read_machine_config(root);
      (void)read_validation_settings(root);
      root.finish();
      break;
    }
    case Reader::Adaptive: {  // the reading phase of studies/adaptive.cpp
      SimulationConfig cfg = read_simulation_config(root);
      const TomlTable ad = root.sub("adaptive");
      const std::string key = ad.string("controller", "adaptive");
      const std::vector<double> factors = ad.number_list("factors", std::vector<double>{0.8, 1.2});
      for (double f : factors)
        if (!(f > 0.0) || f > 100.0) throw ad.error("factors", "factor out of (0, 100]");
      const std::vector<std::string> plants =
          ad.string_list("plants", std::vector<std::string>{cfg.plant});
      if (!is_file_name(ad.string("folder", "adaptive"))) throw ad.error("folder", kFileNameRule);
      const TomlTable sec = root.sub("controllers").sub(key);
      if (!sec.present()) throw ConfigError::missing(root.file(), "controllers." + key);
      (void)sec.string("label", key);
      const ControllerSpec spec = read_controller(sec);
      if (spec.type() != "adaptive") throw sec.error("type", "the adaptive study needs adaptive");
      (void)configured_trajectory(root, cfg);
      std::vector<Scenario> scenarios;
      for (const std::string& p : plants) {
        SimulationConfig c = cfg;
        set_plant(c, p, ad.field("plants"));
        scenarios.emplace_back(c, read_trajectory(root.sub("trajectory"), *c.machine.machine,
                                                  c.sim.t_end, run_window(c)));
      }
      root.finish();
      for (const Scenario& sc : scenarios)
        for (double f : factors) (void)sc.controller(sec, spec, f);
      break;
    }
    case Reader::WControl: {  // the reading phase of studies/w_control.cpp
      const SimulationConfig cfg = read_simulation_config(root);
      const double factor = read_uncertainty_factor(root);
      const TomlTable sec = root.sub("controller");
      if (!sec.present()) throw ConfigError::missing(root.file(), "controller");
      const TomlTable f15 = root.sub("fig15");
      (void)f15.integer_in("points", 2, 1001, 21);
      const std::vector<double> compare = f15.contains("compare_factors")
                                              ? f15.number_list("compare_factors")
                                              : std::vector<double>{};
      for (double f : compare)
        if (!(f >= 0.01 && f <= 100.0)) throw f15.error("compare_factors", "out of [0.01, 100]");
      const TomlTable os = root.sub("optimise");
      (void)read_seed(os, 2009);
      const double lower = os.number_in("lower", 0.0, 1.0, 0.0);
      const double upper = os.number_in("upper", 0.0, 1.0, 1.0);
      if (!(lower < upper)) throw os.error("upper", "the box for w is empty");
      (void)os.choice("metric", {"e_max", "e_tol", "edot_max", "edot_tol"}, "e_max");
      (void)read_global_local(os, make_stage("GN_DIRECT_L", 30),
                              make_stage("LN_COBYLA", 30, 1e-4, 0.02), false);
      const Scenario scenario(cfg);
      const ControllerSpec spec = read_controller(sec);
      ControllerContext c = scenario.context(factor);
      c.model = c.model->with_parameter("model.mass_factor_w",
                                        scenario.machine()->parameters()["model.mass_factor_w"]);
      (void)build_controller(sec, spec, c);
      root.finish();
      break;
    }
    case Reader::WorkspaceW:  // the reading phase of studies/workspace_w.cpp
      (void)read_workspace_w_config(root);
      break;
    case Reader::Common: {  // the shared sections of identify, workspace-w, optimise-gains
      const SimulationConfig cfg = read_simulation_config(root);
      const double factor = read_uncertainty_factor(root);
      (void)configured_trajectory(root, cfg);
      const Scenario scenario(cfg);
      read_controller_sections(root, scenario, factor);
      for (const std::string& s : kCommonSections) root.sub(s).finish();
      break;
    }
  }
}

}  // namespace pkmlab::config_property

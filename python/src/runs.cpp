// The runs of pkmlab from Python: one closed loop, Table 2, a Monte-Carlo study (in memory, or
// the program's whole study with its files) and the drawings. Each assembles its loops through
// the same code as the program (Scenario, Table2Study, Study, draw_machine), with the GIL
// released while C++ runs, and returns NumPy arrays and the result files' vocabulary.
#include <fmt/core.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "experiments/config/limits.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/config/study.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/io/tracking_io.hpp"
#include "experiments/io/trials_csv.hpp"
#include "experiments/scenario.hpp"
#include "experiments/studies/draw.hpp"
#include "experiments/studies/montecarlo/run.hpp"
#include "experiments/studies/montecarlo/study.hpp"
#include "experiments/studies/table2.hpp"
#include "python/src/bindings.hpp"
#include "python/src/convert.hpp"
#include "solvers/montecarlo.hpp"

namespace pkmlab::python {

namespace {

// The time series of a run as arrays (SI units): t (N,), the others (N, n) with n the pose's
// (xd, x: npose), the task space's (e, edot: nv) or the joints' (f: nq) dimension. For R^3 the
// columns of timeseries.csv; with orientation the csv gives the poses as TaskSpace::to_file does
// (roll, pitch, yaw in deg), these the pose itself (the unit quaternion).
py::dict timeseries(const SimulationResult& r) {
  const auto n = static_cast<py::ssize_t>(r.samples.size());
  py::array_t<double> t(n);
  auto tt = t.mutable_unchecked<1>();
  for (py::ssize_t k = 0; k < n; ++k) tt(k) = r.samples[static_cast<std::size_t>(k)].t;
  const auto column = [&](auto member) {
    const py::ssize_t width =
        n > 0 ? static_cast<py::ssize_t>((r.samples.front().*member).size()) : py::ssize_t{0};
    py::array_t<double> a({n, width});
    auto o = a.mutable_unchecked<2>();
    for (py::ssize_t k = 0; k < n; ++k) {
      const auto& v = r.samples[static_cast<std::size_t>(k)].*member;
      for (py::ssize_t i = 0; i < width; ++i) o(k, i) = v(i);
    }
    return a;
  };
  return py::dict(py::arg("t") = t, py::arg("xd") = column(&Sample::xd),
                  py::arg("x") = column(&Sample::x), py::arg("e") = column(&Sample::e),
                  py::arg("edot") = column(&Sample::edot), py::arg("f") = column(&Sample::f));
}

// What metrics.json / table2.json hold for one run.
nlohmann::json run_json(const TrackingOutcome& o, const Controller& c, const Plant& plant) {
  nlohmann::json j = outcome_json(o);
  j["plant"] = plant.name();
  add_controller_parameters(j, c);
  return j;
}

std::string repr_of(const py::handle& h) { return py::repr(h).cast<std::string>(); }

// A cell of trials.csv as a number (empty: NaN); nullopt when it is text.
std::optional<double> number_of(const std::string& cell) {
  if (cell.empty()) return std::nan("");
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0') return std::nullopt;
  return v;
}

// trials.csv's table as columns: numbers as float arrays (NaN for an empty cell), text as str
// arrays.
py::dict columns(const TrialTable& t) {
  py::dict out;
  const py::object np_array = py::module_::import("numpy").attr("array");
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    std::vector<double> nums;
    bool numeric = true;
    for (const auto& row : t.rows) {
      const std::optional<double> v = number_of(row[c]);
      if (!v) {
        numeric = false;
        break;
      }
      nums.push_back(*v);
    }
    if (numeric) {
      out[py::str(t.columns[c])] =
          py::array_t<double>(static_cast<py::ssize_t>(nums.size()), nums.data());
    } else {
      py::list l;
      for (const auto& row : t.rows) l.append(row[c]);
      out[py::str(t.columns[c])] = np_array(l, py::arg("dtype") = "U");
    }
  }
  return out;
}

std::int64_t checked_trials(std::int64_t n) {
  if (n < 1 || n > limits::kMaxTrials)
    throw Error(fmt::format("trials {}: must lie in [1, {}]", n, limits::kMaxTrials));
  return n;
}

}  // namespace

void bind_runs(py::module_& mod) {
  mod.def(
      "simulate",
      [](const py::object& config, std::optional<double> factor, std::optional<std::string> plant) {
        const ConfigSource src = config_source(config);
        TrackingOutcome o;
        nlohmann::json j;
        {
          py::gil_scoped_release nogil;
          const TomlTable root = load(src);
          SimulationConfig cfg = read_simulation_config(root);
          if (plant) set_plant(cfg, *plant, "plant");
          double f = read_uncertainty_factor(root);
          if (factor) {
            if (!(*factor > 0.0) || *factor > 100.0)
              throw Error(fmt::format("factor {}: must lie in (0, 100]", *factor));
            f = *factor;
          }
          const Scenario scenario(cfg);
          const TomlTable sec = root.sub("controller");
          if (!sec.present()) throw ConfigError::missing(root.file(), "controller");
          const auto controller = scenario.controller(sec, f);
          root.finish();
          ClosedLoopSimulator sim;
          o = scenario.track(sim, *controller);
          j = run_json(o, *controller, scenario.plant());
          j["controller"] = controller->name();
          j["uncertainty_factor"] = f;
        }
        py::dict out = timeseries(o.run);
        out["ok"] = o.ok();
        out["metrics"] = to_python(j);
        return out;
      },
      py::arg("config"), py::arg("factor") = py::none(), py::arg("plant") = py::none(), R"doc(
One closed loop from an experiment configuration (a file path or a dict with the sections of
experiments/configs/simulate_pbrc.toml), as `pkmlab simulate`: returns {'t', 'xd', 'x', 'e',
'edot', 'f'} (NumPy arrays, SI units, as timeseries.csv; xd and x of npose columns, the poses
themselves: with orientation the quaternion, where the csv has Machine.pose_to_file's roll,
pitch, yaw; e, edot of nv; f of nq), 'ok' and 'metrics' (what metrics.json
holds: status, failure, t_s, e_max_mm, ...). factor and plant override [uncertainty] factor and
[simulation] plant. A failed loop returns its partial time series with ok False.)doc");

  mod.def(
      "table2",
      [](const py::object& config, std::optional<std::string> plant, bool with_timeseries) {
        const ConfigSource src = config_source(config);
        std::vector<TrackingOutcome> outcomes;
        std::vector<nlohmann::json> rows;
        {
          py::gil_scoped_release nogil;
          const TomlTable root = load(src);
          SimulationConfig cfg = read_simulation_config(root);
          if (plant) set_plant(cfg, *plant, "plant");
          const Table2Study study(root, cfg);
          root.finish();
          ClosedLoopSimulator sim;
          for (const Table2Study::Job& job : study.jobs()) {
            outcomes.push_back(study.scenario().track(sim, *job.controller));
            nlohmann::json j = run_json(outcomes.back(), *job.controller, study.scenario().plant());
            j["controller"] = job.label;
            j["key"] = job.key;
            j["uncertainty_factor"] = job.factor;
            rows.push_back(std::move(j));
            if (!with_timeseries) outcomes.back() = TrackingOutcome{};
          }
        }
        py::list out;
        for (std::size_t r = 0; r < rows.size(); ++r) {
          py::dict d = to_python(rows[r]);
          if (with_timeseries) d["timeseries"] = timeseries(outcomes[r].run);
          out.append(d);
        }
        return out;
      },
      py::arg("config"), py::arg("plant") = py::none(), py::arg("timeseries") = false, R"doc(
Table 2 from a configuration (a path or a dict, the schema of experiments/configs/table2.toml), as
`pkmlab table2`: one dict per row and uncertainty factor, what table2.json holds (controller,
key, uncertainty_factor, plant, status, t_s, e_max_mm, ...), with its time series as arrays
under 'timeseries' when asked.)doc");

  mod.def(
      "montecarlo",
      [](const py::object& config, std::optional<std::int64_t> trials,
         std::optional<std::int64_t> seed, std::optional<int> jobs) {
        const ConfigSource src = config_source(config);
        TrialTable table;
        StudyConfig cfg;
        {
          py::gil_scoped_release nogil;
          const TomlTable root = load(src);
          cfg = read_study_config(root);
          if (trials) cfg.trials = checked_trials(*trials);
          if (seed) {
            if (*seed < 0) throw Error(fmt::format("seed {}: must be non-negative", *seed));
            cfg.seed = static_cast<std::uint64_t>(*seed);
          }
          const int workers = jobs.value_or(default_jobs());
          if (workers < 1 || workers > 4096)
            throw Error(fmt::format("jobs {}: must lie in [1, 4096]", workers));
          Study study(root, cfg, workers);
          root.finish();
          // Trial k on any worker: its rows are a function of (seed, k) alone, kept at index k.
          std::vector<std::string> rows(static_cast<std::size_t>(cfg.trials));
          std::atomic<std::int64_t> next{0};
          std::atomic<bool> stop{false};
          std::exception_ptr error;
          std::mutex error_mutex;
          std::vector<std::thread> threads;
          for (int w = 0; w < workers; ++w)
            threads.emplace_back([&, w] {
              try {
                for (std::int64_t k = next++; k < cfg.trials && !stop; k = next++)
                  rows[static_cast<std::size_t>(k)] = study.csv_rows(w, cfg.seed, k);
              } catch (...) {
                const std::lock_guard<std::mutex> lock(error_mutex);
                if (!error) error = std::current_exception();
                stop = true;
              }
            });
          for (std::thread& t : threads) t.join();
          if (error) std::rethrow_exception(error);
          std::string text;
          for (const std::string& r : rows) text += r;
          table = parse_trial_rows(text, study.csv_columns(), "<montecarlo>");
        }
        py::list keys, labels;
        for (const StudyController& c : cfg.controllers) {
          keys.append(c.key);
          labels.append(c.label);
        }
        return py::dict(py::arg("study") = cfg.name, py::arg("seed") = cfg.seed,
                        py::arg("trials") = cfg.trials, py::arg("controllers") = keys,
                        py::arg("labels") = labels, py::arg("columns") = table.columns,
                        py::arg("rows") = columns(table));
      },
      py::arg("config"), py::arg("trials") = py::none(), py::arg("seed") = py::none(),
      py::arg("jobs") = py::none(), R"doc(
The trials of a Monte-Carlo study file (a path or a dict; experiments/config/study.hpp) on `jobs`
threads (default: the CPUs this process may use), in memory: 'rows' holds trials.csv's columns
(trial, controller, status, reason, the draws, the metrics, ...) as NumPy arrays, one row per
trial and controller in trial order, the same values for any number of threads. The robust
design and the summary are the program's (montecarlo_study).)doc");

  mod.def(
      "montecarlo_study",
      [](const py::object& config, const std::string& out, std::optional<std::int64_t> trials,
         std::optional<std::int64_t> seed, std::optional<int> jobs, bool robust_design,
         bool figures) {
        const ConfigSource src = config_source(config);
        if (!src.is_file()) throw Error("montecarlo_study: the configuration must be a file path");
        MonteCarloOptions opt;
        opt.config = src.path;
        opt.out_dir = out;
        opt.trials = trials;
        opt.seed = seed;
        opt.jobs = jobs;
        opt.no_robust_design = !robust_design;
        opt.no_figures = !figures;
        const std::string command = fmt::format(
            "pkmlab.montecarlo_study({}, {}, trials={}, seed={}, jobs={}, robust_design={}, "
            "figures={})",
            repr_of(py::str(src.path)), repr_of(py::str(out)), repr_of(py::cast(trials)),
            repr_of(py::cast(seed)), repr_of(py::cast(jobs)), robust_design ? "True" : "False",
            figures ? "True" : "False");
        std::string summary;
        {
          py::gil_scoped_release nogil;
          clear_inputs();
          Progress quiet;
          const int rc = run_montecarlo_study(opt, command, quiet);
          if (rc != 0) throw Error(fmt::format("montecarlo_study: exit code {}", rc));
          summary = read_text_file(std::filesystem::path(out) / "summary.json");
        }
        return to_python(nlohmann::json::parse(summary));
      },
      py::arg("config"), py::arg("out"), py::arg("trials") = py::none(),
      py::arg("seed") = py::none(), py::arg("jobs") = py::none(), py::arg("robust_design") = true,
      py::arg("figures") = true, R"doc(
The program's whole Monte-Carlo study (`pkmlab montecarlo`): trials.csv, summary.json/.md, the
robust design, the figures and run.json under `out`. Returns summary.json as a dict.)doc");

  mod.def(
      "draw",
      [](const py::object& config, const py::object& point, bool trajectory, const std::string& out,
         int frames) {
        const ConfigSource src = config_source(config);
        DrawRequest r;
        if (!point.is_none()) r.point = vec3(point, "point");
        r.trajectory = trajectory;
        r.frames = frames;
        r.config_file = src.path;
        const std::string command =
            fmt::format("pkmlab.draw({}, point={}, trajectory={}, out={})",
                        src.is_file() ? repr_of(py::str(src.path)) : "<dict>", repr_of(point),
                        trajectory ? "True" : "False", repr_of(py::str(out)));
        std::vector<std::string> files;
        {
          py::gil_scoped_release nogil;
          clear_inputs();
          const TomlTable root = load(src);
          r.config_text = std::string(root.source_text());
          r.machine = src.is_file() ? load_machine_config(src.path)
                                    : parse_machine_config(src.text, src.name());
          // The pictures' study takes a point (three numbers) and draws 3-DOF poses.
          if (r.machine.machine->task_space().has_orientation())
            throw Error("draw: pictures of a machine with orientation ('" +
                        r.machine.machine->type() +
                        "') are not drawn yet (the study takes a point)");
          r.out_dir = default_output(out, r.machine.type, "draw");
          files = draw_machine(r, command);
        }
        return files;
      },
      py::arg("config"), py::arg("point") = py::none(), py::arg("trajectory") = false,
      py::arg("out") = "", py::arg("frames") = 40, R"doc(
Pictures of the machine of a configuration (a machine file's path or dict), as `pkmlab draw`:
<type>_home.png/.pdf (or <type>_pose at `point`), <type>_trajectory.gif with `trajectory`, and
run.json under `out` (default results/<type>/draw). Returns the files written.)doc");
}

}  // namespace pkmlab::python

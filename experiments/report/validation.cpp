// REPORT.md: the model validation (Figs. 4-6) and the mass distribution factor w by NLopt, from
// optimisation/w.json and optimisation/w_per_leg.json (pkmlab validate-model).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/machines/registry.hpp"
#include "experiments/report/report.hpp"

namespace pkmlab::report {

namespace fs = std::filesystem;

namespace {

std::string range(const nlohmann::json& j) {
  return fmt::format("[{:.4f}, {:.4f}]", num(j, "deviation_min_percent"),
                     num(j, "deviation_max_percent"));
}

std::string w_text(const nlohmann::json& w) {
  if (!w.is_array()) return fmt::format("{:.4f}", w.get<double>());
  std::string s;
  for (const auto& x : w) s += fmt::format("{}{:.4f}", s.empty() ? "[" : ", ", x.get<double>());
  return s + "]";
}

// max - min of a per-leg w (0 for a common w).
double w_span(const nlohmann::json& w) {
  if (!w.is_array()) return 0.0;
  double lo = w.at(0).get<double>(), hi = lo;
  for (const auto& x : w) {
    lo = std::min(lo, x.get<double>());
    hi = std::max(hi, x.get<double>());
  }
  return hi - lo;
}

void row(std::ostream& md, const std::string& what, const nlohmann::json& j,
         const std::string& how) {
  md << fmt::format("| {} | {} | {:.4f} | {:.4f} | {} | {} |\n", what, w_text(j.at("w")),
                    num(j, "deviation_max_abs_percent"), num(j, "deviation_rms_percent"), range(j),
                    how);
}

std::string how(const nlohmann::json& c) {
  return fmt::format("{}, {} evaluations, {}", c.at("algorithm").get<std::string>(),
                     c.at("evaluations").get<int>(), c.at("stopping_reason").get<std::string>());
}

// Which part of the legs' dynamics the point masses miss: the validation repeated on prototypes
// with parts of the legs' dynamics taken out (<machine>/legs/<variant>/, from
// hexapod_validation_<variant>.toml), each against the model at its own w*; `base` the
// machine's own w.json.
void legs_missed(std::ostream& md, const MachineResults& m, const nlohmann::json& base) {
  const fs::path dir = m.root / "legs";
  if (!fs::is_directory(dir)) return;
  std::vector<std::pair<std::string, nlohmann::json>> variants;
  for (const auto& e : fs::directory_iterator(dir))
    if (auto w = read_json(e.path() / "optimisation" / "w.json"))
      variants.emplace_back(e.path().filename().string(), *w);
  if (variants.empty()) return;
  std::sort(variants.begin(), variants.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  const auto& bp = base.at("prototype");
  const auto cells = [](const nlohmann::json& w) {
    const auto& c = w.at("criteria");
    return fmt::format("{:.4f} | {:.4f} | {:.4f} | {:.4f}", num(c.at("minimax"), "w"),
                       num(c.at("minimax"), "deviation_max_abs_percent"), num(c.at("rms"), "w"),
                       num(c.at("rms"), "deviation_rms_percent"));
  };
  md << fmt::format(
      "**What the point masses miss.** The same validation on prototypes with parts of the "
      "legs' dynamics taken out (`{}legs/<variant>/`), each against the simplified model at its "
      "own w*:\n\n",
      m.link);
  md << "| prototype | changed | w* (largest) | max abs deviation (%) | w* (RMS) | RMS deviation "
        "(%) |\n|---|---|---|---|---|---|\n";
  md << fmt::format("| as built | | {} |\n", cells(base));
  const auto largest = [](const nlohmann::json& w) {
    return num(w.at("criteria").at("minimax"), "deviation_max_abs_percent");
  };
  const double built = largest(base);
  std::string sentences, exact;
  std::vector<std::string> changed(variants.size());
  std::vector<std::size_t> counts(variants.size(), 0);
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const auto& vp = variants[i].second.at("prototype");
    for (const auto& [k, v] : vp.items())
      if (bp.contains(k) && bp.at(k) != v) {
        changed[i] +=
            fmt::format("{}`{}` = {}", changed[i].empty() ? "" : ", ", k, v.get<double>());
        ++counts[i];
      }
    md << fmt::format("| `{}` | {} | {} |\n", variants[i].first, changed[i],
                      cells(variants[i].second));
  }
  // The variants that change the fewest values take the parts apart; of them, the one whose
  // deviation falls furthest.
  const std::size_t fewest = *std::min_element(counts.begin(), counts.end());
  std::size_t best = variants.size();
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const double d = largest(variants[i].second);
    if (counts[i] == fewest && (best == variants.size() || d < largest(variants[best].second)))
      best = i;
    if (d < 1e-6)
      exact += fmt::format(
          " With {} (`{}`) the model is exact: its largest deviation is {:.2g} % at w* = {:.5f}, "
          "the limit case it must meet.",
          changed[i], variants[i].first, d,
          num(variants[i].second.at("criteria").at("minimax"), "w"));
  }
  md << "\n";
  for (std::size_t i = 0; i < variants.size(); ++i) {
    if (counts[i] != fewest) continue;
    const double d = largest(variants[i].second);
    sentences += fmt::format(
        "{}with {} the largest deviation is {:.2f} % ({:.0f} % of the "
        "built machine's {:.2f} %)",
        sentences.empty() ? "" : "; ", changed[i], d, 100.0 * d / built, built);
  }
  md << fmt::format(
      "Taken apart, {}. What the point masses miss is chiefly what `{}` takes out ({}).{} "
      "docs/MODEL.md section 10 says why.\n\n",
      sentences, variants[best].first, changed[best], exact);
}

// One w per leg against the common one (w_per_leg.json).
void per_leg(std::ostream& md, const std::optional<nlohmann::json>& wl) {
  if (wl) {
    const auto& p = wl->at("criteria").at("minimax");
    md << fmt::format(
        "**One w per leg** (the paper's future work): the largest deviation {} from {:.4f} % "
        "(common w) to {:.4f} % with w = {}; the RMS criterion gives w = {}, its objective "
        "{:.4f} % against {:.4f} % for the common w. ",
        num(p, "objective") < num(p, "common_w_objective") ? "falls" : "goes",
        num(p, "common_w_objective"), num(p, "objective"), w_text(p.at("w")),
        w_text(wl->at("criteria").at("rms").at("w")),
        num(wl->at("criteria").at("rms"), "objective"),
        num(wl->at("criteria").at("rms"), "common_w_objective"));
    const nlohmann::json* id =
        wl->contains("identifiability") ? &wl->at("identifiability") : nullptr;
    if (id && id->at("null_directions").get<int>() > 0) {
      const auto& sv = id->at("relative_singular_values");
      md << fmt::format(
          "But the forces along the path do not determine one w per leg: {} direction(s) of "
          "the w_i change no force (the last, {}: its relative singular value {:.1e} against "
          "{:.1e} for the next), so each per-leg w above is one point of a line of equally good "
          "fits, and their span {:.4f} says nothing of the legs (which are built alike); only "
          "the common w is determined.\n\n",
          id->at("null_directions").get<int>(), w_text(id->at("null_direction")),
          sv.back().get<double>(),
          sv.at(sv.size() - 1 - static_cast<std::size_t>(id->at("null_directions").get<int>()))
              .get<double>(),
          w_span(p.at("w")));
    } else {
      md << fmt::format(
          "The legs follow different motions along the path, so their best lumping may differ: "
          "the per-leg w span {:.4f} (largest deviation).\n\n",
          w_span(p.at("w")));
    }
  }
}

void algorithms(std::ostream& md) {
  md << "**Algorithms.** The largest deviation is a minimax, non-smooth in w (a maximum of "
        "|affine| pieces): a bounded global search, NLopt's DIRECT-L (deterministic, needs only "
        "the box), locates the basin, then COBYLA (derivative-free, linear models that follow a "
        "kink) refines it to the tolerance. The RMS deviation is smooth, so its refinement is "
        "BOBYQA (quadratic models). Both are deterministic: the same configuration gives the "
        "same bytes; the seed is recorded and set for any stochastic algorithm a configuration "
        "may choose. The tests check w* against a fine grid of the same objective and the "
        "RMS optimum against its closed form.\n\n";
}

}  // namespace

void model_validation_w(std::ostream& md, const MachineResults& m) {
  const fs::path& results = m.root;
  const auto w = read_json(results / "optimisation" / "w.json");
  if (!w) return;
  const auto wl = read_json(results / "optimisation" / "w_per_leg.json");
  const nlohmann::json& j = *w;
  const auto& run = j.at("run");
  const auto& proto = j.at("prototype");
  const auto& cr = j.at("criteria");
  const auto& mm = cr.at("minimax");
  const auto& rms = cr.at("rms");
  const auto paper = paper_reference(m);
  // The prototype's mass distribution by the names its machine gives them (core/machine.hpp):
  // its centre-of-mass fraction, its distal link's centroidal inertia, that of two point masses.
  const MassDistributionInfo mass = default_machine(m.type)->mass_distribution();
  md << fmt::format("### Model validation (Figs. 4-6{}) and the mass distribution factor w\n\n",
                    paper ? ", the paper's Section 3.3" : "");
  std::string legs;
  if (mass.single_link) {
    legs = fmt::format(
        "distal links with their centre of mass at c = {} of their length, `{}`, "
        "centroidal inertia {:.5f} kg m^2",
        num(proto, mass.prototype.at(0).first.c_str()), mass.key,
        num(proto, mass.prototype.at(1).first.c_str()));
  } else {
    for (const auto& [name, value] : mass.prototype)
      legs += fmt::format("{}`{}` = {}", legs.empty() ? "legs with " : ", ", name,
                          num(proto, name.c_str()));
  }
  md << fmt::format(
      "Produced by `{}` (configuration `{}`; seed {}). The prototype ({}) is "
      "driven along {} by inverse dynamics; the simplified model{} gives its {}s for the same "
      "motion; the deviation is {}, at {} Hz ({} samples). The deviation series are in "
      "`{l}model_validation/deviation/`, the NLopt records in `{l}optimisation/w.json` and "
      "`{l}optimisation/w_per_leg.json`, their histories in `{l}optimisation/w/`.\n\n",
      run.at("command").get<std::string>(), run.at("config").at("file").get<std::string>(),
      run.at("seed").get<std::uint64_t>(), legs, trajectory_label(m),
      j.contains("ml_reading")
          ? fmt::format(" (M_l reading: {})", j.at("ml_reading").get<std::string>())
          : std::string(),
      joint_effort(m).word, j.at("deviation").get<std::string>(), num(j, "rate_hz"),
      j.at("samples").get<int>(), fmt::arg("l", m.link));
  md << "| model | w | max abs deviation (%) | RMS deviation (%) | range (%) | how w was found "
        "|\n|---|---|---|---|---|---|\n";
  row(md, "the validation's target w", j.at("paper_w"),
      paper ? "the paper's Fig. 5" : "the configuration's `target_w`");
  row(md, "Fig. 4", j.at("fig4_w"), "the configuration's `fig4_w`");
  row(md, "w* minimising the largest deviation", mm, how(mm));
  row(md, "w* minimising the RMS deviation", rms, how(rms));
  if (wl) {
    row(md, "one w per leg, largest deviation", wl->at("criteria").at("minimax"),
        how(wl->at("criteria").at("minimax")));
    row(md, "one w per leg, RMS deviation", wl->at("criteria").at("rms"),
        how(wl->at("criteria").at("rms")));
  }
  md << "\n";
  figure_links(md, results / "figures", {"fig4", "fig5", "fig6", "convergence_w"},
               m.link + "figures/");
  md << "\nFig. 4: forces of both at the Fig. 4 w; Fig. 5: the range [min, max] of the deviation "
        "over legs and time on an even grid of w (the optima marked are NLopt's, not the "
        "grid's); Fig. 6: the deviations at the minimax w*; then NLopt's convergence.\n\n";

  if (!mass.single_link) {
    legs_missed(md, m, j);
    per_leg(md, wl);
    algorithms(md);
    return;
  }
  const double c = num(proto, mass.prototype.at(0).first.c_str());
  const double i_link = num(proto, mass.prototype.at(1).first.c_str());
  const double i_points = num(proto, mass.prototype.at(2).first.c_str());
  // Why w* is what it is, from the prototype's numbers: two point masses w m at the platform end
  // and (1 - w) m at the other carry the centroidal inertia w (1 - w) m l^2 about the link's
  // centre of mass at c = w; statics wants w = c, the link's inertia w (1 - w) = I / (m l^2).
  const double ml2 = i_points / (c * (1.0 - c));
  const double ratio = i_link / ml2;
  const double w_inertia = 0.5 * (1.0 - std::sqrt(1.0 - 4 * ratio));
  std::string between;
  for (const nlohmann::json* k : {&mm, &rms}) {
    const double ws = num(*k, "w");
    between +=
        fmt::format("{}w* ({}) lies {}", between.empty() ? "" : "; ", k == &mm ? "minimax" : "rms",
                    (ws - w_inertia) * (ws - c) < 0.0 ? "between the two" : "outside them");
  }
  md << fmt::format(
      "**Why w* is what it is.** Statics splits a distal link's weight between its two ends in "
      "proportion to where its centre of mass lies, so the lumped model's gravity term is exact "
      "at w = c whatever the link's inertia (tested: at w = c the static deviation vanishes at "
      "every point of the path; here c = {}). What remains is dynamic: two point masses at the "
      "ends have the centroidal inertia w (1 - w) m l^2 ({:.5f} kg m^2 at w = c), the "
      "prototype's link {:.5f} kg m^2, {:.3f} of m l^2 = {:.4f} kg m^2: the inertia wants "
      "w (1 - w) = {:.4f}, w = {:.3f}. The model therefore {} the links' rotational inertia, and "
      "the best w moves away from c = {} only as far as the inertial error can be traded against "
      "a gravity error: {}; w* = {:.4f} (largest deviation) and {:.4f} (RMS), with deviations "
      "within {} % and {} %",
      c, i_points, i_link, ratio, ml2, ratio, w_inertia,
      i_points > i_link   ? "overestimates"
      : i_points < i_link ? "underestimates"
                          : "matches",
      c, between, num(mm, "w"), num(rms, "w"), range(mm), range(rms));
  if (paper) {
    const double w_paper = num(paper->at("validation"), "w");
    md << fmt::format(
        " (the paper: within {} % at {}, against ADAMS). The paper's ADAMS legs are not "
        "described; if its lumping is exact in statics as ours is, its {} says that their centre "
        "of mass lies {} ours",
        num(paper->at("validation"), "deviation_within_percent"), w_paper, w_paper,
        w_paper > c   ? "nearer the platform end than"
        : w_paper < c ? "farther from the platform end than"
                      : "where it lies in");
  }
  md << ".";
  if (j.contains(mass.key + "_for_target")) {
    const auto& ct = j.at(mass.key + "_for_target");
    auto c_text = [](const nlohmann::json& r) {
      return r.at("c").is_null() ? std::string("none in [0, 1]")
                                 : fmt::format("c = {:.4f} (w* = {:.4f})", r.at("c").get<double>(),
                                               r.at("w_star_at_c").get<double>());
    };
    md << fmt::format(
        " Which centre-of-mass fraction of the distal links would give w* = {:.4g}: {} for the "
        "largest deviation and {} for the RMS ({}; {} and {} NLopt evaluations of the "
        "criterion)",
        num(ct, "target_w"), c_text(ct.at("minimax")), c_text(ct.at("rms")),
        ct.at("method").get<std::string>(), ct.at("minimax").at("evaluations").get<long>(),
        ct.at("rms").at("evaluations").get<long>());
    if (!ct.at("minimax").at("c").is_null())
      md << fmt::format(": links {} at their platform end than the prototype's (c = {})",
                        num(ct.at("minimax"), "c") > c ? "heavier" : "lighter", c);
    md << ".";
  }
  md << "\n\n";
  per_leg(md, wl);
  algorithms(md);
}

}  // namespace pkmlab::report

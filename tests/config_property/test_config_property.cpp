// A property test of the configuration reader (issue 10): from every shipped configuration in
// experiments/configs/, seeded random mutations of its TOML table (drop a key, duplicate a key
// into another table, retype a value, perturb a number to 0, a negative, NaN, +-inf, +-1e300, an
// integer too large for 64 bits, an empty or a path-like string, repeat a list's entry, a string
// with a control character, an event (payload, force pulse) at 999 s) each go through the reading,
// validation and building of the run that the file's command does (no simulation, nothing
// written). Property: either the configuration is accepted, or it is refused with pkmlab::Error
// whose message names the mutated key (its dotted path or its last component); never another
// exception type. A small seeded sample of accepted mutations then runs one short closed loop.
#include <gtest/gtest.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/counter_rng.hpp"
#include "core/errors.hpp"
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
#include "solvers/closed_loop.hpp"
#include "solvers/optimise.hpp"
#include "tests/config_property/config_readers.hpp"

namespace pkmlab {
namespace {

namespace fs = std::filesystem;
using namespace config_property;
using Path = std::vector<std::string>;

// ---------------------------------------------------------------------------------------------
// Mutations of a TOML table.

// A deterministic stream (core/counter_rng.hpp's SplitMix64), keyed apart from the program's.
class Stream {
 public:
  explicit Stream(std::uint64_t key) : key_(rng::derive_key(key, 0x10c0f19ULL)) {}
  std::uint64_t next() { return rng::mix64(key_ + (++n_) * rng::kGolden); }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }

 private:
  std::uint64_t key_, n_ = 0;
};

struct Leaf {
  Path path;  // of the key
  const toml::node* node;
};

void collect(const toml::table& t, Path& prefix, std::vector<Leaf>& leaves,
             std::vector<Path>& tables) {
  tables.push_back(prefix);
  for (const auto& [k, v] : t) {
    prefix.emplace_back(k.str());
    if (const toml::table* sub = v.as_table())
      collect(*sub, prefix, leaves, tables);
    else
      leaves.push_back({prefix, &v});
    prefix.pop_back();
  }
}

toml::table* table_at(toml::table& root, const Path& p) {
  toml::table* t = &root;
  for (const std::string& k : p) t = (*t)[k].as_table();
  return t;
}

std::string join(const Path& p) {
  std::string s;
  for (const std::string& k : p) s += (s.empty() ? "" : ".") + k;
  return s;
}

// A value that cannot be written in a toml::table: an integer beyond 64 bits, put in the text.
constexpr const char* kHugeMark = "__pkmlab_huge_integer__";
constexpr const char* kHugeText = "99999999999999999999";

struct Mutation {
  std::string what;  // for messages
  Path key;          // the key whose refusal must be named
  std::string text;  // the mutated document
};

template <typename T>
void set_leaf(toml::table& root, const Path& p, T&& v) {
  toml::table* parent = table_at(root, Path(p.begin(), p.end() - 1));
  parent->insert_or_assign(p.back(), std::forward<T>(v));
}

std::string to_text(const toml::table& t) {
  std::ostringstream os;
  os << toml::toml_formatter(t);
  std::string s = os.str();
  for (const char* quote : {"\"", "'"}) {  // toml++ writes a basic or a literal string
    const std::string mark = quote + std::string(kHugeMark) + quote;
    for (std::size_t at; (at = s.find(mark)) != std::string::npos;)
      s.replace(at, mark.size(), kHugeText);
  }
  EXPECT_EQ(s.find(kHugeMark), std::string::npos) << s;
  return s;
}

// One random mutation of `doc`.
Mutation mutate(const toml::table& doc, const std::vector<Leaf>& leaves,
                const std::vector<Path>& tables, Stream& r) {
  toml::table t = doc;
  const Leaf& leaf = leaves[r.below(leaves.size())];
  const Path& p = leaf.path;
  const toml::node& n = *leaf.node;
  Mutation m{"", p, ""};
  const double number = n.is_number() ? n.value<double>().value_or(0.0) : 0.0;
  enum Kind { Drop, Duplicate, Retype, Perturb, Text, RepeatEntry, Control, EventOutside };
  Kind kind = static_cast<Kind>(r.below(8));
  if (kind == Perturb && !n.is_number() && !n.is_array()) kind = Retype;
  if (kind == RepeatEntry && !(n.is_array() && !n.as_array()->empty())) kind = Retype;
  if (kind == EventOutside) {
    // An event of the run (a payload's time, a pulse's start) moved past any run's end.
    std::vector<const Leaf*> events;
    for (const Leaf& l : leaves)
      if (l.path.back() == "time_s" || l.path.back() == "start_s") events.push_back(&l);
    if (events.empty()) {
      kind = Perturb;
      if (!n.is_number() && !n.is_array()) kind = Retype;
    } else {
      const Leaf& e = *events[r.below(events.size())];
      set_leaf(t, e.path, 999.0);
      m.key = e.path;
      m.what = "event at 999 s";
      m.text = to_text(t);
      return m;
    }
  }
  switch (kind) {
    case EventOutside:  // handled above
      break;
    case RepeatEntry: {
      toml::array* arr = table_at(t, Path(p.begin(), p.end() - 1))->get(p.back())->as_array();
      const std::size_t i = r.below(arr->size());
      const toml::node* e = arr->get(i);
      if (e->is_number())
        arr->push_back(e->value<double>().value_or(0.0));
      else if (e->is_string())
        arr->push_back(std::string(e->value<std::string>().value_or("")));
      else
        arr->push_back(true);
      m.what = "repeated entry " + std::to_string(i);
      break;
    }
    case Control: {
      static const char* texts[] = {"IDC\nx", "tab\there", "nul\x01"};
      const std::size_t c = r.below(3);
      set_leaf(t, p, std::string(texts[c]));
      m.what = "= a control character";
      break;
    }
    case Drop:
      table_at(t, Path(p.begin(), p.end() - 1))->erase(p.back());
      m.what = "drop";
      break;
    case Duplicate: {
      std::vector<Path> others;
      for (const Path& tp : tables)
        if (tp != Path(p.begin(), p.end() - 1) && !table_at(t, tp)->contains(p.back()))
          others.push_back(tp);
      if (others.empty()) return mutate(doc, leaves, tables, r);
      const Path& to = others[r.below(others.size())];
      table_at(t, to)->insert_or_assign(p.back(), n);
      m.key = to;
      m.key.push_back(p.back());
      m.what = "duplicate of " + join(p);
      break;
    }
    case Retype: {
      const std::size_t c = r.below(3);
      if (c == 0) {
        m.what = "as an array";
        toml::array a;
        a.push_back(n);
        set_leaf(t, p, std::move(a));
      } else if (n.is_number() || n.is_boolean()) {
        const std::string as_text =
            n.is_boolean()   ? (n.value<bool>().value_or(false) ? "true" : "false")
            : n.is_integer() ? std::to_string(n.value<std::int64_t>().value_or(0))
                             : shortest_number(number);
        m.what = "as a string";
        set_leaf(t, p, as_text);
      } else if (n.is_string()) {
        m.what = c == 1 ? "as an integer" : "as a float";
        if (c == 1)
          set_leaf(t, p, std::int64_t{42});
        else
          set_leaf(t, p, 0.5);
      } else if (const toml::array* a = n.as_array(); a && !a->empty()) {
        m.what = "as its first element";
        const toml::node* first = a->get(0);
        if (first->is_number())
          set_leaf(t, p, first->value<double>().value_or(0.0));
        else if (first->is_string())
          set_leaf(t, p, std::string(first->value<std::string>().value_or("")));
        else
          set_leaf(t, p, true);
      } else {
        m.what = "as a boolean";
        set_leaf(t, p, true);
      }
      break;
    }
    case Perturb: {
      static const char* names[] = {"0",    "negative", "nan",    "inf",
                                    "-inf", "1e300",    "-1e300", "huge integer"};
      const std::size_t c = r.below(8);
      const double values[] = {0.0,
                               number == 0.0 ? -1.0 : -std::abs(number),
                               std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity(),
                               1e300,
                               -1e300,
                               0.0};
      auto value_node = [&](toml::array* arr, std::size_t i) {
        if (c == 7) {
          if (arr)
            arr->replace(arr->cbegin() + static_cast<std::ptrdiff_t>(i), kHugeMark);
          else
            set_leaf(t, p, kHugeMark);
        } else if (c == 0 && n.is_integer() && !arr) {
          set_leaf(t, p, std::int64_t{0});
        } else if (c == 1 && n.is_integer() && !arr) {
          set_leaf(t, p, static_cast<std::int64_t>(values[1]));
        } else if (arr) {
          arr->replace(arr->cbegin() + static_cast<std::ptrdiff_t>(i), values[c]);
        } else {
          set_leaf(t, p, values[c]);
        }
      };
      if (n.is_array()) {
        toml::array* arr = table_at(t, Path(p.begin(), p.end() - 1))->get(p.back())->as_array();
        if (arr->empty()) {
          m.what = "drop (empty array)";
          table_at(t, Path(p.begin(), p.end() - 1))->erase(p.back());
          break;
        }
        const std::size_t i = r.below(arr->size());
        value_node(arr, i);
        m.what = std::string("element ") + std::to_string(i) + " = " + names[c];
      } else {
        value_node(nullptr, 0);
        m.what = std::string("= ") + names[c];
      }
      break;
    }
    case Text: {
      static const char* texts[] = {"", "../../evil", "x"};
      const std::size_t c = r.below(3);
      set_leaf(t, p, std::string(texts[c]));
      m.what = std::string("= \"") + texts[c] + "\"";
      break;
    }
  }
  m.text = to_text(t);
  return m;
}

// Whether `msg` names `word` as a whole word (not inside a longer identifier).
bool names_word(const std::string& msg, const std::string& word) {
  auto ident = [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '_';
  };
  for (std::size_t at = msg.find(word); at != std::string::npos; at = msg.find(word, at + 1)) {
    const bool left = at == 0 || !ident(msg[at - 1]);
    const bool right = at + word.size() >= msg.size() || !ident(msg[at + word.size()]);
    if (left && right) return true;
  }
  return false;
}

bool names_key(const std::string& msg, const Path& key) {
  return msg.find(join(key)) != std::string::npos || names_word(msg, key.back());
}

// Keys that select which other keys a file may hold (the machine's schema, the rows of Table 2
// and the sections they name, the adaptive study's controller section, the trajectory's type,
// the files a configuration extends): dropping or changing one may be refused at a key it
// governs ("unknown key 'arm'" once machine.type falls back to the 3-PRC; "missing required
// field 'controllers.adaptive'" once extends no longer brings it). The refusal must still be a
// ConfigError naming a field.
const std::set<std::string> kSelectors = {"machine.type", "table2.rows", "adaptive.controller",
                                          "trajectory.type", "extends"};

bool names_some_field(const Error& e) {
  const auto* c = dynamic_cast<const ConfigError*>(&e);
  return c != nullptr && !c->field().empty();
}

std::set<std::string> directory_listing(const fs::path& dir) {
  std::set<std::string> s;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) s.insert(e.path().filename().string());
  return s;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

fs::path configs_dir() {
  const char* src = std::getenv("PKMLAB_SOURCE_DIR");
  return fs::path(src ? src : PKMLAB_SOURCE_DIR_DEFAULT) / "experiments" / "configs";
}

struct Accepted {
  Reader reader;
  std::string name, what, text;
};

// One short closed loop of an accepted configuration (t_end and the forced response shortened).
void run_short(const Accepted& a) {
  const TomlTable root = TomlTable::parse(a.text, a.name);
  SimulationConfig cfg = read_simulation_config(root);
  cfg.sim.t_end = std::min(cfg.sim.t_end, 0.05);
  cfg.forced_lead_s = std::min(cfg.forced_lead_s, 0.05);
  cfg.sim.integrator.max_step = std::min(cfg.sim.integrator.max_step, cfg.sim.t_end);
  const Scenario sc(cfg);
  TomlTable sec = root.sub("controller");
  if (!sec.present()) {
    const toml::node* all = root.node("controllers");
    ASSERT_NE(all, nullptr);
    std::string first;
    for (const auto& [k, v] : *all->as_table()) {
      first = std::string(k.str());
      break;
    }
    sec = root.sub("controllers").sub(first);
  }
  const auto controller = sc.controller(sec, read_uncertainty_factor(root));
  ClosedLoopSimulator sim;
  const TrackingOutcome o = sc.track(sim, *controller);
  if (!o.ok()) std::printf("  (closed loop failed: %s)\n", o.failure_message().c_str());
}

TEST(ConfigProperty, MutatedShippedConfigurationsAreAcceptedOrRefusedNamingTheKey) {
  const fs::path dir = configs_dir();
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 10u) << dir;
  // Everything runs in an empty scratch directory, which must stay empty: a relative path
  // written by mistake lands there.
  const fs::path home = fs::current_path();
  const fs::path scratch =
      fs::temp_directory_path() / ("pkmlab_config_property_" + std::to_string(::getpid()));
  fs::create_directories(scratch);
  fs::current_path(scratch);
  struct Restore {
    fs::path home, scratch;
    ~Restore() {
      std::error_code ec;
      fs::current_path(home, ec);
      fs::remove_all(scratch, ec);
    }
  } restore{home, scratch};
  const std::set<std::string> cwd_before = directory_listing(scratch);
  ASSERT_TRUE(cwd_before.empty());

  constexpr int kPerFile = 170;
  int total = 0, accepted = 0, refused = 0, governed = 0;
  std::vector<std::string> violations;
  std::vector<Accepted> sample_pool;
  std::map<std::string, std::pair<int, int>> tally;  // mutation kind: (count, refused)
  const bool verbose = std::getenv("PKMLAB_CONFIG_PROPERTY_VERBOSE") != nullptr;
  for (std::size_t fi = 0; fi < files.size(); ++fi) {
    const std::string name = files[fi].filename().string();
    const Reader reader = reader_of(files[fi].stem().string());
    const std::string text = read_text(files[fi]);
    // The shipped file itself is accepted.
    ASSERT_NO_THROW(validate(reader, text, name)) << name;
    toml::table doc;
#if TOML_EXCEPTIONS
    doc = toml::parse(text, name);
#else
    doc = std::move(toml::parse(text, name)).table();
#endif
    std::vector<Leaf> leaves;
    std::vector<Path> tables;
    Path prefix;
    collect(doc, prefix, leaves, tables);
    if (reader == Reader::Common) {  // the sections the shared readers cover
      auto outside = [](const Path& p) { return p.empty() || !kCommonSections.count(p[0]); };
      leaves.erase(std::remove_if(leaves.begin(), leaves.end(),
                                  [&](const Leaf& l) { return outside(l.path); }),
                   leaves.end());
      tables.erase(std::remove_if(tables.begin(), tables.end(), outside), tables.end());
    }
    if (leaves.empty()) {  // nothing but the study's own sections (identify.toml)
      std::printf("%s: no section the shared readers cover: skipped\n", name.c_str());
      continue;
    }
    Stream r(fi + 1);
    for (int i = 0; i < kPerFile; ++i) {
      const Mutation m = mutate(doc, leaves, tables, r);
      const std::string label = name + " #" + std::to_string(i) + ": " + join(m.key) + " " + m.what;
      ++total;
      const std::string kind = m.what.rfind("duplicate", 0) == 0  ? "duplicate"
                               : m.what.rfind("repeated", 0) == 0 ? "repeated entry"
                               : m.what.rfind("element", 0) == 0
                                   ? "element " + m.what.substr(m.what.find('='))
                                   : m.what;
      ++tally[kind].first;
      try {
        validate(reader, m.text, name);
        ++accepted;
        if (verbose) std::printf("accepted: %s\n", label.c_str());
        sample_pool.push_back({reader, name, label, m.text});
      } catch (const Error& e) {
        ++refused;
        ++tally[kind].second;
        if (verbose) std::printf("refused: %s: %s\n", label.c_str(), e.what());
        if (names_key(e.what(), m.key)) continue;
        if (kSelectors.count(join(m.key)) && names_some_field(e)) {
          ++governed;
          std::printf("refused at a governed key: %s: %s\n", label.c_str(), e.what());
          continue;
        }
        violations.push_back(label + ": message does not name the key: " + e.what());
      } catch (const std::exception& e) {
        violations.push_back(label + ": not a pkmlab::Error: " + e.what());
      } catch (...) {
        violations.push_back(label + ": an exception of unknown type");
      }
    }
  }
  std::printf(
      "%d mutations of %zu files: %d accepted, %d refused (%d of them at a key the mutated "
      "selector governs), %zu violations\n",
      total, files.size(), accepted, refused, governed, violations.size());
  for (const auto& [kind, n] : tally)
    std::printf("  %-22s %5d mutations, %5d refused\n", kind.c_str(), n.first, n.second);
  for (std::size_t i = 0; i < violations.size() && i < 40; ++i) ADD_FAILURE() << violations[i];
  EXPECT_TRUE(violations.empty()) << violations.size() << " violations";
  EXPECT_EQ(directory_listing(scratch), cwd_before) << "a file was left behind";

  // A seeded sample of accepted mutations of configurations that run a closed loop.
  std::vector<const Accepted*> runnable;
  for (const Accepted& a : sample_pool)
    if (a.reader == Reader::Simulate || a.reader == Reader::Table2 || a.reader == Reader::WControl)
      runnable.push_back(&a);
  ASSERT_GE(runnable.size(), 5u);
  Stream r(99);
  for (int i = 0; i < 5; ++i) {
    const Accepted& a = *runnable[r.below(runnable.size())];
    SCOPED_TRACE(a.what);
    std::printf("end to end: %s\n", a.what.c_str());
    try {
      run_short(a);
    } catch (const Error& e) {
      std::printf("  (refused: %s)\n", e.what());
    } catch (const std::exception& e) {
      ADD_FAILURE() << a.what << ": not a pkmlab::Error: " << e.what();
    }
  }
  EXPECT_EQ(directory_listing(scratch), cwd_before) << "a file was left behind";
}

}  // namespace
}  // namespace pkmlab

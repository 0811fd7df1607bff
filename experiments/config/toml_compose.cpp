// Configurations that compose: TomlTable::load and `extends` (toml.hpp), the schema version.
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "experiments/config/toml.hpp"
#include "experiments/config/toml_detail.hpp"
#include "experiments/io/guard.hpp"

namespace pkmlab {

const std::string& shipped_configs_dir();

namespace {

namespace fs = std::filesystem;

ConfigError error_at(const toml::node& n, const std::string& file, const std::string& field,
                     const std::string& reason) {
  return ConfigError(file, static_cast<std::uint32_t>(n.source().begin.line),
                     static_cast<std::uint32_t>(n.source().begin.column), field,
                     TomlTable::describe(n), reason);
}

// `schema` of one file, if it has one: the format's version this pkmlab reads.
void check_schema(const toml::table& t, const std::string& file) {
  const toml::node* n = t.get("schema");
  if (n == nullptr) return;
  const auto* v = n->as_integer();
  if (v == nullptr || v->get() != TomlTable::kConfigSchema)
    throw error_at(*n, file, "schema",
                   "this pkmlab reads configurations of schema " +
                       std::to_string(TomlTable::kConfigSchema) +
                       " (an integer; see the README's migration note)");
}

// Moves every key of `base` that `into` lacks into it; tables both have are merged key by key.
// Moved nodes keep their file and line (toml++ keeps a node's source when it is moved).
void merge_under(toml::table& into, toml::table& base) {
  for (auto&& [k, v] : base) {
    toml::node* mine = into.get(k.str());
    if (mine == nullptr) {
      into.insert(k, std::move(v));
    } else if (mine->is_table() && v.is_table()) {
      merge_under(*mine->as_table(), *v.as_table());
    }
  }
}

// TOML text of a merged document, numbers in their shortest round-trip form (as the messages
// write them): a key's value on its line, tables under their [dotted.header] after the values.
bool bare_key(std::string_view k) {
  return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}
std::string key_text(std::string_view k) {
  if (bare_key(k)) return std::string(k);
  return TomlTable::describe(toml::value<std::string>(std::string(k)));
}
void write_value(std::ostream& os, const toml::node& n) {
  if (const toml::array* a = n.as_array()) {
    os << "[";
    for (std::size_t i = 0; i < a->size(); ++i) {
      os << (i ? ", " : "");
      write_value(os, *a->get(i));
    }
    os << "]";
  } else if (const toml::table* t = n.as_table()) {
    os << "{";
    bool first = true;
    for (auto&& [k, v] : *t) {
      os << (first ? " " : ", ") << key_text(k.str()) << " = ";
      write_value(os, v);
      first = false;
    }
    os << (first ? "}" : " }");
  } else {
    std::string text = TomlTable::describe(n);
    // A float keeps a float's form (150.0, not 150), so that it reads back as a float.
    if (n.is_floating_point() && text.find_first_of(".eEn") == std::string::npos) text += ".0";
    os << text;
  }
}
void write_table(std::ostream& os, const toml::table& t, const std::string& prefix) {
  for (auto&& [k, v] : t)
    if (!v.is_table()) {
      os << key_text(k.str()) << " = ";
      write_value(os, v);
      os << "\n";
    }
  for (auto&& [k, v] : t)
    if (const toml::table* sub = v.as_table()) {
      const std::string name =
          prefix.empty() ? key_text(k.str()) : prefix + "." + key_text(k.str());
      // A header only where the table holds a value of its own (or nothing at all).
      const bool own = sub->empty() || std::any_of(sub->begin(), sub->end(),
                                                   [](auto&& kv) { return !kv.second.is_table(); });
      if (own) os << "\n[" << name << "]\n";
      write_table(os, *sub, name);
    }
}

// The identity of a file for the cycle check: its canonical path, or (where that cannot be
// resolved) its absolute, normalised one.
std::string canonical_key(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  if (!ec) return c.string();
  return fs::absolute(p, ec).lexically_normal().string();
}

// At most this many files in one configuration's chain, whatever its shape (a list may name a
// base once; bases shared by several bases are read again, up to this bound).
constexpr std::size_t kMaxChainFiles = 64;

struct Composer {
  std::vector<TomlTable::File> files;
  std::vector<std::string> chain;  // the files being composed, outermost first (for cycles)

  // The document of `path` (its text as read) with its bases merged under it.
  toml::table compose(const std::string& path, const std::string& text) {
    toml::table own = toml_detail::parse_table(text, path);
    check_schema(own, path);
    toml::table merged;
    if (const toml::node* ext = own.get("extends")) {
      std::vector<const toml::node*> names;
      if (ext->is_string()) {
        names.push_back(ext);
      } else if (const toml::array* a = ext->as_array(); a && !a->empty()) {
        for (const toml::node& e : *a) names.push_back(&e);
      }
      if (names.empty())
        throw error_at(*ext, path, "extends", "expected a file name or a non-empty list of them");
      for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string field =
            ext->is_string() ? std::string("extends") : "extends[" + std::to_string(i) + "]";
        const toml::node& n = *names[i];
        if (!n.is_string()) throw error_at(n, path, field, "expected a file name (a string)");
        for (std::size_t j = 0; j < i; ++j)
          if (names[j]->is_string() && names[j]->as_string()->get() == n.as_string()->get())
            throw error_at(n, path, field,
                           "given twice (also as extends[" + std::to_string(j) + "])");
        toml::table base = compose_base(n, field, path, n.as_string()->get());
        merge_under(base, merged);  // a later base over the earlier ones
        merged = std::move(base);
      }
      own.erase("extends");
    }
    merge_under(own, merged);
    files.push_back({path, text});
    return own;
  }

  toml::table compose_base(const toml::node& n, const std::string& field, const std::string& from,
                           const std::string& name) {
    // Relative to the extending file; failing that, to pkmlab's own configurations (a shipped
    // file copied elsewhere keeps its parts).
    fs::path p =
        fs::path(name).is_absolute() ? fs::path(name) : fs::path(from).parent_path() / name;
    std::error_code exists_ec;
    if (!fs::path(name).is_absolute() && !fs::exists(fs::symlink_status(p, exists_ec)) &&
        !shipped_configs_dir().empty() &&
        fs::exists(fs::symlink_status(fs::path(shipped_configs_dir()) / name, exists_ec)))
      p = fs::path(shipped_configs_dir()) / name;
    const std::string resolved = p.lexically_normal().string();
    const std::string key = canonical_key(p);
    for (const std::string& c : chain)
      if (c == key) {
        std::string cycle;
        for (const std::string& f : chain) cycle += f + " -> ";
        throw error_at(n, from, field, "a cycle of extends: " + cycle + resolved);
      }
    if (files.size() + chain.size() > kMaxChainFiles)
      throw error_at(
          n, from, field,
          "the configuration's chain exceeds " + std::to_string(kMaxChainFiles) + " files");
    if (chain.size() > static_cast<std::size_t>(TomlTable::kMaxExtendsDepth))
      throw error_at(
          n, from, field,
          "extends nests deeper than " + std::to_string(TomlTable::kMaxExtendsDepth) + " files");
    std::optional<std::string> text;
    try {
      text = read_input_file_if_present(resolved, kMaxConfigBytes, "configuration file");
    } catch (const Error& e) {
      throw error_at(n, from, field, e.what());
    }
    if (!text)
      throw error_at(
          n, from, field,
          "cannot open '" + resolved + "': no such file" +
              (shipped_configs_dir().empty() || fs::path(name).is_absolute()
                   ? std::string()
                   : " (nor in pkmlab's configurations, " + shipped_configs_dir() + ")"));
    chain.push_back(key);
    toml::table t = compose(resolved, *text);
    chain.pop_back();
    return t;
  }
};

}  // namespace

// The folder of pkmlab's shipped configurations: an installed program's
// <prefix>/share/pkmlab/configs (beside its bin/), else the source tree's experiments/configs.
const std::string& shipped_configs_dir() {
  static const std::string dir = [] {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      const fs::path installed = exe.parent_path().parent_path() / "share" / "pkmlab" / "configs";
      if (fs::is_directory(installed, ec)) return installed.string();
    }
#ifdef PKMLAB_CONFIGS_DIR
    return std::string(PKMLAB_CONFIGS_DIR);
#else
    return std::string();
#endif
  }();
  return dir;
}

TomlTable TomlTable::compose(std::shared_ptr<Document> doc) {
  if (!doc->root.contains("extends")) return from_document(std::move(doc));
  Composer c;
  c.chain.push_back(canonical_key(doc->file));
  const std::string text = doc->text;
  doc->root = c.compose(doc->file, text);
  doc->files = std::move(c.files);
  std::ostringstream merged;
  write_table(merged, doc->root, "");
  doc->text = merged.str();
  return from_document(std::move(doc));
}

TomlTable TomlTable::load(const std::string& path) {
  // A regular file of at most kMaxConfigBytes (a FIFO or /dev/zero is refused before reading);
  // registered as an input, so that a run never writes over its own configuration.
  std::optional<std::string> text;
  try {
    text = read_input_file_if_present(path, kMaxConfigBytes, "configuration file");
  } catch (const Error& e) {
    throw ConfigError::general(path, 0, 0, e.what());
  }
  if (!text)
    throw ConfigError::general(path, 0, 0,
                               std::string("cannot open config file: ") + std::strerror(ENOENT));
  return parse(*text, path);
}

TomlTable TomlTable::from_document(std::shared_ptr<Document> doc) {
  check_schema(doc->root, doc->file);
  if (const toml::node* s = doc->root.get("schema")) doc->read.insert(s);
  const toml::table* root = &doc->root;
  return TomlTable(std::move(doc), root, {});
}

const std::string& TomlTable::file_of(const toml::node& n) const {
  const auto& p = n.source().path;
  return p && !p->empty() ? *p : doc_->file;
}

const std::vector<TomlTable::File>& TomlTable::files() const { return doc_->files; }

RunInfo run_info(const std::string& command, const std::string& config_file, const TomlTable& root,
                 std::optional<std::uint64_t> seed) {
  RunInfo r{command, config_file, std::string(root.source_text()), seed, {}};
  if (root.files().size() > 1)
    for (const TomlTable::File& f : root.files()) r.config_files.emplace_back(f.path, f.text);
  return r;
}

}  // namespace pkmlab

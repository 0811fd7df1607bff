#include "experiments/config/machine.hpp"

#include <filesystem>

#include "core/machines/registry.hpp"

namespace pkmlab {

namespace {

// The reason part of ParameterError's message ("invalid parameter 'F' = V: REASON").
std::string reason_of(const ParameterError& e) {
  const std::string what = e.what();
  const std::string prefix =
      "invalid parameter '" + e.field() + "' = " + ParameterError::format_value(e.value()) + ": ";
  if (what.rfind(prefix, 0) == 0) return what.substr(prefix.size());
  return what;
}

// One parameter of the machine's specs from its section ("section.key").
double read_parameter(const TomlTable& root, const ParameterSpec& spec) {
  const auto dot = spec.name.find('.');
  const TomlTable sec = root.sub(spec.name.substr(0, dot));
  const std::string key = spec.name.substr(dot + 1);
  if (spec.kind == ParameterKind::Choice) {
    const std::vector<std::string_view> allowed(spec.choices.begin(), spec.choices.end());
    const std::string word =
        sec.choice(key, allowed, spec.choices.at(static_cast<std::size_t>(spec.default_value)));
    for (std::size_t i = 0; i < spec.choices.size(); ++i)
      if (spec.choices[i] == word) return static_cast<double>(i);
  }
  if (!spec.derived_keyword.empty()) {
    if (sec.is_string(key)) {
      sec.choice(key, {std::string_view(spec.derived_keyword)});
      return spec.default_value;
    }
    if (const toml::node* n = sec.node(key)) {
      if (!n->is_number())
        throw sec.error(key, "expected \"" + spec.derived_keyword + "\" or a number (" + spec.unit +
                                 "), got " + toml_type_name(*n));
      return sec.number(key);
    }
    return spec.default_value;
  }
  return sec.number(key, spec.default_value);
}

MachineConfig read_machine_sections(const TomlTable& root, ParameterSet& values) {
  MachineConfig cfg;
  cfg.source_file = root.file();
  const TomlTable m = root.sub("machine");
  cfg.type = machine_type_of(root);
  const MachineType* type = nullptr;
  try {
    type = &machine_type(cfg.type);
  } catch (const Error& e) {
    throw m.error("type", e.what());
  }
  values = ParameterSet(type->parameters());
  for (std::size_t i = 0; i < values.size(); ++i)
    values.set(i, read_parameter(root, values.specs()[i]));
  return cfg;
}

// Physical validation (building the machine), a ParameterError reported at the field of the file
// that it concerns.
void build_machine(const TomlTable& root, MachineConfig& cfg, const ParameterSet& values) {
  try {
    cfg.machine = machine_type(cfg.type).make(values);
  } catch (const ParameterError& e) {
    // A rule between two fields is reported at the one the user wrote.
    const bool other =
        !e.related_field().empty() && !root.has_path(e.field()) && root.has_path(e.related_field());
    const std::string& field = other ? e.related_field() : e.field();
    const double value = other ? e.related_value() : e.value();
    throw root.error_at_path(field, shortest_number(value) + " (default)", reason_of(e));
  }
}

// Unknown keys are reported before physical validity: a misspelt key is the likelier cause.
MachineConfig read_whole_file(const TomlTable& root) {
  ParameterSet values;
  MachineConfig cfg = read_machine_sections(root, values);
  root.finish();
  build_machine(root, cfg, values);
  return cfg;
}

}  // namespace

MachineConfig read_machine_config(const TomlTable& root) {
  ParameterSet values;
  MachineConfig cfg = read_machine_sections(root, values);
  build_machine(root, cfg, values);
  return cfg;
}

MachineConfig load_machine_config(const std::string& path) {
  return read_whole_file(TomlTable::load(path));
}

MachineConfig parse_machine_config(std::string_view toml_text, const std::string& name) {
  return read_whole_file(TomlTable::parse(toml_text, name));
}

std::string machine_type_of(const TomlTable& root) {
  return root.sub("machine").string("type", "prc3");
}

std::string default_output(const std::string& given, const std::string& machine_type,
                           std::string_view leaf) {
  if (!given.empty()) return given;
  const std::filesystem::path folder = std::filesystem::path("results") / machine_type;
  return (leaf.empty() ? folder : folder / leaf).string();
}

std::optional<std::string> machine_type_of_config(std::string_view toml_text) {
  try {
    return machine_type_of(TomlTable::parse(toml_text, "run.json"));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::optional<std::string> machine_type_of_run(const nlohmann::json& run) {
  if (!run.is_object() || !run.contains("config") || !run.at("config").is_object() ||
      !run.at("config").contains("text") || !run.at("config").at("text").is_string())
    return std::nullopt;
  return machine_type_of_config(run.at("config").at("text").get<std::string>());
}

}  // namespace pkmlab

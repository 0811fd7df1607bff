// REPORT.md sections: one function per experiment, each reading its own result files under the
// results directory and writing nothing when they are absent. cmd_report.cpp lists them.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>

#include <nlohmann/json.hpp>

namespace pkmlab::report {

// Parses a JSON result file; nullopt when absent, pkmlab::Error when malformed.
std::optional<nlohmann::json> read_json(const std::filesystem::path& p);
// Reads a text file whole; nullopt when absent.
std::optional<std::string> read_text(const std::filesystem::path& p);

void model_validation(std::ostream& md, const std::filesystem::path& results);
void table2(std::ostream& md, const std::filesystem::path& results);

}  // namespace pkmlab::report

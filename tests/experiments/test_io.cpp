// Result files: atomic writes, round-trip CSV, run.json.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/io/files.hpp"
#include "tests/support/expect.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards (tests/support/files.hpp).
class IoTest : public testing::TempDirTest {
 protected:
  IoTest() : TempDirTest("io") {}

  std::vector<std::string> entries(const fs::path& d) const { return testing::entries_below(d); }

  static std::string slurp(const std::string& p) { return testing::slurp(p); }

  const fs::path& dir_ = tmp_.path();
};

TEST_F(IoTest, AtomicFileCommitWritesExactlyTheContent) {
  std::string content = "line 1\nno newline at end, bytes \x01\x02 and ";
  content += std::string(200000, 'x');  // larger than the internal buffer
  content.push_back('\0');
  content += "end";
  const std::string p = path("out.txt");
  {
    AtomicFile f(p);
    f.stream() << content;
    EXPECT_FALSE(fs::exists(p)) << "visible before commit";
    EXPECT_TRUE(fs::exists(f.temp_path()));
    // "<path>.tmp.<host>.<pid>.<n>": a new name each time, the writer's pid in it.
    EXPECT_EQ(f.temp_path().rfind(p + ".tmp.", 0), 0u) << f.temp_path();
    EXPECT_NE(f.temp_path().find("." + std::to_string(::getpid()) + "."), std::string::npos);
    f.commit();
    EXPECT_THROW(f.commit(), Error);
  }
  EXPECT_EQ(slurp(p), content);
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"out.txt"});
}

TEST_F(IoTest, AtomicFileReplacesOnlyOnCommit) {
  const std::string p = path("r.txt");
  write_text_atomic(p, "old\n");
  {
    AtomicFile f(p);
    f.stream() << "new\n";
    f.stream().flush();
    EXPECT_EQ(slurp(p), "old\n");
    f.commit();
  }
  EXPECT_EQ(slurp(p), "new\n");
}

TEST_F(IoTest, ExceptionBeforeCommitLeavesNothing) {
  const std::string p = path("sub/dir/never.csv");
  try {
    AtomicFile f(p);
    f.stream() << "half a result,";
    f.stream().flush();
    throw std::runtime_error("simulation failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(p));
  // The parent directories were created; neither the file nor its temporary remains.
  EXPECT_EQ(entries(dir_), (std::vector<std::string>{"sub", "sub/dir"}));
}

TEST_F(IoTest, AtomicFileErrorsNameThePath) {
  write_text_atomic(path("plain"), "a file, not a directory");
  const std::string p = path("plain/x.txt");
  try {
    AtomicFile f(p);
    FAIL() << "opened a file under a regular file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
  // Renaming over a directory fails at commit, and leaves no temporary.
  fs::create_directories(path("adir"));
  try {
    AtomicFile f(path("adir"));
    f.stream() << "x";
    f.commit();
    FAIL() << "renamed over a directory";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path("adir")), std::string::npos) << e.what();
  }
  EXPECT_EQ(entries(dir_), (std::vector<std::string>{"adir", "plain"}));
}

TEST(CsvWriter, DoublesRoundTrip) {
  std::mt19937_64 rng(20090630);
  std::vector<double> values = {0.0,
                                -0.0,
                                1.0,
                                0.1,
                                -25.46,
                                1e-300,
                                std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::min(),
                                std::numeric_limits<double>::max(),
                                -std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::epsilon()};
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  while (values.size() < 3000) {
    values.push_back(uni(rng));
    const double bits = std::bit_cast<double>(rng());  // any finite bit pattern
    if (std::isfinite(bits)) values.push_back(bits);
  }
  values.resize(3000);

  std::ostringstream os;
  CsvWriter csv(os);
  csv.header({"a", "b", "c"});
  for (std::size_t i = 0; i < values.size(); i += 3)
    csv.row({values[i], values[i + 1], values[i + 2]});
  EXPECT_EQ(csv.rows(), 1000u);

  std::istringstream in(os.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "a,b,c");
  std::size_t k = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) {
      ASSERT_LT(k, values.size());
      const double back = std::strtod(cell.c_str(), nullptr);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(values[k]))
          << cell << " vs " << values[k];
      ++k;
    }
  }
  EXPECT_EQ(k, values.size());
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(-0.0), "-0");
}

TEST(CsvWriter, NonFiniteThrowsNamingColumnAndRow) {
  std::ostringstream os;
  CsvWriter csv(os);
  csv.header({"t", "e_max", "f1"});
  csv.row({0.0, 1e-5, -25.46});
  const std::string before = os.str();
  testing::expect_parts(testing::what_thrown<Error>(
                            [&] {
                              csv.row({0.001, std::nan(""), -25.4});
                            },
                            "NaN accepted"),
                        {"'e_max'", "row 2", "nan"});
  EXPECT_EQ(os.str(), before) << "part of a refused row was written";
  EXPECT_THROW(csv.row({1.0, std::numeric_limits<double>::infinity(), 0.0}), Error);
  EXPECT_THROW(csv.row({1.0, 2.0}), Error);  // wrong width
  EXPECT_THROW(format_double(std::nan("")), Error);
}

TEST(CsvWriter, OptionalCellsAndQuoting) {
  std::ostringstream os;
  CsvWriter csv(os);
  csv.header({"w", "error, %", "say \"hi\""});
  csv.row(std::vector<std::optional<double>>{0.5, std::nullopt, 2.0});
  EXPECT_THROW(csv.row(std::vector<std::optional<double>>{std::nan(""), 1.0, 2.0}), Error);
  EXPECT_EQ(os.str(), "w,\"error, %\",\"say \"\"hi\"\"\"\n0.5,,2\n");
  EXPECT_THROW(csv.header({"again"}), Error);
}

TEST_F(IoTest, JsonWrittenAtomicallyParsesBack) {
  const nlohmann::json j = {{"e_max", 1.2345678901234567e-5},
                            {"runs", 200},
                            {"name", "RIDC"},
                            {"list", {1.5, -0.0, 3}},
                            {"nested", {{"ok", true}}}};
  const std::string p = path("res/summary.json");
  write_json_atomic(p, j);
  const std::string text = slurp(p);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text, j.dump(2) + "\n");
  EXPECT_EQ(nlohmann::json::parse(text), j);
  EXPECT_EQ(nlohmann::json::parse(text)["e_max"].get<double>(), 1.2345678901234567e-5);

  const nlohmann::json bad = {{"a", {{"b", {1.0, std::nan("")}}}}};
  try {
    write_json_atomic(path("bad.json"), bad);
    FAIL() << "NaN written to JSON";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/a/b/1"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path("bad.json")));
}

TEST_F(IoTest, RunInfo) {
  const char* argv[] = {"pkm_run", "--config", "my file.toml", "--seed=7"};
  RunInfo info;
  info.command = command_line(4, argv);
  EXPECT_EQ(info.command, "pkm_run --config 'my file.toml' --seed=7");
  info.config_file = "my file.toml";
  info.config_text = "[model]\nmass_factor_w = 0.58\n";
  info.seed = 18446744073709551615ull;
  write_run_info(path("run1"), info, {{"study", "w_sweep"}, {"points", 101}});

  const nlohmann::json j = nlohmann::json::parse(slurp(path("run1/run.json")));
  EXPECT_EQ(j["pkmlab_version"], pkmlab_version());
  EXPECT_EQ(j["command"], info.command);
  EXPECT_EQ(j["config"]["file"], "my file.toml");
  EXPECT_EQ(j["config"]["text"], info.config_text);
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), 18446744073709551615ull);
  EXPECT_EQ(j["study"], "w_sweep");
  EXPECT_EQ(j["points"], 101);
  EXPECT_FALSE(j.contains("started_utc"));
  EXPECT_NE(std::string(pkmlab_version()), "");

  // Byte-reproducible: the same run writes the same bytes.
  write_run_info(path("run2"), info, {{"study", "w_sweep"}, {"points", 101}});
  EXPECT_EQ(slurp(path("run1/run.json")), slurp(path("run2/run.json")));

  EXPECT_THROW(write_run_info(path("run3"), info, {{"command", "clash"}}), Error);
  EXPECT_THROW(write_run_info(path("run3"), info, nlohmann::json::array({1, 2})), Error);
  RunInfo no_seed;
  write_run_info(path("run4"), no_seed, nullptr);
  EXPECT_FALSE(nlohmann::json::parse(slurp(path("run4/run.json"))).contains("seed"));
}

}  // namespace
}  // namespace pkmlab

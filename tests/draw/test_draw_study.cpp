// `pkmlab draw`'s study (experiments/studies/draw.hpp): the files it writes, read back by their
// formats (PNG size from the IHDR chunk, the PDF signature, one GIF graphic-control block per
// frame), run.json's parameters against the machine's, and a refused pose that writes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "experiments/config/machine.hpp"
#include "experiments/studies/draw.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

namespace fs = std::filesystem;
using testing::slurp;
using testing::source_dir;
using testing::TempDir;

std::uint32_t be32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(s[at + k]);
  return v;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

DrawRequest request(const std::string& config, const std::string& out) {
  DrawRequest r;
  r.config_file = (fs::path(source_dir()) / "experiments" / "configs" / config).string();
  r.machine = load_machine_config(r.config_file);
  r.out_dir = out;
  r.frames = 6;
  return r;
}

TEST(DrawStudy, PoseAndAnimationForEveryShippedMachine) {
  for (const char* config : {"paper.toml", "delta.toml"}) {
    TempDir dir("draw");
    DrawRequest r = request(config, dir.path().string());
    r.trajectory = true;
    const std::vector<std::string> files = draw_machine(r, "test");
    const std::string type = r.machine.machine->type();
    const std::string png = slurp(dir.file(type + "_home.png"));
    ASSERT_GT(png.size(), 24u) << config;
    EXPECT_EQ(png.substr(1, 3), "PNG");
    EXPECT_EQ(be32(png, 16), 900u);  // IHDR width, height
    EXPECT_EQ(be32(png, 20), 800u);
    EXPECT_EQ(slurp(dir.file(type + "_home.pdf")).substr(0, 4), "%PDF");
    const std::string gif = slurp(dir.file(type + "_trajectory.gif"));
    EXPECT_EQ(gif.substr(0, 6), "GIF89a");
    EXPECT_EQ(count(gif, std::string("\x21\xF9\x04", 3)), 6u) << "one frame per pose";
    const auto run = nlohmann::json::parse(slurp(dir.file("run.json")));
    EXPECT_EQ(run.at("machine"), type);
    const ParameterSet& p = r.machine.machine->parameters();
    ASSERT_EQ(run.at("parameters").size(), p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto& j = run.at("parameters").at(i);
      EXPECT_EQ(j.at("name"), p.specs()[i].name);
      if (p.specs()[i].kind != ParameterKind::Choice) {
        EXPECT_EQ(j.at("value").get<double>(), p.at(i));
      }
    }
    EXPECT_EQ(files.size(), 4u);
    for (const std::string& f : files) EXPECT_TRUE(fs::exists(f)) << f;
  }
}

TEST(DrawStudy, UnreachablePointIsRefusedAndNothingIsWritten) {
  TempDir dir("draw_bad");
  DrawRequest r = request("paper.toml", (dir.path() / "out").string());
  r.point = Vec3(0.0, 2.0, 0.0);
  try {
    draw_machine(r, "test");
    FAIL() << "no error";
  } catch (const KinematicsError& e) {
    EXPECT_NE(std::string(e.what()).find("unreachable"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "prc3_pose.png"));
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "run.json"));
}

}  // namespace
}  // namespace pkmlab

// Configurations that compose (TomlTable::load with `extends`, experiments/config/toml.hpp):
// values merged by hand-written expectations, messages that name the file a key came from, the
// reader's checks on every file of the chain, cycles, depth, the schema version, and the chain
// recorded for run.json.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "experiments/config/toml.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

using testing::TempDir;

void write(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

// "c<k>.toml", and the text of a file that extends the next one.
std::string chain_name(int k) { return std::string("c").append(std::to_string(k)).append(".toml"); }

// The message of the ConfigError `f` throws ("" if it throws none).
template <class F>
std::string config_error(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError";
  return "";
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// run<k>.toml extends base<k>.toml (text `base`) and sets [simulation] t_end = 1.0: after
// t_end is read, finish() refuses the chain with a message naming base<k>.toml at `at` (":<line>:")
// and containing `what`.
void expect_unknown_in_base(const TempDir& d, const std::string& k, const std::string& base,
                            const std::string& at, const std::string& what) {
  const std::string base_file = d.file("base" + k + ".toml"),
                    run_file = d.file("run" + k + ".toml");
  write(base_file, base);
  write(run_file, "extends = \"base" + k + ".toml\"\n[simulation]\nt_end = 1.0\n");
  const TomlTable r = TomlTable::load(run_file);
  (void)r.sub("simulation").number("t_end");
  const std::string m = config_error([&] { r.finish(); });
  EXPECT_TRUE(has(m, base_file + at)) << m;
  EXPECT_TRUE(has(m, what)) << m;
}

TEST(ConfigCompose, TheFileOverridesItsBaseKeyByKeyAndTablesMerge) {
  TempDir d("compose");
  write(d.file("base.toml"),
        "[simulation]\nrtol = 1e-8\nt_end = 2.0\n\n[controllers.pbrc]\ntype = \"pbrc\"\nK = "
        "150.0\nLambda = 200.0\n\n[table2]\nrows = [\"pbrc\", \"idc\"]\n");
  write(d.file("sub/run.toml"),
        "extends = \"../base.toml\"\n\n[simulation]\nt_end = 1.0\n\n[controllers.pbrc]\nK = "
        "60.0\n\n[table2]\nrows = [\"pbrc\"]\n");
  const TomlTable root = TomlTable::load(d.file("sub/run.toml"));
  const TomlTable sim = root.sub("simulation");
  EXPECT_EQ(sim.number("rtol"), 1e-8);  // the base's
  EXPECT_EQ(sim.number("t_end"), 1.0);  // the file's
  const TomlTable pbrc = root.sub("controllers").sub("pbrc");
  EXPECT_EQ(pbrc.string("type"), "pbrc");
  EXPECT_EQ(pbrc.number("K"), 60.0);
  EXPECT_EQ(pbrc.number("Lambda"), 200.0);
  EXPECT_EQ(root.sub("table2").string_list("rows"), std::vector<std::string>{"pbrc"});  // whole
  EXPECT_NO_THROW(root.finish());
  // The chain, bases first, each with its text; the merged document reads back the same.
  ASSERT_EQ(root.files().size(), 2u);
  EXPECT_EQ(root.files()[0].path, (d.path() / "base.toml").string());
  EXPECT_EQ(root.files()[1].path, d.file("sub/run.toml"));
  EXPECT_EQ(root.files()[0].text, testing::slurp(d.file("base.toml")));
  const TomlTable again = TomlTable::parse(root.source_text(), "merged");
  EXPECT_EQ(again.sub("controllers").sub("pbrc").number("K"), 60.0);
  EXPECT_EQ(again.sub("simulation").number("rtol"), 1e-8);
  EXPECT_FALSE(again.contains("extends"));
  const RunInfo info = run_info("cmd", d.file("sub/run.toml"), root);
  EXPECT_EQ(info.config_files.size(), 2u);
  EXPECT_EQ(info.config_text, std::string(root.source_text()));
}

TEST(ConfigCompose, LaterBasesOverrideEarlierOnesAndBasesNest) {
  TempDir d("compose");
  write(d.file("a.toml"), "[s]\nx = 1\ny = 1\nz = 1\n");
  write(d.file("b.toml"), "extends = \"a.toml\"\n[s]\ny = 2\n");
  write(d.file("c.toml"), "[s]\nz = 3\n");
  write(d.file("run.toml"), "extends = [\"b.toml\", \"c.toml\"]\n[s]\nw = 4\n");
  const TomlTable s = TomlTable::load(d.file("run.toml")).sub("s");
  EXPECT_EQ(s.integer("x"), 1);
  EXPECT_EQ(s.integer("y"), 2);
  EXPECT_EQ(s.integer("z"), 3);
  EXPECT_EQ(s.integer("w"), 4);
  EXPECT_EQ(TomlTable::load(d.file("run.toml")).files().size(), 4u);
}

TEST(ConfigCompose, MessagesNameTheFileAndLineAKeyCameFrom) {
  TempDir d("compose");
  write(d.file("base.toml"),
        "[simulation]\n\nrtol = \"tight\"\n[controllers.a]\nk = 1\n[controllers.b]\nk = 2\n");
  write(d.file("run.toml"), "extends = \"base.toml\"\n[simulation]\nt_end = 1.0\n");
  const TomlTable root = TomlTable::load(d.file("run.toml"));
  const std::string m = config_error([&] { (void)root.sub("simulation").number("rtol"); });
  EXPECT_TRUE(has(m, d.file("base.toml") + ":3:")) << m;
  EXPECT_TRUE(has(m, "simulation.rtol")) << m;
  // A whole subsection of a base, of a section this command reads, is not unknown...
  (void)root.sub("simulation").number("t_end");
  (void)root.sub("controllers").sub("a").integer("k");
  EXPECT_NO_THROW(root.finish());
  // ... a top-level section nobody reads is (a misspelt header in a base),
  expect_unknown_in_base(d, "3", "[simulaton]\nt_end = 1.0\n", ":1:", "unknown key 'simulaton'");
  // ... but a key of a section it reads is, named in the base's file.
  expect_unknown_in_base(d, "2", "[simulation]\nrtl = 1e-9\n",
                         ":2:", "unknown key 'simulation.rtl'");
}

TEST(ConfigCompose, EveryFileOfTheChainGetsTheReadersChecks) {
  TempDir d("compose");
  write(d.file("run.toml"), "\nextends = \"missing.toml\"\n");
  std::string m = config_error([&] { (void)TomlTable::load(d.file("run.toml")); });
  EXPECT_TRUE(has(m, d.file("run.toml") + ":2:")) << m;
  EXPECT_TRUE(has(m, "field 'extends' = \"missing.toml\"")) << m;
  EXPECT_TRUE(has(m, "no such file")) << m;
  // Syntax, in the base's own file and line.
  write(d.file("bad.toml"), "[s]\nx = = 1\n");
  write(d.file("run.toml"), "extends = \"bad.toml\"\n");
  m = config_error([&] { (void)TomlTable::load(d.file("run.toml")); });
  EXPECT_TRUE(has(m, d.file("bad.toml") + ":2:")) << m;
  EXPECT_TRUE(has(m, "TOML syntax error")) << m;
  // Not a regular file: a folder, a FIFO; a link is followed as for the file itself? No: the
  // reader's rule for inputs is the same for every file of the chain.
  std::filesystem::create_directories(d.file("dir.toml"));
  write(d.file("run.toml"), "extends = \"dir.toml\"\n");
  m = config_error([&] { (void)TomlTable::load(d.file("run.toml")); });
  EXPECT_TRUE(has(m, "field 'extends'")) << m;
  ASSERT_EQ(::mkfifo(d.file("fifo.toml").c_str(), 0600), 0);
  write(d.file("run.toml"), "extends = [\"fifo.toml\"]\n");
  m = config_error([&] { (void)TomlTable::load(d.file("run.toml")); });
  EXPECT_TRUE(has(m, "field 'extends[0]'")) << m;
  // Larger than a configuration may be.
  std::ofstream(d.file("huge.toml")) << std::string(kMaxConfigBytes + 1, '#');
  write(d.file("run.toml"), "extends = \"huge.toml\"\n");
  m = config_error([&] { (void)TomlTable::load(d.file("run.toml")); });
  EXPECT_TRUE(has(m, "field 'extends'")) << m;
  // Of the wrong type.
  write(d.file("run.toml"), "extends = 3\n");
  m = config_error([&] { (void)TomlTable::load(d.file("run.toml")); });
  EXPECT_TRUE(has(m, "expected a file name")) << m;
  write(d.file("run.toml"), "extends = []\n");
  m = config_error([&] { (void)TomlTable::load(d.file("run.toml")); });
  EXPECT_TRUE(has(m, "expected a file name")) << m;
  // A base named twice in one list.
  write(d.file("ok.toml"), "x = 1\n");
  write(d.file("run.toml"), "extends = [\"ok.toml\", \"ok.toml\"]\n");
  m = config_error([&] { (void)TomlTable::load(d.file("run.toml")); });
  EXPECT_TRUE(has(m, "field 'extends[1]'")) << m;
  EXPECT_TRUE(has(m, "given twice")) << m;
}

TEST(ConfigCompose, CyclesAndDeepChainsAreRefused) {
  TempDir d("compose");
  write(d.file("a.toml"), "extends = \"b.toml\"\n");
  write(d.file("b.toml"), "extends = \"./a.toml\"\n");
  std::string m = config_error([&] { (void)TomlTable::load(d.file("a.toml")); });
  EXPECT_TRUE(has(m, "a cycle of extends")) << m;
  write(d.file("self.toml"), "extends = \"self.toml\"\n");
  m = config_error([&] { (void)TomlTable::load(d.file("self.toml")); });
  EXPECT_TRUE(has(m, "a cycle of extends")) << m;
  // A chain of kMaxExtendsDepth bases is read; one more is refused.
  for (int k = 0; k <= TomlTable::kMaxExtendsDepth + 1; ++k)
    write(d.file(chain_name(k)),
          std::string("extends = \"").append(chain_name(k + 1)).append("\"\n"));
  write(d.file(chain_name(TomlTable::kMaxExtendsDepth)), "x = 1\n");
  EXPECT_NO_THROW((void)TomlTable::load(d.file("c0.toml")));
  write(d.file(chain_name(TomlTable::kMaxExtendsDepth)), "extends = \"end.toml\"\n");
  write(d.file("end.toml"), "x = 1\n");
  m = config_error([&] { (void)TomlTable::load(d.file("c0.toml")); });
  EXPECT_TRUE(has(m, "nests deeper than")) << m;
  // A wide chain (each of 8 levels naming two bases that name the next two) reads the shared
  // bases again, up to 64 files in all: refused, not read 2^8 times.
  for (int k = 0; k < 8; ++k)
    for (const char* side : {"a", "b"})
      write(d.file(std::string("w").append(std::to_string(k)).append(side).append(".toml")),
            std::string("extends = [\"w")
                .append(std::to_string(k + 1))
                .append("a.toml\", \"w")
                .append(std::to_string(k + 1))
                .append("b.toml\"]\n"));
  write(d.file("w8a.toml"), "x = 1\n");
  write(d.file("w8b.toml"), "y = 1\n");
  m = config_error([&] { (void)TomlTable::load(d.file("w0a.toml")); });
  EXPECT_TRUE(has(m, "exceeds 64 files")) << m;
}

TEST(ConfigCompose, TheSchemaVersionIsCheckedInEveryFile) {
  TempDir d("compose");
  write(d.file("one.toml"), "schema = 1\n[s]\nx = 1\n");
  const TomlTable one = TomlTable::load(d.file("one.toml"));
  (void)one.sub("s").integer("x");
  EXPECT_NO_THROW(one.finish());  // schema is read by the reader itself
  write(d.file("two.toml"), "schema = 2\n");
  std::string m = config_error([&] { (void)TomlTable::load(d.file("two.toml")); });
  EXPECT_TRUE(has(m, d.file("two.toml") + ":1:")) << m;
  EXPECT_TRUE(has(m, "schema 1")) << m;
  write(d.file("run.toml"), "schema = 1\nextends = \"two.toml\"\n");
  m = config_error([&] { (void)TomlTable::load(d.file("run.toml")); });
  EXPECT_TRUE(has(m, d.file("two.toml") + ":1:")) << m;
  m = config_error([&] { (void)TomlTable::parse("schema = \"1\"\n", "text"); });
  EXPECT_TRUE(has(m, "field 'schema'")) << m;
}

}  // namespace
}  // namespace pkmlab

// Output sets (experiments/io/guard.hpp, output_set.cpp): temporaries never follow a planted
// name, a set's commit is journalled and completed after a crash, a set holds what its last
// commit wrote, and dead writers' temporaries are swept.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "tests/support/files.hpp"

namespace pkmlab {
namespace {

namespace fs = std::filesystem;

class OutputSetTest : public testing::TempDirTest {
 protected:
  OutputSetTest() : TempDirTest("output_set") {}
  // Every entry under the folder, relative, sorted; the set's bookkeeping (.pkmlab-*) left out.
  std::vector<std::string> results() const {
    return testing::entries_below(tmp_.path(), [](const fs::directory_entry& e) {
      return e.path().filename().string().rfind(".pkmlab-", 0) != 0 && !e.is_directory();
    });
  }
};

// A file with the given bytes, its folders created.
void plant(const std::string& p, const std::string& bytes) {
  fs::create_directories(fs::path(p).parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

// A pid that is no running process: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t p = ::fork();
  if (p == 0) ::_exit(0);
  int status = 0;
  ::waitpid(p, &status, 0);
  return p;
}

TEST_F(OutputSetTest, TemporaryNeverOpensAPlantedName) {
  // Links planted under the next 200 names this process could choose: each is skipped (never
  // written through), and past 64 of them the write is refused with a clear reason.
  const std::string target = path("precious.txt");
  plant(target, "keep\n");
  const std::string out = path("out.txt");
  const std::string next = temporary_suffix();  // ".tmp.<host>.<pid>.<n>"
  const std::string stem = next.substr(0, next.rfind('.') + 1);
  const unsigned long n = std::stoul(next.substr(next.rfind('.') + 1));
  for (unsigned long k = n + 1; k < n + 201; ++k)
    fs::create_symlink(target, out + stem + std::to_string(k));
  try {
    write_text_atomic(out, "new\n");
    FAIL() << "64 planted names in a row were not refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("planted"), std::string::npos) << e.what();
  }
  EXPECT_EQ(testing::slurp(target), "keep\n");
  EXPECT_FALSE(fs::exists(out));
  // With names free again the write goes through, and the target is still untouched.
  for (unsigned long k = n + 1; k < n + 201; ++k) fs::remove(out + stem + std::to_string(k));
  write_text_atomic(out, "new\n");
  EXPECT_EQ(testing::slurp(out), "new\n");
  EXPECT_EQ(testing::slurp(target), "keep\n");
}

TEST_F(OutputSetTest, ASetHoldsWhatItsLastCommitWrote) {
  const std::string d = tmp_.path().string();
  plant(path("mine.txt"), "a user's file\n");
  {
    OutputSession s(d, "study", "test");
    write_text_atomic(path("a.csv"), "1\n");
    write_text_atomic(path("sub/b.csv"), "2\n");
    write_text_atomic(path("run.json"), "{}\n");
    s.commit();
  }
  EXPECT_EQ(results(), (std::vector<std::string>{"a.csv", "mine.txt", "run.json", "sub/b.csv"}));
  {
    OutputSession s(d, "study", "test");
    write_text_atomic(path("a.csv"), "3\n");
    write_text_atomic(path("run.json"), "{}\n");
    s.commit();
  }
  // sub/b.csv (and its emptied folder) went with the earlier run; the user's file stayed.
  EXPECT_EQ(results(), (std::vector<std::string>{"a.csv", "mine.txt", "run.json"}));
  EXPECT_FALSE(fs::exists(path("sub")));
  EXPECT_EQ(testing::slurp(path("a.csv")), "3\n");
  {
    // Another set in the same folder removes nothing of the first.
    OutputSession s(d, "other", "test");
    write_text_atomic(path("c.csv"), "4\n");
    s.commit();
  }
  EXPECT_EQ(results(), (std::vector<std::string>{"a.csv", "c.csv", "mine.txt", "run.json"}));
  {
    // Without commit() nothing of the set appears and nothing of the earlier one goes.
    OutputSession s(d, "study", "test");
    write_text_atomic(path("z.csv"), "5\n");
  }
  EXPECT_EQ(results(), (std::vector<std::string>{"a.csv", "c.csv", "mine.txt", "run.json"}));
}

TEST_F(OutputSetTest, ACommitInterruptedAfterItsJournalIsCompletedByTheNextRun) {
  const std::string d = tmp_.path().string();
  {
    OutputSession s(d, "study", "test");
    write_text_atomic(path("old.csv"), "old\n");
    write_text_atomic(path("a.csv"), "old a\n");
    s.commit();
  }
  // A commit that died after its journal and the first rename (a child killed there): a.csv is
  // new, b.csv still under its temporary name, old.csv not yet removed.
  const std::string tmp_b = path("b.csv") + ".tmp.host.1.0";
  plant(path("a.csv"), "new a\n");
  plant(tmp_b, "new b\n");
  plant(path(".pkmlab-study.commit"),
        R"({"rename": [["a.csv.tmp.host.1.9", "a.csv"], [")" + fs::path(tmp_b).filename().string() +
            R"(", "b.csv"]], "remove": ["old.csv"], "files": ["a.csv", "b.csv"]})");
  // A reader between the crash and the next run sees the journal; the next run completes it.
  EXPECT_TRUE(fs::exists(path(".pkmlab-study.commit")));
  { OutputSession s(d, "study", "test"); }
  EXPECT_EQ(results(), (std::vector<std::string>{"a.csv", "b.csv"}));
  EXPECT_EQ(testing::slurp(path("b.csv")), "new b\n");
  EXPECT_FALSE(fs::exists(path(".pkmlab-study.commit")));
}

TEST_F(OutputSetTest, DeadWritersTemporariesAreSweptLiveOnesKept) {
  const std::string d = tmp_.path().string();
  const std::string& host = temporary_host();
  const std::string dead = std::to_string(dead_pid());
  const std::string alive = std::to_string(::getppid());
  plant(path("m/x.json.tmp." + dead), "");                     // an older name
  plant(path("m/y.csv.tmp." + host + "." + dead + ".4"), "");  // this host's
  fs::create_directories(path("fig.tmp." + host + "." + dead + ".0/inner"));
  plant(path("m/z.csv.tmp.otherhost." + dead + ".4"), "");  // another host's
  plant(path("m/w.csv.tmp." + alive), "");                  // a live writer's
  plant(path("m/v.csv.tmp.notapid"), "");                   // not ours
  EXPECT_EQ(remove_dead_temporaries(d), 3u);
  EXPECT_EQ(results(), (std::vector<std::string>{"m/v.csv.tmp.notapid", "m/w.csv.tmp." + alive,
                                                 "m/z.csv.tmp.otherhost." + dead + ".4"}));
}

}  // namespace
}  // namespace pkmlab

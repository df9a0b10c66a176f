// `threedro batch` through the built binary, with the stand-in in place of `threedro run`
// (THREEDRO_BATCH_RUN_CMD), so the flag handling, exit status and emitted job files are tested
// whether or not `run` exists yet.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>

#include "batch_fixture.hpp"

namespace threedro::testing {
namespace {

// The result tree with the version line of the config records dropped: the binary asks git,
// and a commit landing between two runs of one test must not fail it.
std::map<std::string, std::string> TreeWithoutVersion(const fs::path& out) {
  auto tree = ResultTree(out);
  for (auto& [path, text] : tree) {
    if (path.rfind("provenance/", 0) != 0) continue;
    const auto b = text.find("version: ");
    if (b != std::string::npos) text.erase(b, text.find('\n', b) + 1 - b);
  }
  // Job files are not results.
  for (const char* f : {"batch.parallel", "batch.slurm", "batch_sequences.txt"}) tree.erase(f);
  return tree;
}

class BatchCliTest : public BatchTest {
 protected:
  void SetUp() override {
    BatchTest::SetUp();
    setenv("THREEDRO_BATCH_RUN_CMD", ("/bin/sh " + FakeRunScript()).c_str(), 1);
  }
  void TearDown() override {
    unsetenv("THREEDRO_BATCH_RUN_CMD");
    BatchTest::TearDown();
  }
  std::string Batch(const fs::path& out, const std::string& extra = "") {
    return std::string(THREEDRO_BIN) + " batch --dataset='" + root_.string() + "' --out='" +
           out.string() + "' --batch_report=false " + extra;
  }
};

TEST_F(BatchCliTest, ExitStatusIsTheNumberOfFailedSequences) {
  MakeSequence(root_, "boreas-a", 2);
  WriteText(MakeSequence(root_, "boreas-b", 2) / "FAIL", "");
  WriteText(MakeSequence(root_, "boreas-c", 2) / "CRASH", "");
  MakeSequence(root_, "boreas-d", 2, /*ground_truth=*/false);
  fs::create_directories(root_ / "boreas-e" / "radar");
  fs::create_directories(root_ / "notes");
  const ShellResult r = RunShell(Batch(tmp_.path() / "out", "--jobs=2"), tmp_.path());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("boreas-d: no ground truth"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("boreas-e: empty sequence"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("notes: not a sequence"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("FAILED boreas-b"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("corrupt PNG"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 at a time"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(tmp_.path() / "out" / "odometry" / "boreas-d.txt"))
      << "no ground truth still gives odometry";
  // The run arguments are passed through as documented.
  EXPECT_NE(ReadText(tmp_.path() / "out" / "logs" / "boreas-a.log").find("--progress=false"),
            std::string::npos);
}

TEST_F(BatchCliTest, UsageErrorsExitTwoWithAMessage) {
  MakeSequence(root_, "boreas-a", 1);
  ShellResult r = RunShell(std::string(THREEDRO_BIN) + " batch --out=/tmp/x", tmp_.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--dataset and --out are required"), std::string::npos) << r.err;
  r = RunShell(Batch(tmp_.path() / "out", "--sequences=boreas-zzz"), tmp_.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'boreas-zzz' matches no folder"), std::string::npos) << r.err;
  r = RunShell(Batch(tmp_.path() / "out", "--emit=make"), tmp_.path());
  EXPECT_EQ(r.code, 2);
  r = RunShell(Batch(tmp_.path() / "out", "--config=/nonexistent.yaml"), tmp_.path());
  EXPECT_EQ(r.code, 2);
  fs::remove_all(root_ / "boreas-a" / "radar");
  fs::create_directories(root_ / "boreas-a" / "radar");
  r = RunShell(Batch(tmp_.path() / "out"), tmp_.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no runnable sequence"), std::string::npos) << r.err;
}

TEST_F(BatchCliTest, ParallelJobFileReproducesTheLocalBatch) {
  for (const char* s : {"boreas-a", "boreas-b", "boreas-c"}) MakeSequence(root_, s, 2);
  const fs::path config = tmp_.path() / "c.yaml";
  WriteText(config, "threads: 1\n");
  const std::string flags = "--config='" + config.string() + "' --mode=dro";
  const fs::path local = tmp_.path() / "local", emitted = tmp_.path() / "emitted";
  ASSERT_EQ(RunShell(Batch(local, flags), tmp_.path()).code, 0);

  const ShellResult r = RunShell(Batch(emitted, flags + " --emit=parallel"), tmp_.path());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string jobs = ReadText(emitted / "batch.parallel");
  EXPECT_EQ(r.out, jobs) << "the commands are also printed";
  EXPECT_EQ(CountLines(emitted / "batch.parallel"), 3);
  EXPECT_NE(jobs.find("--sequences=boreas-b --jobs=1\n"), std::string::npos) << jobs;
  EXPECT_NE(jobs.find("--mode=dro"), std::string::npos) << jobs;
  EXPECT_NE(r.err.find("--sshloginfile"), std::string::npos);
  EXPECT_FALSE(fs::exists(emitted / "done")) << "--emit runs nothing";

  // What GNU parallel would do: run every line (here one after the other).
  std::ifstream in(emitted / "batch.parallel");
  std::string line;
  while (std::getline(in, line)) ASSERT_EQ(RunShell(line, tmp_.path()).code, 0) << line;
  EXPECT_EQ(TreeWithoutVersion(emitted), TreeWithoutVersion(local));
}

TEST_F(BatchCliTest, SlurmArrayScriptReproducesTheLocalBatch) {
  for (const char* s : {"boreas-a", "boreas-b"}) MakeSequence(root_, s, 2);
  const fs::path local = tmp_.path() / "local", emitted = tmp_.path() / "emitted";
  ASSERT_EQ(RunShell(Batch(local), tmp_.path()).code, 0);
  const ShellResult r = RunShell(Batch(emitted, "--emit=slurm --threads=2"), tmp_.path());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string script = ReadText(emitted / "batch.slurm");
  EXPECT_NE(script.find("#SBATCH --array=0-1\n"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --cpus-per-task=2\n"), std::string::npos) << script;
  EXPECT_EQ(ReadText(emitted / "batch_sequences.txt"), "boreas-a\nboreas-b\n");
  // What Slurm would do: one task per index.
  for (int i = 0; i < 2; ++i) {
    const ShellResult t = RunShell("SLURM_ARRAY_TASK_ID=" + std::to_string(i) + " bash '" +
                                       (emitted / "batch.slurm").string() + "'",
                                   tmp_.path());
    ASSERT_EQ(t.code, 0) << t.err;
  }
  // --threads=2 reaches run, so the records differ from the local run in exactly that flag.
  auto a = TreeWithoutVersion(emitted), b = TreeWithoutVersion(local);
  ASSERT_EQ(a.size(), b.size());
  for (auto& [path, text] : a) {
    if (path.rfind("provenance/", 0) == 0) {
      const auto p = text.find("\"--threads=2\", ");
      ASSERT_NE(p, std::string::npos) << text;
      text.erase(p, 15);
    }
  }
  EXPECT_EQ(a, b);
}

TEST_F(BatchCliTest, OnlyMissingResumesAfterTheBatchProcessIsKilled) {
  for (const char* s : {"boreas-a", "boreas-b", "boreas-c"}) MakeSequence(root_, s, 2);
  WriteText(root_ / "boreas-c" / "SLEEP", "100");
  const fs::path out = tmp_.path() / "out", ref = tmp_.path() / "ref";
  const std::string cmd = Batch(out, "--jobs=1") + " >/dev/null 2>&1 & echo $! >'" +
                          (state_ / "batch.pid").string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_TRUE(WaitForFile(state_ / "boreas-c.pid"));
  const int pid = std::stoi(ReadText(state_ / "batch.pid"));
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  fs::remove(root_ / "boreas-c" / "SLEEP");
  // Its run child dies with it (PR_SET_PDEATHSIG); the lock frees once it is gone.
  const ShellResult r = RunShell(Batch(out, "--only_missing"), tmp_.path());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("skip boreas-a (already finished)"), std::string::npos) << r.err;
  EXPECT_EQ(Runs("boreas-a"), 1);
  EXPECT_EQ(Runs("boreas-c"), 2);
  ASSERT_EQ(RunShell(Batch(ref), tmp_.path()).code, 0);
  EXPECT_EQ(TreeWithoutVersion(out), TreeWithoutVersion(ref));
}

}  // namespace
}  // namespace threedro::testing

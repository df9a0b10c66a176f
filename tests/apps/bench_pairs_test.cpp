// scripts/bench_pairs.sh with two stand-in binaries that print fixed bench reports: the rounds'
// totals, their medians and the round-by-round differences, and the failure paths.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

// A stand-in for `threedro bench` whose k-th call (counted in a file) reports totals[k].
fs::path StandIn(const fs::path& dir, const std::string& name, const std::string& totals) {
  const fs::path p = dir / name;
  std::ofstream f(p);
  f << "#!/usr/bin/env bash\n"
    << "n=$(cat '" << (dir / (name + ".n")).string() << "' 2>/dev/null || echo 0)\n"
    << "echo $((n + 1)) > '" << (dir / (name + ".n")).string() << "'\n"
    << "t=(" << totals << ")\n"
    << "echo 'stage          median ms    p99 ms   mean ms'\n"
    << "echo \"total              ${t[$n]}     40.00     30.00\"\n";
  f.close();
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

int RunScript(const std::string& args, const fs::path& out, std::string* text) {
  const std::string script = std::string(THREEDRO_SOURCE_DIR) + "/scripts/bench_pairs.sh";
  const int status =
      std::system(("bash '" + script + "' " + args + " >'" + out.string() + "' 2>&1").c_str());
  std::ifstream f(out);
  std::stringstream ss;
  ss << f.rdbuf();
  *text = ss.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(BenchPairs, MediansAndRoundDifferences) {
  const fs::path dir = fs::temp_directory_path() / "threedro_bench_pairs_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "seq");
  const fs::path a = StandIn(dir, "a", "20.0 31.0 19.0");
  const fs::path b = StandIn(dir, "b", "18.5 29.0 19.5");
  std::string text;
  ASSERT_EQ(RunScript(a.string() + " " + b.string() + " " + (dir / "seq").string() + " 3 1 " +
                          (dir / "reports").string(),
                      dir / "out.txt", &text),
            0)
      << text;
  EXPECT_NE(text.find("round 2: A 31.0 ms, B 29.0 ms"), std::string::npos) << text;
  EXPECT_NE(text.find("median total per scan (1 thread(s)): A 20.0 ms, B 19.5 ms"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("B - A per round: -1.50 -2.00 0.50 ms (median -1.50)"), std::string::npos)
      << text;
  EXPECT_TRUE(fs::exists(dir / "reports" / "B_r3.txt"));
  fs::remove_all(dir);
}

TEST(BenchPairs, FailuresSayWhatFailed) {
  const fs::path dir = fs::temp_directory_path() / "threedro_bench_pairs_fail";
  fs::remove_all(dir);
  fs::create_directories(dir / "seq");
  const fs::path a = StandIn(dir, "a", "20.0");
  const fs::path bad = dir / "bad";
  {
    std::ofstream f(bad);
    f << "#!/usr/bin/env bash\necho 'sequence: file not found' >&2\nexit 1\n";
  }
  fs::permissions(bad, fs::perms::owner_all);
  std::string text;
  EXPECT_EQ(RunScript(a.string() + " " + bad.string() + " " + (dir / "seq").string() + " 1",
                      dir / "out.txt", &text),
            1);
  EXPECT_NE(text.find("failed in round 1"), std::string::npos) << text;
  EXPECT_EQ(RunScript(a.string() + " " + (dir / "missing").string() + " " + (dir / "seq").string(),
                      dir / "out.txt", &text),
            2);
  EXPECT_NE(text.find("is not an executable"), std::string::npos) << text;
  EXPECT_EQ(RunScript(a.string() + " " + a.string() + " " + (dir / "noseq").string(),
                      dir / "out.txt", &text),
            2);
  EXPECT_NE(text.find("is not a sequence folder"), std::string::npos) << text;
  fs::remove_all(dir);
}

}  // namespace

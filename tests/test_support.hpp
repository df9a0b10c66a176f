// Helpers shared by all test suites: where the real data lives, and temporary folders.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace threedro::testing {

// The read-only shared folder with real data: $THREEDRO_SHARED, else ../shared beside the root.
inline std::filesystem::path SharedDir() {
  if (const char* env = std::getenv("THREEDRO_SHARED")) return env;
  return std::filesystem::path(THREEDRO_SOURCE_DIR) / ".." / "shared";
}

inline std::filesystem::path SharedData(const std::string& rel) {
  return SharedDir() / "data" / rel;
}

// The whole file as bytes ("" when it cannot be read).
// The message of what f throws, or "" when it throws nothing.
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct ShellResult {
  int code = -1;  // exit status, 128 + signal when killed
  std::string out, err;
};

// Runs a shell command line, capturing stdout and stderr through files in `dir`.
inline ShellResult RunShell(const std::string& cmd, const std::filesystem::path& dir) {
  const std::filesystem::path o = dir / "cmd.stdout", e = dir / "cmd.stderr";
  const int status = std::system((cmd + " >'" + o.string() + "' 2>'" + e.string() + "'").c_str());
  ShellResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = ReadText(o);
  r.err = ReadText(e);
  return r;
}

// A fresh, empty temporary folder, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("threedro_test_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Writes `text` to dir/name and returns the file's path.
inline std::string WriteTempFile(const TempDir& dir, const std::string& name,
                                 const std::string& text) {
  const std::filesystem::path p = dir.path() / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
  return p.string();
}

// Runs fn and expects a core::DataError whose message contains every one of `parts` (the file,
// the line, what is wrong).
template <typename Fn>
void ExpectDataError(Fn fn, const std::vector<std::string>& parts) {
  try {
    fn();
    FAIL() << "expected DataError";
  } catch (const core::DataError& e) {
    const std::string msg = e.what();
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg << " / " << p;
  }
}

}  // namespace threedro::testing

// Skips the current test with a clear message when a real-data file is absent.
#define THREEDRO_REQUIRE_SHARED(path)                                                          \
  do {                                                                                         \
    if (!std::filesystem::exists(path)) {                                                      \
      GTEST_SKIP() << "real data not found at " << (path)                                      \
                   << " (expected ../shared beside the project root, or set THREEDRO_SHARED)"; \
    }                                                                                          \
  } while (0)

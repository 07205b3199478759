#pragma once

// Running the roterr program from tests as a user would: a fresh folder per
// test, the command through the shell, exit code and both streams kept.
// Needs ROTERR_EXE and TEST_WORK_DIR defined by the build.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace roterr::testing {

namespace fs = std::filesystem;

inline std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteFile(const fs::path& p, const std::string& content) {
  std::ofstream out(p, std::ios::binary);
  out << content;
}

// A fresh folder for one test (tests may run in parallel processes).
inline fs::path WorkDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : name)
    if (c == '/') c = '_';  // parameterized tests
  const fs::path dir = fs::path(TEST_WORK_DIR) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Result {
  int exit_code = -1;
  std::string out, err;
};

// Runs `env roterr args < stdin_text` through the shell, from the current
// folder unless `cd` is given; the streams are kept in `dir`.
inline Result RunRoterr(const fs::path& dir, const std::string& args,
                        const std::string& stdin_text = "", const std::string& env = "",
                        const fs::path& cd = {}) {
  WriteFile(dir / "stdin.txt", stdin_text);
  const std::string cmd = (cd.empty() ? std::string() : "cd '" + cd.string() + "' && ") +
                          env + " '" + std::string(ROTERR_EXE) + "' " + args + " < '" +
                          (dir / "stdin.txt").string() + "' > '" +
                          (dir / "stdout.txt").string() + "' 2> '" +
                          (dir / "stderr.txt").string() + "'";
  const int status = std::system(cmd.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFile(dir / "stdout.txt");
  r.err = ReadFile(dir / "stderr.txt");
  return r;
}

// The same, run from inside `dir` with nothing on standard input.
inline Result Roterr(const fs::path& dir, const std::string& args) {
  return RunRoterr(dir, args, "", "", dir);
}

}  // namespace roterr::testing

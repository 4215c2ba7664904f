// Running palace's command-line tools from tests: exit code and combined output, and a fixture
// with a private scratch folder per test.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace palace::test {

namespace fs = std::filesystem;

struct ToolRun {
  int exit_code;
  std::string output;  // stdout and stderr
};

inline ToolRun Tool(const std::string& args, const std::string& stdin_text = "") {
  const fs::path dir = fs::temp_directory_path() / ("palace_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path in = dir / "stdin.txt";
  std::ofstream(in) << stdin_text;
  const std::string cmd =
      std::string(PALACE_TOOLS_DIR) + "/" + args + " < " + in.string() + " 2>&1";
  ToolRun r{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0)
    r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("palace_cli_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(m_dir);
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }
  std::string Path(const std::string& name) const { return (m_dir / name).string(); }
  void Write(const std::string& name, const std::string& text) const {
    std::ofstream(m_dir / name) << text;
  }
  fs::path m_dir;
};

}  // namespace palace::test

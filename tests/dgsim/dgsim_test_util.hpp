// Test helpers for dgsim: run the binary, read its CSV files.
#pragma once

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace dgsim::test {

inline std::string DgsimBinary() {
  return std::string(DGKIT_BINARY_DIR) + "/tools/dgsim";
}

inline std::string TempDir(const std::string& name) {
  const auto p = std::filesystem::path(::testing::TempDir()) / ("dgsim_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

struct RunResult {
  int exit_code = -1;
  std::string err;
};

// Runs dgsim with `args` (shell words), capturing stderr.
inline RunResult RunDgsim(const std::string& args) {
  const std::string err_file = std::filesystem::path(::testing::TempDir()) / "dgsim_stderr.txt";
  const std::string cmd = DgsimBinary() + " " + args + " >/dev/null 2>" + err_file;
  const int st = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream f(err_file);
  std::stringstream ss;
  ss << f.rdbuf();
  r.err = ss.str();
  return r;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double Num(size_t row, const std::string& name) const {
    return std::strtod(rows[row][Col(name)].c_str(), nullptr);
  }
  const std::string& Str(size_t row, const std::string& name) const { return rows[row][Col(name)]; }
};

inline std::vector<std::string> SplitComma(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

inline Csv ReadCsv(const std::string& path) {
  Csv c;
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << path;
  std::string line;
  if (std::getline(f, line)) c.header = SplitComma(line);
  while (std::getline(f, line))
    if (!line.empty()) c.rows.push_back(SplitComma(line));
  return c;
}

}  // namespace dgsim::test

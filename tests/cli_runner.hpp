// Runs a built command-line tool in tests (the GeographicLib way: expected output, and bad
// input that must fail), capturing stdout, stderr and the exit code.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_paths.hpp"

namespace dgkit::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
  // stderr lines (without the final newline).
  std::vector<std::string> err_lines() const {
    std::vector<std::string> lines;
    std::istringstream in(err);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }
};

inline std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

inline std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The argv that runs `program`. A program this tree built (under DGKIT_BINARY_DIR) runs through
// the cross build's emulator when there is one (CMAKE_CROSSCOMPILING_EMULATOR, e.g.
// `qemu-aarch64 -L /`: without binfmt_misc the kernel cannot exec an arm64
// ELF); anything else (a host dgsim, system tools) runs as it is.
inline std::vector<std::string> TargetCommand(const std::string& program) {
  std::vector<std::string> argv;
  const std::string binary_dir = DGKIT_BINARY_DIR + "/";
  if (program.rfind(binary_dir, 0) == 0) {
    std::istringstream emulator(DGKIT_TARGET_EMULATOR);
    for (std::string word; emulator >> word;) argv.push_back(word);
  }
  argv.push_back(program);
  return argv;
}

// The dgsim the replay tests run: this build's, or a host build's in a payload-only (cross)
// build; empty when there is none (the test skips, naming DGKIT_DGSIM_EXECUTABLE).
inline std::string Dgsim() {
  return DGKIT_DGSIM;
}

// Runs `program args...` (no shell interpretation of the arguments), through TargetCommand().
inline CommandResult RunCommand(const std::string& program, const std::vector<std::string>& args) {
  char out_path[] = "/tmp/dgkit-cli-out-XXXXXX";
  char err_path[] = "/tmp/dgkit-cli-err-XXXXXX";
  const int out_fd = mkstemp(out_path);
  const int err_fd = mkstemp(err_path);
  close(out_fd);
  close(err_fd);
  std::string cmd;
  for (const std::string& a : TargetCommand(program))
    cmd += (cmd.empty() ? "" : " ") + ShellQuote(a);
  for (const std::string& a : args) cmd += " " + ShellQuote(a);
  cmd += " >" + std::string(out_path) + " 2>" + std::string(err_path) + " </dev/null";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = ReadWholeFile(out_path);
  r.err = ReadWholeFile(err_path);
  unlink(out_path);
  unlink(err_path);
  return r;
}

inline std::string DgkitBinary() {
  return DGKIT_BINARY_DIR + "/ground/dgkit";
}

// This build's dglogd (run it through TargetCommand() or RunCommand()).
inline std::string Dglogd() {
  return DGKIT_BINARY_DIR + "/firmware/dglogd";
}

}  // namespace dgkit::testing

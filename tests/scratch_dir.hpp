// Scratch directories of a test program, removed when it ends.
#pragma once

#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace dgkit::testing {

// The directories ScratchDir() made, removed when the test program ends: a dgsim flight with
// its log is 80–170 MB, and CTest runs every test as its own process, so directories left behind
// filled the disk. DGKIT_KEEP_TEST_DIRS=1 keeps them for a look.
class RemoveScratchDirs : public ::testing::Environment {
 public:
  static std::vector<std::string>& Dirs() {
    static std::vector<std::string> dirs;
    return dirs;
  }
  void TearDown() override {
    const char* keep = std::getenv("DGKIT_KEEP_TEST_DIRS");
    if (keep && *keep == '1') return;
    std::error_code ec;
    for (const std::string& d : Dirs()) std::filesystem::remove_all(d, ec);
  }
};

inline ::testing::Environment* const kRemoveScratchDirs =
    ::testing::AddGlobalTestEnvironment(new RemoveScratchDirs);

// A fresh, empty directory TMPDIR/PREFIX_PID_NAME (per process: two tests run at a time),
// removed at the end of the test program.
inline std::string ScratchDir(const std::string& prefix, const std::string& name) {
  const auto p = std::filesystem::path(::testing::TempDir()) /
                 (prefix + "_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  RemoveScratchDirs::Dirs().push_back(p.string());
  return p.string();
}

}  // namespace dgkit::testing

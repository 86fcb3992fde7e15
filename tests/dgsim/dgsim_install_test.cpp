// An installed dgsim runs its presets away from the source tree (issue 10, must-show 4): `cmake
// --install` of the dgsim component into a temporary prefix, then `PREFIX/bin/dgsim --preset smoke`
// from another working directory; its resolved scenario names the ephemeris and the MMQ-G layout
// installed beside it (PREFIX/share/dgkit/), not the source tree's.
#include <gtest/gtest.h>

#include <filesystem>

#include "dgsim/dgsim_test_util.hpp"
#include "test_paths.hpp"

namespace dgsim {
namespace {

namespace fs = std::filesystem;

TEST(DgsimInstall, InstalledBinaryRunsASmokeFlightOutsideTheSourceTree) {
  const std::string dir = test::TempDir("install");
  const std::string prefix = dir + "/prefix";
  const std::string install = "cmake --install " + DGKIT_BINARY_DIR +
                              " --component dgsim --prefix " + prefix + " > " + dir +
                              "/install.log 2>&1";
  ASSERT_EQ(std::system(install.c_str()), 0) << test::ReadFile(dir + "/install.log");
  ASSERT_TRUE(fs::is_regular_file(prefix + "/bin/dgsim"));
  ASSERT_TRUE(fs::is_regular_file(prefix + "/share/dgkit/dgsim/30400920.05n"));
  ASSERT_TRUE(fs::is_regular_file(prefix + "/share/dgkit/dgsim/NOTICE"));
  ASSERT_TRUE(fs::is_regular_file(prefix + "/share/dgkit/layouts/mmq-g.assumed.json"));
  const std::string run = "cd " + dir + " && " + prefix +
                          "/bin/dgsim --preset smoke --seed 1 --out " + dir + "/out > run.log 2>&1";
  ASSERT_EQ(std::system(run.c_str()), 0) << test::ReadFile(dir + "/run.log");
  const std::string scenario = test::ReadFile(dir + "/out/scenario.toml");
  EXPECT_NE(scenario.find(prefix + "/share/dgkit/dgsim/30400920.05n"), std::string::npos)
      << scenario.substr(0, 2000);
  EXPECT_EQ(scenario.find(DGKIT_SOURCE_DIR), std::string::npos)
      << "the installed dgsim used a file of the source tree";
  EXPECT_GT(fs::file_size(dir + "/out/devices/ublox.ubx"), 10000u);
  EXPECT_GT(fs::file_size(dir + "/out/base/base.nav"), 1000u);
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace dgsim

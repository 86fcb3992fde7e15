// `dglogd --check-config` as an operator runs it before a flight.
#include <gtest/gtest.h>

#include <fstream>

#include "cli_runner.hpp"

namespace dgkit {
namespace {

using testing::RunCommand;

using testing::Dglogd;

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/dgkit-dglogd-test-" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(DglogdCli, CheckConfigAcceptsAGoodFile) {
  const std::string path = WriteFile("good.toml", "[logger]\noutput_dir = \"/tmp/runs\"\n");
  const auto r = RunCommand(Dglogd(), {"--check-config", path});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, path + ": ok\n");
}

TEST(DglogdCli, CheckConfigRejectsWithOneLineAndExit1) {
  const std::string path =
      WriteFile("bad.toml",
                "[logger]\noutput_dir = \"/tmp/runs\"\n\n[gnss]\nmodel = \"ublox8\"\n"
                "source = 2\ndevice = \"/dev/ttyDGKIT-absent\"\n");
  const auto r = RunCommand(Dglogd(), {"--check-config", path});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "dglogd: " + path + ":7:10: key 'gnss.device': /dev/ttyDGKIT-absent does not exist\n");
}

TEST(DglogdCli, UsageErrorsExit2) {
  EXPECT_EQ(RunCommand(Dglogd(), {}).exit_code, 2);
  EXPECT_EQ(RunCommand(Dglogd(), {"--frobnicate"}).exit_code, 2);
  EXPECT_EQ(RunCommand(Dglogd(), {"--help"}).exit_code, 0);
}

}  // namespace
}  // namespace dgkit

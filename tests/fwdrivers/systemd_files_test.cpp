// The systemd unit, sysusers.d, tmpfiles.d and udev files of dglogd (firmware/systemd,
// firmware/udev): `systemd-analyze verify` where the tool exists, the keys the daemon relies on,
// the files agreeing with each other and with the config defaults, and `cmake --install` placing
// them.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "dgkit/firmware/config.hpp"
#include "fwdrivers/fwdrivers_test_util.hpp"
#include "test_paths.hpp"

namespace dgkit::firmware {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

const std::string kSource = DGKIT_SOURCE_DIR;
const std::string kUnit = kSource + "/firmware/systemd/dglogd.service";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs a shell command, returns (exit status, stdout+stderr).
std::pair<int, std::string> Shell(const std::string& command) {
  std::string out;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed"};
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string FindTool(const std::string& name) {
  for (const char* dir : {"/usr/bin", "/bin", "/usr/sbin", "/sbin"}) {
    const std::string p = std::string(dir) + "/" + name;
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

// A unit file: section -> key -> every value assigned (in order).
using Unit = std::map<std::string, std::map<std::string, std::vector<std::string>>>;
Unit ParseUnit(const std::string& text) {
  Unit u;
  std::string section;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    if (line.front() == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    u[section][line.substr(0, eq)].push_back(line.substr(eq + 1));
  }
  return u;
}

std::set<std::string> Words(const std::string& s) {
  std::istringstream in(s);
  std::set<std::string> out;
  std::string w;
  while (in >> w) out.insert(w);
  return out;
}

// The unit with ExecStart/ExecStartPre pointing at the dglogd just built (verify checks that
// the program exists).
std::string UnitForThisBuild() {
  std::string unit = ReadFile(kUnit);
  const std::string built = DGKIT_BINARY_DIR + "/firmware/dglogd";
  return std::regex_replace(unit, std::regex("/usr/bin/dglogd"), built);
}

TEST(SystemdUnit, SystemdAnalyzeVerifyReportsNothing) {
  const std::string tool = FindTool("systemd-analyze");
  if (tool.empty()) GTEST_SKIP() << "systemd-analyze not installed (package systemd)";
  TempDir dir("fw_unit");
  const std::string path = dir / "dglogd.service";
  std::ofstream(path) << UnitForThisBuild();
  const auto [rc, out] = Shell(tool + " verify " + path);
  EXPECT_EQ(rc, 0) << out;
  // verify exits 0 on unknown keys and bad values, printing a warning: any output is a finding.
  EXPECT_EQ(out, "");

  // The check is able to fail: a misspelt key is reported.
  const std::string bad = dir / "dglogd-typo.service";
  std::ofstream(bad) << std::regex_replace(UnitForThisBuild(), std::regex("WatchdogSec="),
                                           "WatchdogSek=");
  const auto [rc2, out2] = Shell(tool + " verify " + bad);
  EXPECT_NE(out2.find("Unknown key 'WatchdogSek'"), std::string::npos) << rc2 << " " << out2;
}

TEST(SystemdUnit, HasTheKeysTheDaemonReliesOn) {
  const Unit u = ParseUnit(ReadFile(kUnit));
  ASSERT_TRUE(u.count("Service"));
  const auto& s = u.at("Service");
  auto one = [&](const std::string& key) -> std::string {
    const auto it = s.find(key);
    if (it == s.end() || it->second.empty()) return "<missing>";
    return it->second.back();
  };
  EXPECT_EQ(one("Type"), "notify");
  EXPECT_EQ(one("NotifyAccess"), "main");
  EXPECT_TRUE(std::regex_match(one("WatchdogSec"), std::regex("[1-9][0-9]*s")))
      << one("WatchdogSec");
  EXPECT_EQ(one("Restart"), "on-failure");
  EXPECT_EQ(one("NoNewPrivileges"), "yes");
  EXPECT_EQ(one("ProtectSystem"), "strict");
  EXPECT_EQ(one("ProtectHome"), "yes");
  EXPECT_EQ(one("PrivateTmp"), "yes");
  EXPECT_EQ(one("User"), "dglogd");
  EXPECT_EQ(one("Group"), "dglogd");
  EXPECT_EQ(one("CapabilityBoundingSet"), "");
  EXPECT_EQ(one("KillSignal"), "SIGTERM");
  EXPECT_EQ(Words(one("SupplementaryGroups")),
            (std::set<std::string>{"dialout", "spi", "gpio", "plugdev"}));
  EXPECT_TRUE(std::regex_match(one("ExecStart"),
                               std::regex("/usr/bin/dglogd --config /etc/dglogd/[a-z]+\\.toml")))
      << one("ExecStart");
  EXPECT_EQ(one("ExecStartPre"), "/usr/bin/dglogd --check-config /etc/dglogd/dglogd.toml");
  EXPECT_NE(Words(one("RestrictAddressFamilies")).count("AF_CAN"), 0u);

  // The status socket default lives in the RuntimeDirectory.
  const std::string socket = LoggerConfig{}.status_socket;
  EXPECT_EQ("/run/" + one("RuntimeDirectory") + "/status.sock", socket);
  // The documented output_dir is writable under ProtectSystem=strict.
  const std::string doc = ReadFile(kSource + "/docs/dglogd.md");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(doc, m, std::regex("output_dir = \"([^\"]+)\"")));
  const std::string output_dir = m[1];
  bool writable = false;
  for (const std::string& p : Words(one("ReadWritePaths"))) {
    if (output_dir.rfind(p, 0) == 0) writable = true;
  }
  EXPECT_TRUE(writable) << output_dir << " not under ReadWritePaths=" << one("ReadWritePaths");
  ASSERT_TRUE(u.count("Install"));
  EXPECT_EQ(u.at("Install").at("WantedBy").back(), "multi-user.target");
}

TEST(SystemdUnit, SysusersTmpfilesAndUdevRulesAgreeWithTheUnit) {
  const Unit u = ParseUnit(ReadFile(kUnit));
  const std::set<std::string> groups = Words(u.at("Service").at("SupplementaryGroups").back());

  // sysusers: the user, and every device group.
  std::set<std::string> users, made_groups;
  std::istringstream sysusers(ReadFile(kSource + "/firmware/systemd/dglogd.sysusers"));
  std::string line;
  while (std::getline(sysusers, line)) {
    std::istringstream f(line);
    std::string type, name;
    if (!(f >> type >> name) || type[0] == '#') continue;
    if (type == "u") users.insert(name);
    if (type == "g") made_groups.insert(name);
  }
  EXPECT_EQ(users, (std::set<std::string>{"dglogd"}));
  EXPECT_EQ(made_groups, groups);

  // tmpfiles: each ReadWritePaths directory exists, owned by the logger.
  std::map<std::string, std::string> owner;
  std::istringstream tmpfiles(ReadFile(kSource + "/firmware/systemd/dglogd.tmpfiles"));
  while (std::getline(tmpfiles, line)) {
    std::istringstream f(line);
    std::string type, path, mode, user;
    if (!(f >> type >> path >> mode >> user) || type[0] == '#') continue;
    EXPECT_EQ(type, "d") << line;
    owner[path] = user;
  }
  for (const std::string& p : Words(u.at("Service").at("ReadWritePaths").back())) {
    ASSERT_TRUE(owner.count(p)) << p << " is not created by dglogd.tmpfiles";
    EXPECT_EQ(owner[p], "dglogd");
  }

  // udev: every rule is well formed (KEY=="..." matches, KEY="..." / KEY+="..." assignments),
  // every device class has its rule, every group of the unit is given to some device.
  const std::regex token(R"(\s*([A-Z_]+(\{[A-Za-z_]+\})?)(==|!=|=|\+=)\"([^\"]*)\"\s*)");
  std::set<std::string> given;
  std::vector<std::string> rules;
  std::istringstream udev(ReadFile(kSource + "/firmware/udev/99-dglogd.rules"));
  while (std::getline(udev, line)) {
    if (line.empty() || line[0] == '#') continue;
    rules.push_back(line);
    std::istringstream parts(line);
    std::string part;
    bool has_match = false;
    while (std::getline(parts, part, ',')) {
      std::smatch t;
      ASSERT_TRUE(std::regex_match(part, t, token)) << "bad token '" << part << "' in: " << line;
      if (t[3] == "==") has_match = true;
      if (t[1] == "GROUP" && t[3] == "=") given.insert(t[4]);
    }
    EXPECT_TRUE(has_match) << line;
  }
  EXPECT_EQ(given, groups);
  auto has_rule = [&](const std::string& a, const std::string& b) {
    for (const std::string& r : rules) {
      if (r.find(a) != std::string::npos && r.find(b) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(has_rule("KERNEL==\"spidev*\"", "GROUP=\"spi\""));
  EXPECT_TRUE(has_rule("KERNEL==\"gpiochip*\"", "GROUP=\"gpio\""));
  EXPECT_TRUE(has_rule("KERNEL==\"ttyACM[0-9]*\", ATTRS{idVendor}==\"1546\"", "GROUP=\"dialout\""));
  EXPECT_TRUE(has_rule("ATTR{idVendor}==\"1546\"", "GROUP=\"plugdev\""));
  EXPECT_TRUE(has_rule("KERNEL==\"ttyS[0-9]*\"", "GROUP=\"dialout\""));
  EXPECT_TRUE(has_rule("KERNEL==\"ttyUSB[0-9]*\"", "GROUP=\"dialout\""));
}

TEST(SystemdUnit, CmakeInstallPlacesEveryFile) {
  const std::string cmake = FindTool("cmake");
  if (cmake.empty()) GTEST_SKIP() << "cmake not on /usr/bin";
  TempDir dir("fw_install");
  const auto [rc, out] =
      Shell(cmake + " --install " + DGKIT_BINARY_DIR + " --component dglogd --prefix " + dir.str());
  ASSERT_EQ(rc, 0) << out;
  for (const char* f : {"bin/dglogd", "lib/systemd/system/dglogd.service",
                        "lib/sysusers.d/dglogd.conf", "lib/tmpfiles.d/dglogd.conf",
                        "lib/udev/rules.d/99-dglogd.rules", "share/doc/dgkit/dglogd.md"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f << "\n" << out;
  }
  EXPECT_EQ(ReadFile(dir / "lib/systemd/system/dglogd.service"), ReadFile(kUnit));
}

}  // namespace
}  // namespace dgkit::firmware

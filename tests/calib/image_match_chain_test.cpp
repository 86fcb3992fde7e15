// Issue 13 must-show 4 on the real chain: dgsim (smoke with misfires, test shots on the runway, a
// lost image, a camera clock off by hours or a day) → dglogd --replay → `dgkit events` →
// `dgkit match`, against dgsim's truth/image_events.csv: every image matched to its event, every
// unmatched event and image listed; and the exit 1 when nothing can be matched.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cli_runner.hpp"
#include "test_paths.hpp"

namespace dgkit::calib {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

std::string Bin(const std::string& rel) {
  return DGKIT_BINARY_DIR + "/" + rel;
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
};

Table ReadCsv(const std::string& path) {
  Table t;
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << path;
  auto split = [](const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) out.push_back(x);
    if (!line.empty() && line.back() == ',') out.push_back("");
    return out;
  };
  std::string line;
  if (std::getline(f, line)) t.header = split(line);
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    const auto v = split(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < t.header.size(); ++i) row[t.header[i]] = i < v.size() ? v[i] : "";
    t.rows.push_back(row);
  }
  return t;
}

struct Chain {
  std::string dir;
  nlohmann::json report;
  Table truth, matched;
  int exit_code = -1;
  std::string err;
  ~Chain() {
    if (!dir.empty()) fs::remove_all(dir);
  }
};

// dgsim → dglogd --replay → dgkit events → dgkit match.
void RunChain(const std::string& name, const std::string& scenario, Chain* c) {
  c->dir = (fs::temp_directory_path() / ("dgkit_match_" + std::to_string(getpid()) + "_" + name))
               .string();
  fs::remove_all(c->dir);
  fs::create_directories(c->dir);
  std::ofstream(c->dir + "/s.toml") << scenario;
  const std::string sim = c->dir + "/sim", log = c->dir + "/log";
  auto r = RunCommand(Bin("tools/dgsim"), {"--scenario", c->dir + "/s.toml", "--out", sim});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCommand(Bin("firmware/dglogd"), {"--replay", sim, "--out", log});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCommand(Bin("ground/dgkit"), {"events", log, "--no-dr", "-o", c->dir + "/events.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCommand(Bin("ground/dgkit"),
                 {"match", "--images", sim + "/images.csv", "--events", c->dir + "/events.csv",
                  "-o", c->dir + "/image_events.csv", "--json", c->dir + "/match.json"});
  c->exit_code = r.exit_code;
  c->err = r.err;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream jf(c->dir + "/match.json");
  c->report = nlohmann::json::parse(jf, nullptr, false);
  ASSERT_FALSE(c->report.is_discarded());
  c->truth = ReadCsv(sim + "/truth/image_events.csv");
  c->matched = ReadCsv(c->dir + "/image_events.csv");
}

double Num(const std::string& s) {
  return std::stod(s);
}

// Every image with a trigger is in the output with its true trigger seq and edge times; every
// image of the card is matched; the misfires, the lost image's event and the shots without
// trigger are listed as the truth says.
void ExpectTruth(const Chain& c) {
  std::map<std::string, const std::map<std::string, std::string>*> truth_of;
  for (const auto& row : c.truth.rows) truth_of[row.at("image_id")] = &row;
  size_t on_card = 0, on_card_with_trigger = 0;
  std::set<long long> misfire_seqs, lost_trigger_seqs, hand_shoe_seqs;
  for (const auto& row : c.truth.rows) {
    const bool card = row.at("on_card") == "1";
    on_card += card;
    on_card_with_trigger += card && !row.at("trigger_seq").empty();
    if (row.at("kind") == "misfire") misfire_seqs.insert(std::stoll(row.at("trigger_seq")));
    if (!card && row.at("kind") != "misfire")
      lost_trigger_seqs.insert(std::stoll(row.at("trigger_seq")));
    if (row.at("trigger_seq").empty()) hand_shoe_seqs.insert(std::stoll(row.at("hotshoe_seq")));
  }
  EXPECT_EQ(c.report["images"].get<size_t>(), on_card);
  EXPECT_EQ(c.report["matched"].get<size_t>(), on_card);
  EXPECT_TRUE(c.report["unmatched_images"].empty()) << c.report["unmatched_images"];
  ASSERT_EQ(c.matched.rows.size(), on_card_with_trigger);
  double worst_hotshoe_us = 0, worst_trigger_us = 0;
  for (const auto& row : c.matched.rows) {
    const auto& t = *truth_of.at(row.at("image_id"));
    EXPECT_EQ(row.at("trigger_seq"), t.at("trigger_seq")) << row.at("image_id");
    worst_trigger_us = std::max(worst_trigger_us, 1e6 * std::abs(Num(row.at("t_trigger_gps_s")) -
                                                                 Num(t.at("t_trigger_gps_s"))));
    ASSERT_FALSE(row.at("t_hotshoe_gps_s").empty()) << row.at("image_id");
    worst_hotshoe_us = std::max(worst_hotshoe_us, 1e6 * std::abs(Num(row.at("t_hotshoe_gps_s")) -
                                                                 Num(t.at("t_hotshoe_gps_s"))));
  }
  // The clock model's GPS times of the edges (docs/accuracy.md: a few µs).
  EXPECT_LT(worst_trigger_us, 50.0);
  EXPECT_LT(worst_hotshoe_us, 50.0);
  std::set<long long> mis;
  for (const auto& m : c.report["misfires"]) {
    mis.insert(m["trigger_seq"].get<long long>());
    EXPECT_TRUE(m["image_id"].is_null());
  }
  EXPECT_EQ(mis, misfire_seqs);
  std::set<long long> unmatched_triggers, unmatched_shoe_only;
  for (const auto& e : c.report["unmatched_events"]) {
    if (e["trigger_seq"].is_null()) {
      unmatched_shoe_only.insert(e["hotshoe_seq"].get<long long>());
    } else {
      unmatched_triggers.insert(e["trigger_seq"].get<long long>());
    }
  }
  std::set<long long> want = misfire_seqs;
  want.insert(lost_trigger_seqs.begin(), lost_trigger_seqs.end());
  EXPECT_EQ(unmatched_triggers, want);
  EXPECT_TRUE(unmatched_shoe_only.empty());
  std::set<long long> shots;
  for (const auto& s : c.report["shots_without_trigger"]) {
    shots.insert(s["hotshoe_seq"].get<long long>());
    // Matched to the right image: the truth's image of that hot-shoe seq.
    std::string want_id;
    for (const auto& row : c.truth.rows)
      if (row.at("hotshoe_seq") == std::to_string(s["hotshoe_seq"].get<long long>()))
        want_id = row.at("image_id");
    EXPECT_EQ(s["image_id"], want_id);
  }
  EXPECT_EQ(shots, hand_shoe_seqs);
  std::printf(
      "%s: %zu images, %zu triggers, %zu hot-shoe edges, %zu matched; %zu misfires, %zu "
      "shots without trigger; offset %.3f s, residual rms %.3f s; edge times vs truth: "
      "trigger %.2f us, hot-shoe %.2f us (max)\n",
      c.dir.c_str(), c.report["images"].get<size_t>(), c.report["triggers"].get<size_t>(),
      c.report["hotshoe_edges"].get<size_t>(), c.report["matched"].get<size_t>(),
      c.report["misfires"].size(), c.report["shots_without_trigger"].size(),
      c.report["camera_clock"]["offset_s"].get<double>(),
      c.report["camera_clock"]["residual_rms_s"].get<double>(), worst_trigger_us, worst_hotshoe_us);
}

TEST(ImageMatchChain, MisfiresHandTestShotsAndALostImage) {
  Chain c;
  RunChain("hand",
           "preset = \"smoke\"\n[events]\nmisfire_images = [5, 17]\nmisfire_fraction = 0.05\n"
           "test_shots = 3\ntest_shot_start_s = 2.0\ntest_shot_interval_s = 2.5\n"
           "lost_images = [9]\n",
           &c);
  if (::testing::Test::HasFatalFailure()) return;
  ExpectTruth(c);
  EXPECT_EQ(c.report["shots_without_trigger"].size(), 3u);
  EXPECT_GE(c.report["misfires"].size(), 2u);
  // The default camera clock: 28884.6 s + 15 ppm since the start.
  EXPECT_NEAR(c.report["camera_clock"]["offset_s"].get<double>(), 28884.6, 0.1);
}

TEST(ImageMatchChain, TriggeredTestShotsAndACameraADayBehind) {
  Chain c;
  RunChain("day",
           "preset = \"smoke\"\n[events]\ntest_shots = 2\ntest_shot_trigger = true\n"
           "misfire_images = [12]\nlost_images = [20, 21]\n"
           // local time (UTC+8, GPS-UTC 13 s) set to the day before, 0.3 s off
           "camera_clock_offset_s = -57613.3\ncamera_clock_drift_ppm = -80\n",
           &c);
  if (::testing::Test::HasFatalFailure()) return;
  ExpectTruth(c);
  EXPECT_TRUE(c.report["shots_without_trigger"].empty());
  EXPECT_NEAR(c.report["camera_clock"]["offset_s"].get<double>(), -57613.3, 0.1);
}

TEST(ImageMatchChain, NothingToMatchIsExitOne) {
  const std::string d =
      (fs::temp_directory_path() / ("dgkit_match_" + std::to_string(getpid()) + "_none")).string();
  fs::create_directories(d);
  std::ofstream(d + "/events.csv") << "source,name,seq,mono_ns,t_gps_s,sd_s\n"
                                      "3,trigger,1,1,796480264.100000000,1e-6\n"
                                      "3,trigger,2,2,796480266.100000000,1e-6\n"
                                      "3,trigger,3,3,796480268.100000000,1e-6\n"
                                      "3,trigger,4,4,796480270.100000000,1e-6\n";
  std::ofstream(d + "/images.csv") << "image_id,file,datetime_original\n"
                                      "1,a,2005:04:02 20:00:00\n2,b,2005:04:02 20:00:37\n"
                                      "3,c,2005:04:02 20:02:18\n";
  auto r = RunCommand(Bin("ground/dgkit"), {"match", "--images", d + "/images.csv", "--events",
                                            d + "/events.csv", "-o", d + "/out.csv"});
  EXPECT_EQ(r.exit_code, 1);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("dgkit match: " + d + "/images.csv vs " + d +
                            "/events.csv: no camera-clock "
                            "offset matches two or more",
                        0),
            0u)
      << r.err;
  // A bad DateTimeOriginal names the file, the line and the field.
  std::ofstream(d + "/bad.csv") << "image_id,datetime_original\n1,2005:04:02 25:00:00\n";
  r = RunCommand(Bin("ground/dgkit"), {"match", "--images", d + "/bad.csv", "--events",
                                       d + "/events.csv", "-o", d + "/out.csv"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("dgkit match: " + d + "/bad.csv:2: field 'datetime_original'", 0), 0u)
      << r.err;
  r = RunCommand(Bin("ground/dgkit"), {"match", "--images", d + "/images.csv"});
  EXPECT_EQ(r.exit_code, 2);
  fs::remove_all(d);
}

}  // namespace
}  // namespace dgkit::calib

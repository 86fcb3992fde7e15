// ground/report (docs/report.md): the readers of calibrate.json / verify.json (required keys,
// errors naming the file and the key, extra keys ignored), report.json's tables and series, and
// the page's numbers equal to the JSON's.
#include <filesystem>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dgkit/report/plot.hpp"
#include "dgkit/report/report.hpp"
#include "report_fixtures.hpp"

using namespace dgkit::report;
using nlohmann::json;

namespace {

CalibrateSummary Calibrate(int n = 30) {
  auto c = ParseCalibrate(json::parse(reporttest::CalibrateJson(n)), "calibrate.json");
  EXPECT_TRUE(c.ok()) << c.message();
  return c.value();
}
VerifySummary Verify() {
  auto v = ParseVerify(json::parse(reporttest::kVerifyJson), "verify.json");
  EXPECT_TRUE(v.ok()) << v.message();
  return v.value();
}

// The text of the element with id `id` in the page ("" if none).
std::string Cell(const std::string& html, const std::string& id) {
  const std::string key = "id=\"" + id + "\">";
  const size_t a = html.find(key);
  if (a == std::string::npos) return "";
  const size_t b = html.find('<', a + key.size());
  return html.substr(a + key.size(), b - a - key.size());
}

// A cell's number equals v to the cell's printed decimals.
void ExpectCell(const std::string& html, const std::string& id, double v, int decimals) {
  const std::string text = Cell(html, id);
  ASSERT_FALSE(text.empty()) << "no cell " << id;
  const double shown = std::stod(text);
  EXPECT_LE(std::abs(shown - v), 0.5 * std::pow(10.0, -decimals) * (1 + 1e-9)) << id << " " << text;
  // And the decimals are the ones documented (docs/report.md).
  const size_t dot = text.find('.');
  ASSERT_NE(dot, std::string::npos) << id;
  EXPECT_EQ(static_cast<int>(text.size() - dot - 1), decimals) << id << " " << text;
}

}  // namespace

TEST(ReportInputs, CalibrateReadsEveryMethodInOrderAndIgnoresExtraKeys) {
  const CalibrateSummary c = Calibrate();
  ASSERT_EQ(c.methods.size(), 3u);
  EXPECT_EQ(c.methods[0].method, "traditional");
  EXPECT_EQ(c.methods[1].method, "paper");
  EXPECT_EQ(c.methods[2].method, "rigorous");
  EXPECT_FALSE(c.methods[0].dt_s.has_value());  // null: not estimated
  ASSERT_TRUE(c.methods[2].dt_s.has_value());
  EXPECT_DOUBLE_EQ(*c.methods[2].dt_s, 0.10003);
  EXPECT_DOUBLE_EQ(c.methods[2].sd_boresight_deg.z(), 0.00305);
  EXPECT_EQ(*c.methods[2].outliers, 2);
  EXPECT_EQ(c.flight, "calibration seed 7");
  EXPECT_EQ(*c.images_used, 58);
  ASSERT_EQ(c.left_out.size(), 2u);
  EXPECT_EQ(c.left_out[1].id, "IMG_0040");
  ASSERT_EQ(c.per_image.size(), 30u);
  EXPECT_EQ(c.per_image[3].lever_arm_b_m.size(), 3u);
  EXPECT_TRUE(c.observability_warning);
  EXPECT_NE(c.observability_message.find("opposite headings"), std::string::npos);
}

TEST(ReportInputs, CalibrateErrorsNameTheFileAndTheKey) {
  auto bad = [](const std::function<void(json&)>& edit) {
    json j = json::parse(reporttest::CalibrateJson(3));
    edit(j);
    auto c = ParseCalibrate(j, "cal.json");
    EXPECT_FALSE(c.ok());
    return c.ok() ? std::string() : c.message();
  };
  EXPECT_EQ(bad([](json& j) { j.erase("methods"); }), "cal.json: key 'methods': missing");
  EXPECT_EQ(bad([](json& j) { j["methods"]["rigorous"].erase("boresight_deg"); }),
            "cal.json: key 'methods.rigorous.boresight_deg': missing");
  EXPECT_EQ(bad([](json& j) {
              j["methods"]["paper"]["lever_arm_b_m"] = {1, 2};
            }),
            "cal.json: key 'methods.paper.lever_arm_b_m': expected an array of 3 numbers");
  EXPECT_EQ(bad([](json& j) { j["methods"]["paper"]["dt_s"] = "0.1"; }),
            "cal.json: key 'methods.paper.dt_s': expected a number, got string");
  EXPECT_EQ(bad([](json& j) { j["methods"]["paper"]["sd_boresight_deg"][1] = nullptr; }),
            "cal.json: key 'methods.paper.sd_boresight_deg[1]': expected a number, got null");
  EXPECT_EQ(bad([](json& j) { j["methods"] = json::object(); }),
            "cal.json: key 'methods': no method in it");
  EXPECT_EQ(bad([](json& j) { j["per_image"][2].erase("image_id"); }),
            "cal.json: key 'per_image[2].image_id': missing");
  EXPECT_EQ(bad([](json& j) { j["observability"]["warning"] = 1; }),
            "cal.json: key 'observability.warning': expected true or false, got number");
}

TEST(ReportInputs, VerifyReadsTablesPointsAndBudget) {
  const VerifySummary v = Verify();
  EXPECT_EQ(*v.stats.count, 5);
  EXPECT_DOUBLE_EQ(*v.stats.rms_m[k3d], 0.1888);
  EXPECT_DOUBLE_EQ(*v.stats.avg_m[k2d], 0.0955);
  ASSERT_TRUE(v.floor.has_value());
  EXPECT_DOUBLE_EQ(*v.floor->rms_m[k2d], 0.0269);
  EXPECT_FALSE(v.floor->avg_m[k2d].has_value());  // optional, absent
  ASSERT_EQ(v.points.size(), 5u);
  ASSERT_TRUE(v.points[2].en_m.has_value());
  EXPECT_DOUBLE_EQ(v.points[2].en_m->y(), 10.0);
  EXPECT_DOUBLE_EQ(v.points[4].err_enu_m.z(), -0.19);
  ASSERT_EQ(v.not_verified.size(), 1u);
  EXPECT_EQ(v.not_verified[0].id, "C06");
  ASSERT_EQ(v.budget.size(), 6u);
  EXPECT_DOUBLE_EQ(v.budget[1].impact_m[k2d], 0.0714);
}

TEST(ReportInputs, VerifyErrorsNameTheFileAndTheKey) {
  auto bad = [](const std::function<void(json&)>& edit) {
    json j = json::parse(reporttest::kVerifyJson);
    edit(j);
    auto v = ParseVerify(j, "v.json");
    EXPECT_FALSE(v.ok());
    return v.ok() ? std::string() : v.message();
  };
  EXPECT_EQ(bad([](json& j) { j.erase("rms_2d_m"); }), "v.json: key 'rms_2d_m': missing");
  EXPECT_EQ(bad([](json& j) { j.erase("count"); }), "v.json: key 'count': missing");
  EXPECT_EQ(bad([](json& j) { j["count"] = 2.5; }),
            "v.json: key 'count': expected an integer, got number");
  EXPECT_EQ(bad([](json& j) { j["floor"].erase("std_u_m"); }),
            "v.json: key 'floor.std_u_m': missing");
  EXPECT_EQ(bad([](json& j) { j["points"][1].erase("n_err_m"); }),
            "v.json: key 'points[1].n_err_m': missing");
  EXPECT_EQ(bad([](json& j) { j["budget"][0].erase("2d_m"); }),
            "v.json: key 'budget[0].2d_m': missing");
  EXPECT_EQ(bad([](json& j) { j["not_verified"] = "C06"; }),
            "v.json: key 'not_verified': expected an array, got string");
  EXPECT_EQ(bad([](json& j) { j = json::array(); }),
            "v.json: key '(top level)': expected an object");
}

TEST(ReportInputs, FilesThatDoNotParseNameTheByte) {
  const std::string dir = ::testing::TempDir() + "/report_parse";
  std::filesystem::create_directories(dir);
  reporttest::WriteText(dir + "/bad.json", "{\"count\": 5,\n \"rms_e_m\": 0.1,,}");
  auto v = ReadVerify(dir + "/bad.json");
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.message().rfind(dir + "/bad.json: byte ", 0), 0u) << v.message();
  EXPECT_NE(v.message().find("not JSON"), std::string::npos) << v.message();
  auto c = ReadCalibrate(dir + "/absent.json");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.message(), dir + "/absent.json: cannot open");
  // Found by calib_fuzz (docs/robustness.md): a number too large for a double is nlohmann's
  // out_of_range, which was not caught (std::terminate); now a refusal naming the file.
  reporttest::WriteText(dir + "/huge.json", "{\"count\": 4e444444}");
  auto h = ReadCalibrate(dir + "/huge.json");
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.message().rfind(dir + "/huge.json: not JSON", 0), 0u) << h.message();
}

TEST(ReportJson, TablesEqualTheInputs) {
  ReportInputs in;
  in.calibrate = Calibrate();
  in.verify = Verify();
  const json r = BuildReport(in);
  const json& t = r["calibration"]["table"];
  ASSERT_EQ(t.size(), 3u);
  EXPECT_TRUE(t[0]["dt_s"].is_null());
  EXPECT_DOUBLE_EQ(t[2]["dt_s"].get<double>(), 0.10003);
  EXPECT_DOUBLE_EQ(t[1]["sd_lever_arm_b_m"][2].get<double>(), 0.0219);
  EXPECT_TRUE(r["calibration"]["observability"]["warning"].get<bool>());
  EXPECT_DOUBLE_EQ(r["dg"]["stats"]["rms_m"]["2d"].get<double>(), 0.0983);
  EXPECT_DOUBLE_EQ(r["dg"]["floor"]["rms_m"]["3d"].get<double>(), 0.0613);
  EXPECT_TRUE(r["dg"]["floor"]["avg_m"]["2d"].is_null());
  EXPECT_EQ(r["dg"]["not_verified"][0]["point_id"], "C06");
  EXPECT_EQ(r["dg"]["budget"].size(), 6u);
  // The per-image series: one value per image and method, in calibrate.json's order.
  const json& la = r["series"]["lever_arm_per_image"];
  ASSERT_EQ(la["image_id"].size(), 30u);
  EXPECT_EQ(la["image_id"][4], "IMG_0014");
  EXPECT_NEAR(la["methods"]["traditional"]["x_m"][4].get<double>(),
              in.calibrate->per_image[4].lever_arm_b_m.at("traditional").x(), 1e-12);
  // Check points located from verify.json's e_m/n_m.
  const json& cp = r["series"]["check_point_errors"];
  EXPECT_TRUE(cp["located"].get<bool>());
  EXPECT_DOUBLE_EQ(cp["n_m"][3].get<double>(), 130.0);
  EXPECT_DOUBLE_EQ(cp["u_err_m"][4].get<double>(), -0.19);
}

TEST(ReportJson, MissingInputsAreListed) {
  ReportInputs in;
  in.verify = Verify();
  const json r = BuildReport(in);
  EXPECT_TRUE(r["calibration"].is_null());
  EXPECT_TRUE(r["inputs"]["pos"].is_null());
  EXPECT_TRUE(r["series"]["trajectory"].is_null());
  EXPECT_TRUE(r["series"]["pos_sigma"].is_null());
  std::string all;
  for (const auto& m : r["missing"]) all += m.get<std::string>() + "\n";
  EXPECT_NE(all.find("pos: not given (--pos)"), std::string::npos) << all;
  EXPECT_NE(all.find("calibrate: not given (--calibrate)"), std::string::npos) << all;
  EXPECT_NE(all.find("eops: not given (--eops)"), std::string::npos) << all;
  EXPECT_EQ(all.find("verify: not given"), std::string::npos) << all;
  // POS and EOPs without a frame: said, and the photo centres are not drawn in another frame.
  ReportInputs in2;
  in2.pos = reporttest::Lawnmower(2);
  in2.pos_file = "p.bin";
  std::vector<dgkit::photo::Eop> eops;
  for (const auto& e : reporttest::PhotoCentres(*in2.pos)) eops.push_back(e.eop);
  in2.eops = eops;
  const json r2 = BuildReport(in2);
  EXPECT_TRUE(r2["series"]["photo_centres"].is_null());
  EXPECT_EQ(r2["series"]["trajectory"]["frame"], "local ENU at the first POS sample");
  std::string all2;
  for (const auto& m : r2["missing"]) all2 += m.get<std::string>() + "\n";
  EXPECT_NE(all2.find("frame: not given (--frame or --origin)"), std::string::npos) << all2;
}

TEST(ReportJson, PosSeriesAreThinnedKeepingTheLargestSigma) {
  ReportInputs in;
  in.pos = reporttest::Lawnmower(4, 50.0);  // ~ 6000 samples
  in.pos_file = "p.bin";
  in.frame = dgkit::pos::MapFrame(reporttest::kOrigin);
  ReportOptions opt;
  opt.max_series_points = 500;
  const json r = BuildReport(in, opt);
  const auto& s = in.pos->samples;
  const json& tr = r["series"]["trajectory"];
  const size_t stride = tr["stride"].get<size_t>();
  EXPECT_EQ(stride, (s.size() + 499) / 500);
  EXPECT_LE(tr["e_m"].size(), 501u);
  // The first and last points are the first and last samples, in m.
  const dgkit::pos::MapFrame f(reporttest::kOrigin);
  EXPECT_NEAR(tr["e_m"][0].get<double>(), f.ToMap(s.front().r_e_m).x(), 1e-6);
  EXPECT_NEAR(tr["n_m"].back().get<double>(), f.ToMap(s.back().r_e_m).y(), 1e-6);
  // The sigma series holds the peak of the outage exactly.
  const json& ps = r["series"]["pos_sigma"];
  double peak = 0, peak_series = 0;
  for (const auto& x : s) peak = std::max(peak, dgkit::pos::SigmasOf(x).pos_ned_m.x());
  for (const auto& x : ps["sd_n_m"]) peak_series = std::max(peak_series, x.get<double>());
  EXPECT_NEAR(peak_series, peak, 1e-12);
  EXPECT_GT(peak, 0.3);  // the fixture's outage is there
  EXPECT_LE(ps["t_s"].size(), 500u);
}

TEST(ReportHtml, NumbersOnThePageEqualTheJson) {
  if (!FindGnuplot().ok()) GTEST_SKIP() << FindGnuplot().message();
  ReportInputs in;
  in.title = "Calibration <and> DG";
  in.calibrate = Calibrate();
  in.verify = Verify();
  in.pos = reporttest::Lawnmower(2);
  in.pos_file = "pos.bin";
  const json r = BuildReport(in);
  auto html = RenderHtml(r);
  ASSERT_TRUE(html.ok()) << html.message();
  const std::string& h = html.value();
  EXPECT_NE(h.find("<title>Calibration &lt;and&gt; DG</title>"), std::string::npos);
  for (const json& m : r["calibration"]["table"]) {
    const std::string id = "cal-" + m["method"].get<std::string>() + "-";
    for (const std::string pre : {"", "sd_"}) {
      if (m[pre + "dt_s"].is_null())
        EXPECT_EQ(Cell(h, id + pre + "dt_s"), "&mdash;");
      else
        ExpectCell(h, id + pre + "dt_s", m[pre + "dt_s"].get<double>(), 5);
      for (int k = 0; k < 3; ++k) {
        ExpectCell(h, id + pre + "lever_arm_b_m-" + std::to_string(k),
                   m[pre + "lever_arm_b_m"][k].get<double>(), 4);
        ExpectCell(h, id + pre + "boresight_deg-" + std::to_string(k),
                   m[pre + "boresight_deg"][k].get<double>(), 5);
      }
    }
  }
  const char* rows[3] = {"AVG", "STD", "RMS"};
  const char* keys[3] = {"avg_m", "std_m", "rms_m"};
  for (int row = 0; row < 3; ++row)
    for (int a = 0; a < 5; ++a) {
      const json& v = r["dg"]["stats"][keys[row]][kAxisKey[a]];
      ExpectCell(h, std::string("dg-") + rows[row] + "-" + kAxisKey[a], v.get<double>(), 4);
      const json& f = r["dg"]["floor"][keys[row]][kAxisKey[a]];
      if (f.is_null())
        EXPECT_EQ(Cell(h, std::string("floor-") + rows[row] + "-" + kAxisKey[a]), "&mdash;");
      else
        ExpectCell(h, std::string("floor-") + rows[row] + "-" + kAxisKey[a], f.get<double>(), 4);
    }
  EXPECT_EQ(Cell(h, "dg-count"), "5");
  for (int a = 0; a < 5; ++a) {
    const double ratio = r["dg"]["stats"]["rms_m"][kAxisKey[a]].get<double>() /
                         r["dg"]["floor"]["rms_m"][kAxisKey[a]].get<double>();
    EXPECT_DOUBLE_EQ(r["dg"]["rms_over_floor"][kAxisKey[a]].get<double>(), ratio);
    ExpectCell(h, std::string("ratio-") + kAxisKey[a], ratio, 2);
  }
  for (size_t i = 0; i < r["dg"]["budget"].size(); ++i)
    for (int a = 0; a < 5; ++a)
      ExpectCell(h, "budget-" + std::to_string(i) + "-" + kAxisKey[a],
                 r["dg"]["budget"][i][std::string(kAxisKey[a]) + "_m"].get<double>(), 4);
  EXPECT_NE(h.find("id=\"observability-warning\""), std::string::npos);
  EXPECT_NE(h.find("C06: seen by one image only (IMG_0102)"), std::string::npos);
  EXPECT_NE(h.find("IMG_0040: outlier (normalized residual 6.1)"), std::string::npos);
  // Drawn: trajectory, lever arm, check points, POS sigma; each an inline SVG, ids unique.
  for (const char* p :
       {"plot-trajectory", "plot-lever-arm", "plot-check-points", "plot-pos-sigma"}) {
    const size_t a = h.find(std::string("<figure id=\"") + p + "\">");
    ASSERT_NE(a, std::string::npos) << p;
    const size_t end = h.find("</figure>", a);
    EXPECT_NE(h.substr(a, end - a).find("<svg"), std::string::npos) << p;
  }
  std::regex id_re("id='([^']+)'");
  std::map<std::string, int> ids;
  for (auto it = std::sregex_iterator(h.begin(), h.end(), id_re); it != std::sregex_iterator();
       ++it)
    ++ids[(*it)[1]];
  EXPECT_GT(ids.size(), 20u);
  for (const auto& [id, n] : ids) EXPECT_EQ(n, 1) << id;
  // Self-contained: nothing loaded from anywhere.
  EXPECT_EQ(h.find(" src="), std::string::npos);
  EXPECT_EQ(h.find("<link"), std::string::npos);
  EXPECT_EQ(h.find("<?xml"), std::string::npos);
}

TEST(ReportHtml, MissingInputsAreSaidOnThePage) {
  if (!FindGnuplot().ok()) GTEST_SKIP() << FindGnuplot().message();
  ReportInputs in;
  in.calibrate = Calibrate(0);  // no per-image entries
  auto html = RenderHtml(BuildReport(in));
  ASSERT_TRUE(html.ok()) << html.message();
  const std::string& h = html.value();
  EXPECT_NE(h.find("id=\"dg-missing\">Not given: no verify.json (--verify)."), std::string::npos);
  EXPECT_NE(h.find("pos: not given (--pos): no trajectory plot, no POS sigma plot"),
            std::string::npos);
  EXPECT_NE(h.find("has no per_image entries"), std::string::npos);
  for (const char* p : {"plot-trajectory", "plot-lever-arm", "plot-check-points", "plot-pos-sigma"})
    EXPECT_NE(h.find(std::string("<figure id=\"") + p + "\" class=\"not-drawn\">"),
              std::string::npos)
        << p;
  EXPECT_EQ(h.find("<svg"), std::string::npos);
  EXPECT_NE(h.find("id=\"table-calibration\""), std::string::npos);
}

TEST(ReportPlot, GnuplotMissingNamesThePackage) {
  auto g = FindGnuplot("/nonexistent/gnuplot");
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.message().find("gnuplot-nox"), std::string::npos) << g.message();
  auto h = RenderHtml(BuildReport(ReportInputs{}), HtmlOptions{"/nonexistent/gnuplot"});
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.message().find("gnuplot-nox"), std::string::npos);
}

TEST(ReportHtml, RefusesADocumentThatIsNotAReport) {
  auto h = RenderHtml(json::object({{"title", "x"}}));
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.message().find("not a dgkit-report"), std::string::npos) << h.message();
}

TEST(ReportPlot, GnuplotErrorsAreReturned) {
  auto g = FindGnuplot();
  if (!g.ok()) GTEST_SKIP() << g.message();
  auto svg = GnuplotSvg(g.value(), "plot 'absent.dat' using 1:2", {}, 400, 300, "x-");
  ASSERT_FALSE(svg.ok());
  EXPECT_NE(svg.message().find("absent.dat"), std::string::npos) << svg.message();
  auto ok = GnuplotSvg(g.value(), "plot 'a.dat' using 1:2 with lines", {{"a.dat", "0 0\n1 1\n"}},
                       400, 300, "x-");
  ASSERT_TRUE(ok.ok()) << ok.message();
  EXPECT_EQ(ok->rfind("<svg", 0), 0u);
  EXPECT_NE(ok->find("id=\"x-gnuplot_canvas\""), std::string::npos);
}

TEST(ReportJson, CheckPointsLocatedFromThePointsFileWhenVerifyHasNoPositions) {
  json v = json::parse(reporttest::kVerifyJson);
  for (auto& p : v["points"]) {
    p.erase("e_m");
    p.erase("n_m");
  }
  ReportInputs in;
  in.verify = ParseVerify(v, "verify.json").value();
  json r = BuildReport(in);
  EXPECT_FALSE(r["series"]["check_point_errors"]["located"].get<bool>());
  EXPECT_FALSE(r["series"]["check_point_errors"].contains("e_m"));
  bool said = false;
  for (const auto& m : r["missing"])
    said = said || m.get<std::string>().find("give --points") != std::string::npos;
  EXPECT_TRUE(said) << r["missing"];
  std::vector<dgkit::photo::ObjectPoint> pts;
  for (int i = 1; i <= 5; ++i) {
    dgkit::photo::ObjectPoint p;
    p.id = "C0" + std::to_string(i);
    p.kind = dgkit::photo::PointKind::kCheck;
    p.xyz_m = Eigen::Vector3d(10.0 * i, -5.0 * i, 3.0);
    pts.push_back(p);
  }
  in.points = pts;
  in.points_file = "points.csv";
  r = BuildReport(in);
  const json& cp = r["series"]["check_point_errors"];
  ASSERT_TRUE(cp["located"].get<bool>());
  EXPECT_DOUBLE_EQ(cp["e_m"][3].get<double>(), 40.0);  // C04
  EXPECT_DOUBLE_EQ(cp["n_m"][3].get<double>(), -20.0);
  // One point unknown to both: not located (never a position made up).
  in.points->pop_back();
  r = BuildReport(in);
  EXPECT_FALSE(r["series"]["check_point_errors"]["located"].get<bool>());
}

// The paper's Table 4 from its Table 2 (traditional calibration): MMQG-600 -> MMQG-300 improves
// 2D 28.67 %, 3D 11.22 %; MMQG-600 -> ADIS16488-300 96.11 %, 135.93 %; ADIS16488-600 ->
// ADIS16488-300 28.93 %, 64.50 %.
TEST(ReportJson, ComparisonsReproduceThePapersTable4) {
  auto stats = [](double rms_2d, double rms_3d) {
    json v = json::parse(reporttest::kVerifyJson);
    v["rms_2d_m"] = rms_2d;
    v["rms_3d_m"] = rms_3d;
    return ParseVerify(v, "v.json").value();
  };
  ReportInputs in;
  in.verify = stats(7.2218, 8.8445);  // UAV-ADIS-300(24), traditional
  in.compare = {{"MMQG-600", stats(14.1628, 20.8672)},
                {"ADIS16488-600", stats(9.3113, 14.5489)},
                {"MMQG-300", stats(11.0075, 18.7615)}};
  const json r = BuildReport(in);
  const json& c = r["dg"]["compare"];
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0]["label"], "MMQG-600");
  EXPECT_NEAR(c[0]["improvement_2d_pct"].get<double>(), 96.11, 0.005);
  EXPECT_NEAR(c[0]["improvement_3d_pct"].get<double>(), 135.93, 0.005);
  EXPECT_NEAR(c[1]["improvement_2d_pct"].get<double>(), 28.93, 0.005);
  EXPECT_NEAR(c[1]["improvement_3d_pct"].get<double>(), 64.50, 0.005);
  EXPECT_NEAR(c[2]["improvement_2d_pct"].get<double>(), 52.42, 0.005);
  // The paper prints 112.12 for (18.7615 - 8.8445) / 8.8445 = 112.126 % (truncated, or from
  // unrounded RMS): the one figure of the six that is not rounded to 0.005.
  EXPECT_NEAR(c[2]["improvement_3d_pct"].get<double>(), 112.126, 0.0005);
  EXPECT_NEAR(*ImprovementRatePct(14.1628, 11.0075), 28.67, 0.005);
  EXPECT_NEAR(*ImprovementRatePct(20.8672, 18.7615), 11.22, 0.005);
  EXPECT_FALSE(ImprovementRatePct(1.0, 0.0).has_value());
  if (!FindGnuplot().ok()) return;
  auto html = RenderHtml(r);
  ASSERT_TRUE(html.ok()) << html.message();
  EXPECT_EQ(Cell(*html, "cmp-0-2d"), "96.11");
  EXPECT_EQ(Cell(*html, "cmp-2-3d"), "112.13");
}

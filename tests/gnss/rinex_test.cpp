// RINEX writers and readers (ground/gnss/rinex.hpp): round trips, RINEX 2.11 and 3.04 layouts,
// and the error messages for malformed lines (FILE:LINE: field 'X': reason).
#include "dgkit/gnss/rinex.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "gnss/gnss_test_util.hpp"

namespace dgkit::gnss {
namespace {

std::string Hdr(const std::string& content, const std::string& label) {
  std::string l = content;
  l.resize(60, ' ');
  return l + label + "\n";
}

std::string Field(double v, int lli = 0, int ssi = 0) {
  char b[32];
  std::snprintf(b, sizeof b, "%14.3f%c%c", v, lli ? '0' + lli : ' ', ssi ? '0' + ssi : ' ');
  return b;
}

GpsTime Cal(int y, int mo, int d, int h, int mi, int s, int64_t ns = 0) {
  return *FromGpsCalendar({y, mo, d, h, mi, s, ns});
}

ObsData SampleObs() {
  ObsData d;
  d.header.marker_name = "TEST";
  d.header.receiver_type = "u-blox";
  d.header.approx_r_e_m = {-3869309.8278, 3436565.4776, 3717365.8937};
  d.header.interval_s = 1;
  d.header.glonass_fcn[3] = 5;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 5; ++k) {
    ObsEpoch e;
    e.t = Cal(2020, 2, 29, 23, 59, 58) + int64_t{k} * 250'000'000 + 1'999'900;  // 0.1 us grid
    for (int s = 1; s <= 14; ++s) {
      SatObs so;
      so.sat = {s <= 10 ? System::kGps : (s <= 12 ? System::kGlonass : System::kGalileo),
                static_cast<uint8_t>(s)};
      SignalObs* a = so.FindOrAdd('1', so.sat.sys == System::kGalileo ? 'X' : 'C');
      // Values on the 0.001 grid, each the double nearest its decimal text.
      a->pr_m = (2.0e10 + std::round(u(rng) * 3e9)) / 1000.0;
      a->cp_cycles = (1.0e11 + std::round(u(rng) * 3e9)) / 1000.0;
      a->doppler_hz = std::round((u(rng) - 0.5) * 8e6) / 1000.0;
      a->cn0_dbhz = 30 + s;
      a->have = kHavePr | kHaveCp | kHaveDoppler | kHaveCn0;
      a->lli = static_cast<uint8_t>((k + s) % 4);
      if (s % 3 == 0) {  // a second, L2 signal on some satellites, phase only on half of them
        SignalObs* b = so.FindOrAdd('2', 'W');
        b->pr_m = (a->pr_m * 1000.0 + 3250.0) / 1000.0;
        b->have = kHavePr;
        if (s % 2 == 0) {
          b->cp_cycles = -123456.789;
          b->have |= kHaveCp;
        }
      }
      if (k == 2 && s == 4) a->have &= static_cast<uint8_t>(~kHaveDoppler);  // one missing value
      e.sats.push_back(so);
    }
    if (k == 3) e.rcv_clock_s = 1.25e-4;
    d.epochs.push_back(e);
  }
  return d;
}

TEST(GnssRinex, ObservationRoundTripKeepsEveryValueFlagAndTime) {
  const ObsData in = SampleObs();
  RinexWriteOptions w;
  w.date_utc = CalendarTime{2026, 1, 2, 3, 4, 5, 0};
  const std::string text = FormatRinexObs(in, w);
  EXPECT_NE(text.find("     3.04           OBSERVATION DATA    M: Mixed"), std::string::npos);
  EXPECT_NE(text.find("G    6 C1C L1C D1C S1C C2W L2W"), std::string::npos) << text.substr(0, 1500);
  EXPECT_NE(text.find("E    4 C1X L1X D1X S1X"), std::string::npos);
  EXPECT_NE(text.find("20260102 030405 UTC PGM / RUN BY / DATE"), std::string::npos);
  EXPECT_NE(text.find("> 2020 02 29 23 59 58.0019999  0 14"), std::string::npos);
  auto out = ParseRinexObs(text, "mem.obs");
  ASSERT_TRUE(out.ok()) << out.message();
  EXPECT_EQ(out->header.marker_name, "TEST");
  EXPECT_NEAR(out->header.approx_r_e_m.x(), in.header.approx_r_e_m.x(), 1e-4);
  EXPECT_EQ(out->header.glonass_fcn.at(3), 5);
  ASSERT_EQ(out->epochs.size(), in.epochs.size());
  for (size_t k = 0; k < in.epochs.size(); ++k) {
    const ObsEpoch& a = in.epochs[k];
    const ObsEpoch& b = out->epochs[k];
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.rcv_clock_s, b.rcv_clock_s);
    ASSERT_EQ(a.sats.size(), b.sats.size());
    for (size_t s = 0; s < a.sats.size(); ++s) {
      const SatObs& x = a.sats[s];
      const SatObs& y = b.sats[s];
      EXPECT_EQ(x.sat, y.sat);
      ASSERT_EQ(x.num_signals, y.num_signals) << x.sat.ToString();
      for (int g = 0; g < x.num_signals; ++g) {
        const SignalObs& p = x.signals[static_cast<size_t>(g)];
        const SignalObs* q = y.Find(p.band, p.attr);
        ASSERT_NE(q, nullptr);
        EXPECT_EQ(p.have, q->have) << x.sat.ToString() << " epoch " << k;
        // Values on the 0.001 grid read back exactly.
        EXPECT_EQ(p.has_pr() ? p.pr_m : 0, q->has_pr() ? q->pr_m : 0);
        EXPECT_EQ(p.has_cp() ? p.cp_cycles : 0, q->has_cp() ? q->cp_cycles : 0);
        EXPECT_EQ(p.has_doppler() ? p.doppler_hz : 0, q->has_doppler() ? q->doppler_hz : 0);
        EXPECT_EQ(p.has_cn0() ? p.cn0_dbhz : 0, q->has_cn0() ? q->cn0_dbhz : 0);
        EXPECT_EQ(p.has_cp() ? p.lli : 0, q->has_cp() ? q->lli : 0);
      }
    }
  }
}

TEST(GnssRinex, AnEmptyObservationSetIsStillAReadableFile) {
  // Found by the fuzzer: a file with no epochs needs SYS / # / OBS TYPES to be read back.
  const std::string text = FormatRinexObs(ObsData{});
  EXPECT_NE(text.find("G    1 C1C"), std::string::npos) << text;
  auto back = ParseRinexObs(text, "empty.obs");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_TRUE(back->epochs.empty());
  auto nav = ParseRinexNav(FormatRinexNav(NavStore{}), "empty.nav");
  ASSERT_TRUE(nav.ok()) << nav.message();
  EXPECT_EQ(nav->size(), 0u);
}

GpsEphemeris SampleEphemeris(int prn, int iode) {
  GpsEphemeris e;
  e.sat = {System::kGps, static_cast<uint8_t>(prn)};
  e.week = 2200;
  e.toe_s = 7200 * 3;
  e.toe = FromWeekTowSeconds(e.week, e.toe_s);
  e.toc = e.toe;
  e.af0_s = -1.74204818904e-4 * prn;
  e.af1_s_per_s = 3.86535248253e-12;
  e.af2_sps2 = 0;
  e.iode = iode;
  e.iodc = iode + 256;
  e.crs_m = 43.90625;
  e.delta_n_rps = 4.59411993496e-09;
  e.m0_rad = -0.942564574329;
  e.cuc_rad = 2.16066837311e-06;
  e.e = 0.00930214708205;
  e.cus_rad = 8.32043588161e-06;
  e.sqrt_a_sqrtm = 5153.68979454;
  e.cic_rad = 2.9057264328e-07;
  e.omega0_rad = 0.921939234653;
  e.cis_rad = 1.30385160446e-07;
  e.i0_rad = 0.947880657708;
  e.crc_m = 215.53125;
  e.omega_rad = -2.51112424128;
  e.omega_dot_rps = -8.10855203945e-09;
  e.idot_rps = -3.91444876679e-10;
  e.codes_on_l2 = 1;
  e.ura_m = 2.8;
  e.ura_index = 1;
  e.health = 0;
  e.tgd_s = -1.07102096081e-08;
  e.fit_interval_h = 4;
  e.t_transmit = e.toe - int64_t{7200} * kNsPerSecond - 600 * kNsPerSecond * 6;  // earlier week
  return e;
}

TEST(GnssRinex, NavigationRoundTripKeepsTwelveSignificantDigits) {
  NavStore nav;
  nav.Add(SampleEphemeris(18, 58));
  nav.Add(SampleEphemeris(5, 47));
  nav.iono.alpha = {1.1176e-8, 1.4901e-8, -5.9605e-8, -5.9605e-8};
  nav.iono.beta = {88064, 16384, -196608, -131072};
  nav.iono.valid = true;
  nav.utc = {1.862645149e-9, 1.509903313e-14, 147456, 2200, 18, 2185, 7, 18, true};
  nav.leap_seconds = 18;
  const std::string text = FormatRinexNav(nav);
  EXPECT_NE(
      text.find("GPSA    .1118D-07   .1490D-07  -.5960D-07  -.5960D-07       IONOSPHERIC CORR"),
      std::string::npos)
      << text.substr(0, 800);
  EXPECT_NE(
      text.find("G05 2022 03 06 06 00 00 -.871024094520D-03  .386535248253D-11  .000000000000D+00"),
      std::string::npos)
      << text.substr(0, 1500);
  auto back = ParseRinexNav(text, "mem.nav");
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->size(), 2u);
  EXPECT_TRUE(back->iono.valid);
  EXPECT_EQ(back->iono.beta[2], -196600.0);  // D12.4 keeps 4 digits
  EXPECT_EQ(back->utc.tot_s, 147456);
  EXPECT_EQ(back->leap_seconds, 18);
  for (int prn : {5, 18}) {
    const auto& a = nav.ForSat({System::kGps, static_cast<uint8_t>(prn)}).at(0);
    const auto& b = back->ForSat({System::kGps, static_cast<uint8_t>(prn)}).at(0);
    // D19.12 keeps 12 significant digits: a relative error below 5e-12.
    auto same12 = [](double x, double y) { return std::fabs(x - y) <= 5e-12 * std::fabs(x); };
    EXPECT_EQ(a.toc, b.toc);
    EXPECT_EQ(a.toe, b.toe);
    EXPECT_EQ(a.week, b.week);
    EXPECT_EQ(a.iode, b.iode);
    EXPECT_EQ(a.iodc, b.iodc);
    EXPECT_EQ(a.t_transmit, b.t_transmit)
        << FormatIso(ToGpsCalendar(a.t_transmit)) << " " << FormatIso(ToGpsCalendar(b.t_transmit));
    EXPECT_EQ(a.ura_index, b.ura_index);
    EXPECT_TRUE(same12(a.af0_s, b.af0_s));
    EXPECT_TRUE(same12(a.m0_rad, b.m0_rad));
    EXPECT_TRUE(same12(a.sqrt_a_sqrtm, b.sqrt_a_sqrtm));
    EXPECT_TRUE(same12(a.omega_dot_rps, b.omega_dot_rps));
    EXPECT_TRUE(same12(a.tgd_s, b.tgd_s));
    EXPECT_EQ(a.fit_interval_h, b.fit_interval_h);
  }
}

// A RINEX 2.11 file with what the format allows: 13 satellites (two list lines), 7 types (two
// observation lines per satellite), a blank system letter, an event with header records, a
// cycle-slip record, a receiver clock offset, CRLF line ends.
std::string Rinex211() {
  std::string t;
  t += Hdr("     2.11           OBSERVATION DATA    M (MIXED)", "RINEX VERSION / TYPE");
  t += Hdr("test", "MARKER NAME");
  t += Hdr(" -3976219.5082  3382372.5671  3652512.9849", "APPROX POSITION XYZ");
  t += Hdr("     7    C1    L1    L2    P2    D1    S1    P1", "# / TYPES OF OBSERV");
  t += Hdr("    30.000", "INTERVAL");
  t += Hdr("", "END OF HEADER");
  const char* sats = "G 3G07G08G11G19G20G24G28 13R01R02R03E11";
  char line[128];
  std::snprintf(line, sizeof line, " 05  4  2  0  0  0.0000000  0 13%.36s-0.000123456\n", sats);
  t += line;
  t += std::string(32, ' ') + "E11\n";
  for (int i = 0; i < 13; ++i) {
    const double base = 2.0e7 + 1000.0 * i;
    t += Field(base) + Field(1.0e8 + i, 1, 7) + Field(-2.5e7, 0, 5) + Field(base + 2.5) +
         Field(-1234.5 + i) + "\n";
    t += Field(40 + i) + (i == 5 ? std::string(16, ' ') : Field(base + 1.25)) + "\n";
  }
  // Event: 2 header records follow.
  t += " 05  4  2  0  0 15.0000000  4  2\n";
  t += Hdr("a comment inside the data", "COMMENT");
  t += Hdr("", "MARKER NAME");
  // Cycle-slip records: one satellite, to be ignored.
  t += " 05  4  2  0  0 20.0000000  6  1G03\n";
  t += Field(1) + Field(2) + "\n" + Field(3) + "\n";
  std::snprintf(line, sizeof line, " 05  4  2  0  0 30.0000000  0  2G03  7\n");
  t += line;
  t += Field(2.1e7) + Field(1.1e8) + "\n\n";
  t += Field(2.2e7) + "\n" + Field(33) + "\n";
  // CRLF everywhere.
  std::string crlf;
  for (char c : t) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  return crlf;
}

TEST(GnssRinex, Rinex211LayoutIsRead) {
  auto d = ParseRinexObs(Rinex211(), "t.11o");
  ASSERT_TRUE(d.ok()) << d.message();
  ASSERT_EQ(d->epochs.size(), 2u);
  const ObsEpoch& e = d->epochs[0];
  EXPECT_EQ(e.t, Cal(2005, 4, 2, 0, 0, 0));
  EXPECT_DOUBLE_EQ(e.rcv_clock_s, -0.000123456);
  ASSERT_EQ(e.sats.size(), 13u);
  EXPECT_EQ(e.sats[0].sat, (SatId{System::kGps, 3}));
  EXPECT_EQ(e.sats[8].sat, (SatId{System::kGps, 13}));  // " 13": blank letter = GPS
  EXPECT_EQ(e.sats[9].sat, (SatId{System::kGlonass, 1}));
  EXPECT_EQ(e.sats[12].sat, (SatId{System::kGalileo, 11}));
  // C1 L1 D1 S1 -> 1C, P1 -> 1W, P2 L2 -> 2W.
  const SatObs& g = e.sats[1];
  const SignalObs* c = g.Find('1', 'C');
  const SignalObs* w1 = g.Find('1', 'W');
  const SignalObs* w2 = g.Find('2', 'W');
  ASSERT_TRUE(c && w1 && w2);
  EXPECT_EQ(c->pr_m, 2.0e7 + 1000.0);
  EXPECT_EQ(c->cp_cycles, 1.0e8 + 1);
  EXPECT_EQ(c->lli, 1);
  EXPECT_EQ(c->ssi, 7);
  EXPECT_EQ(c->doppler_hz, -1233.5);
  EXPECT_EQ(c->cn0_dbhz, 41);
  EXPECT_EQ(w1->pr_m, 2.0e7 + 1000.0 + 1.25);
  EXPECT_EQ(w2->pr_m, 2.0e7 + 1000.0 + 2.5);
  EXPECT_EQ(w2->cp_cycles, -2.5e7);
  EXPECT_EQ(g.FirstWithPr('1'), c);        // C1 first: the file's order
  EXPECT_FALSE(e.sats[5].Find('1', 'W'));  // blank P1
  // GLONASS: P1 -> 1P, Galileo: everything X.
  EXPECT_TRUE(e.sats[9].Find('1', 'P'));
  EXPECT_TRUE(e.sats[12].Find('1', 'X'));
  // The epoch after the event and the cycle-slip records.
  const ObsEpoch& f = d->epochs[1];
  EXPECT_EQ(f.t, Cal(2005, 4, 2, 0, 0, 30));
  ASSERT_EQ(f.sats.size(), 2u);
  EXPECT_EQ(f.sats[1].sat, (SatId{System::kGps, 7}));
  EXPECT_EQ(f.sats[1].Find('1', 'C')->pr_m, 2.2e7);
  EXPECT_EQ(f.sats[1].Find('1', 'C')->cn0_dbhz, 33);
  EXPECT_EQ(f.sats[0].Find('1', 'C')->cp_cycles, 1.1e8);
}

struct BadCase {
  const char* what;
  std::string text;
  std::string expected;  // the whole message
};

std::string Good3Header() {
  std::string t;
  t += Hdr("     3.04           OBSERVATION DATA    G: GPS", "RINEX VERSION / TYPE");
  t += Hdr("G    3 C1C L1C S1C", "SYS / # / OBS TYPES");
  t += Hdr("", "END OF HEADER");
  return t;
}

TEST(GnssRinex, MalformedLinesNameFileLineAndField) {
  const std::string h3 = Good3Header();
  const std::string ep = "> 2008 05 26 05 59 29.9990000  0  1\n";
  std::vector<BadCase> cases = {
      {"value", h3 + ep + "G18" + Field(2e7) + " 1070665x5.435  " + "\n",
       "f.obs:5: field 'L1C of G18': not a number: '1070665x5.435'"},
      {"minute", h3 + "> 2008 05 26 05 5x 29.9990000  0  1\n",
       "f.obs:4: field 'epoch minute': not an integer: '5x'"},
      {"second", h3 + "> 2008 05 26 05 59 29.99.0000  0  1\n",
       "f.obs:4: field 'epoch second': not a number: '29.99.0000'"},
      {"flag", h3 + "> 2008 05 26 05 59 29.9990000  9  1\n",
       "f.obs:4: field 'epoch flag': not 0..6: '9'"},
      {"date", h3 + "> 2008 13 26 05 59 29.9990000  0  1\n",
       "f.obs:4: field 'epoch time': not a valid date/time: '> 2008 13 26 05 59 29.9990000'"},
      {"satellite", h3 + ep + "X18" + Field(2e7) + "\n",
       "f.obs:5: field 'satellite': bad satellite 'X18'"},
      {"system", h3 + ep + "R05" + Field(2e7) + "\n",
       "f.obs:5: field 'satellite': system of R05 has no SYS / # / OBS TYPES in the header"},
      {"lli", h3 + ep + "G18" + Field(2e7).substr(0, 14) + "x \n",
       "f.obs:5: field 'C1C of G18': bad LLI/signal strength flags 'x '"},
      {"truncated", h3 + "> 2008 05 26 05 59 29.9990000  0  2\n" + "G18" + Field(2e7) + "\n",
       "f.obs:5: field 'observations': the file ends inside an epoch (1 of 2 satellites)"},
      {"not epoch", h3 + "G18" + Field(2e7) + "\n",
       "f.obs:4: field 'epoch': expected an epoch line starting with '>', found 'G18  "
       "20000000.000'"},
      {"version", Hdr("     4.01           OBSERVATION DATA    G: GPS", "RINEX VERSION / TYPE"),
       "f.obs:1: field 'RINEX VERSION / TYPE': version 4.01 not supported (2.10-3.05)"},
      {"type", Hdr("     3.04           NAVIGATION DATA     G: GPS", "RINEX VERSION / TYPE"),
       "f.obs:1: field 'RINEX VERSION / TYPE': not an observation file (type 'N')"},
      {"no end", Hdr("     3.04           OBSERVATION DATA    G: GPS", "RINEX VERSION / TYPE"),
       "f.obs:1: field 'END OF HEADER': the file ends inside the header"},
      {"types",
       Hdr("     3.04           OBSERVATION DATA    G: GPS", "RINEX VERSION / TYPE") +
           Hdr("G    2 C1C L1", "SYS / # / OBS TYPES"),
       "f.obs:2: field 'SYS / # / OBS TYPES': bad observation type 'L1'"},
      {"approx",
       Hdr("     3.04           OBSERVATION DATA    G: GPS", "RINEX VERSION / TYPE") +
           Hdr(" -3976219.5082  3382372.56x1  3652512.9849", "APPROX POSITION XYZ"),
       "f.obs:2: field 'APPROX POSITION XYZ': not a number: '3382372.56x1'"},
  };
  for (const BadCase& c : cases) {
    auto r = ParseRinexObs(c.text, "f.obs");
    ASSERT_FALSE(r.ok()) << c.what;
    EXPECT_EQ(r.message(), c.expected) << c.what;
  }
  // RINEX 2: the satellite list and a value.
  std::string h2 = Hdr("     2.11           OBSERVATION DATA    G (GPS)", "RINEX VERSION / TYPE") +
                   Hdr("     2    C1    L1", "# / TYPES OF OBSERV") + Hdr("", "END OF HEADER");
  auto r = ParseRinexObs(h2 + " 05  4  2  0  0  0.0000000  0  1G3x\n", "g.05o");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "g.05o:4: field 'satellite list': bad satellite 'G3x'");
  r = ParseRinexObs(h2 + " 05  4  2  0  0  0.0000000  0  1G03\n" + Field(2e7) + "  -1.0e5\n",
                    "g.05o");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "g.05o:5: field 'L1 of G03': not a number: '-1.0e5'");
}

TEST(GnssRinex, MalformedNavigationLinesNameFileLineAndField) {
  NavStore nav;
  nav.Add(SampleEphemeris(18, 58));
  std::string text = FormatRinexNav(nav);
  // Break one field of the 4th orbit line (i0, Crc, omega, OMEGA DOT) and the toc minute.
  const size_t end_hdr = text.find("END OF HEADER");
  const size_t rec = text.find('\n', end_hdr) + 1;
  size_t line4 = rec;
  for (int i = 0; i < 4; ++i) line4 = text.find('\n', line4) + 1;
  std::string bad = text;
  bad[line4 + 4 + 19 + 10] = 'x';  // inside Crc
  auto r = ParseRinexNav(bad, "n.nav");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message().substr(0, 27), "n.nav:8: field 'Crc': not a");
  bad = text;
  bad[rec + 18] = 'x';  // toc minute "00" -> "x0"
  r = ParseRinexNav(bad, "n.nav");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "n.nav:4: field 'toc minute': not an integer: 'x0'");
  bad = text.substr(0, line4);
  r = ParseRinexNav(bad, "n.nav");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "n.nav:7: field 'i0': the file ends inside the record of G18");
  r = ParseRinexNav(Hdr("     2.10           G: GLONASS NAV DATA", "RINEX VERSION / TYPE"), "g.g");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(),
            "g.g:1: field 'RINEX VERSION / TYPE': not a GPS navigation file (type 'G')");
}

// Found by gnss_fuzz (docs/robustness.md): a GPS week of 16301 overflowed the nanosecond count of
// toe (UBSan, signed overflow); weeks outside 0..9999 are refused naming the field.
TEST(GnssRinex, FuzzGpsWeekBeyond9999IsRefused) {
  NavStore nav;
  nav.Add(SampleEphemeris(18, 58));
  const std::string text = FormatRinexNav(nav);
  const size_t rec = text.find('\n', text.find("END OF HEADER")) + 1;
  size_t line5 = rec;
  for (int i = 0; i < 5; ++i) line5 = text.find('\n', line5) + 1;
  std::string bad = text;
  bad.replace(line5 + 4 + 2 * 19, 19, " 1.630100000000D+04");  // orbit line 5, field 3: week
  auto r = ParseRinexNav(bad, "n.nav");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message().rfind("n.nav:", 0), 0u) << r.message();
  EXPECT_NE(r.message().find("field 'GPS week': not a GPS week (0 to 9999)"), std::string::npos)
      << r.message();
}

TEST(GnssRinex, DecimalFieldsReadToTheNearestDouble) {
  // The reader's exact decimal path must agree with strtod on every F14.3 value.
  std::mt19937_64 rng(11);
  std::string h3 = Good3Header();
  for (int i = 0; i < 2000; ++i) {
    const double v = static_cast<double>(rng() % 4000000000000ULL) / 1000.0 - 1e9 + 1;
    char b[32];
    std::snprintf(b, sizeof b, "%14.3f", v);
    auto d = ParseRinexObs(h3 + "> 2008 05 26 05 59 29.9990000  0  1\nG01" + b + "\n", "m");
    ASSERT_TRUE(d.ok()) << d.message();
    ASSERT_EQ(d->epochs[0].sats[0].signals[0].pr_m, std::strtod(b, nullptr)) << b;
  }
}

}  // namespace
}  // namespace dgkit::gnss

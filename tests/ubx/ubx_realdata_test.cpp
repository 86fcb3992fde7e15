// UBX against real receiver captures and the peers' decodes of them:
// - ubx_20080526.ubx (u-blox 6 timing, RXM-RAW/SFRB) vs RTKLIB convbin's RINEX 3.04 obs,
// - ublox-neo-m8t.log (RXM-RAWX) and ublox-aek-4t.log (Antaris 4) vs gpsd's .chk JSON,
// - streaming: 1-byte, random and whole chunking give identical results on every file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "dgkit/common/bytes.hpp"
#include "dgkit/common/time.hpp"
#include "dgkit/common/ubx.hpp"
#include "dgkit/common/ubx_messages.hpp"
#include "test_paths.hpp"
#include "ubx/ubx_test_util.hpp"

namespace dgkit::ubx {
namespace {

using testing::ReadFileBytes;
using testing::Recording;
using testing::RunFramer;

const std::string kDataDir = DGKIT_DATA_DIR;
const std::string kRtklibUbx = kDataDir + "/gnss/rtklib-ubx/ubx_20080526.ubx";
const std::string kRtklibObs = kDataDir + "/gnss/rtklib-ubx/ubx_20080526.obs";
const std::string kNeoM8t = kDataDir + "/gnss/gpsd/ublox-neo-m8t.log";
const std::string kAek4t = kDataDir + "/gnss/gpsd/ublox-aek-4t.log";

#define DGKIT_REQUIRE_FILE(var, path)                                   \
  auto var##_opt = ReadFileBytes(path);                                 \
  if (!var##_opt) GTEST_SKIP() << "real data file missing: " << (path); \
  const std::vector<uint8_t>& var = *var##_opt

// ---------------------------------------------------------------------------------------------
// A test-only RINEX 3 observation reader, just enough for convbin's output (not the product's
// RINEX reader): epochs "> yyyy mm dd hh mm ss.sssssss flag n", then one line per satellite of
// F14.3 value, LLI digit, signal-strength digit per observation type.

struct RinexField {
  std::string text;  // the F14.3 field trimmed; empty if blank
  char lli = ' ';
};
struct RinexSat {
  std::string id;  // "G18", "S29"
  std::vector<RinexField> fields;
};
struct RinexEpoch {
  GpsTime time;
  int flag = 0;
  std::vector<RinexSat> sats;
};

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(' ');
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(' ') - a + 1);
}

std::vector<RinexEpoch> ReadRinex3Obs(const std::string& path, std::vector<std::string>* types) {
  std::ifstream in(path);
  std::string line;
  std::vector<RinexEpoch> epochs;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      if (line.find("SYS / # / OBS TYPES") != std::string::npos && line[0] == 'G') {
        std::istringstream ss(line.substr(1, 59));
        int n = 0;
        ss >> n;
        for (int i = 0; i < n; ++i) {
          std::string t;
          ss >> t;
          types->push_back(t);
        }
      }
      if (line.find("END OF HEADER") != std::string::npos) header = false;
      continue;
    }
    if (line.empty()) continue;
    if (line[0] == '>') {
      CalendarTime c;
      c.year = std::stoi(line.substr(2, 4));
      c.month = std::stoi(line.substr(7, 2));
      c.day = std::stoi(line.substr(10, 2));
      c.hour = std::stoi(line.substr(13, 2));
      c.minute = std::stoi(line.substr(16, 2));
      c.second = std::stoi(line.substr(19, 2));
      c.nanosecond = std::stoll(line.substr(22, 7)) * 100;  // 7 fraction digits
      RinexEpoch e;
      e.time = *FromGpsCalendar(c);
      e.flag = std::stoi(line.substr(31, 1));
      epochs.push_back(e);
      continue;
    }
    RinexSat s;
    s.id = line.substr(0, 3);
    for (size_t k = 0; k < types->size(); ++k) {
      const size_t at = 3 + 16 * k;
      RinexField f;
      if (at < line.size()) {
        f.text = Trim(line.substr(at, 14));
        if (at + 14 < line.size()) f.lli = line[at + 14];
      }
      s.fields.push_back(f);
    }
    epochs.back().sats.push_back(s);
  }
  return epochs;
}

// Thousandths in a printed F14.3 value, exactly (no floating point).
int64_t PrintedMillis(const std::string& text) {
  const size_t dot = text.find('.');
  const bool neg = text[0] == '-';
  const std::string ip = text.substr(neg ? 1 : 0, dot - (neg ? 1 : 0));
  const std::string fp = text.substr(dot + 1);
  EXPECT_EQ(fp.size(), 3u) << text;
  const int64_t m = std::stoll(ip) * 1000 + std::stoll(fp);
  return neg ? -m : m;
}

// Compares a value with its F14.3 print: round(v, 3 decimals) must equal the printed value.
// Exactly: v*1000 is computed in long double (64-bit significand holds the 53 x 10 bit product
// exactly), so |v*1000 - N| < 0.5 is decided without rounding. An exact half is a tie; printf
// (glibc) rounds the exact binary value to nearest with ties to even, so the even neighbour is
// expected. Returns false on mismatch; counts ties.
bool MatchesPrinted3(double v, const std::string& text, int* ties) {
  const long double scaled = static_cast<long double>(v) * 1000.0L;
  const int64_t n = PrintedMillis(text);
  const long double d = scaled - static_cast<long double>(n);
  if (std::fabs(d) < 0.5L) return true;
  if (std::fabs(d) == 0.5L) {
    ++*ties;
    return n % 2 == 0;
  }
  return false;
}

TEST(UbxRealData, RtklibUbx20080526CountsTailAndNmeaGarbage) {
  DGKIT_REQUIRE_FILE(data, kRtklibUbx);
  const Recording r = RunFramer(data, 0);
  std::map<std::string, int> counts;
  int decode_failures = 0;
  for (const auto& f : r.frames) {
    ++counts[MessageName(f.cls, f.id)];
    const auto payload = std::span<const uint8_t>(f.bytes).subspan(6, f.bytes.size() - 8);
    if (UbxToJson(f.cls, f.id, payload).contains("error")) ++decode_failures;
  }
  EXPECT_EQ(counts["RXM-RAW"], 242);
  EXPECT_EQ(counts["RXM-SFRB"], 842);
  EXPECT_EQ(counts.size(), 2u);
  EXPECT_EQ(decode_failures, 0);
  EXPECT_EQ(r.stats.checksum_errors, 0u);
  EXPECT_EQ(r.stats.oversize_lengths, 0u);
  // The file is cut at 256 KiB inside its last frame.
  ASSERT_TRUE(r.tail.has_value());
  EXPECT_EQ(r.tail->offset + r.tail->bytes_present, data.size());
  EXPECT_LT(r.tail->bytes_present, r.tail->frame_bytes);
  EXPECT_EQ(data[r.tail->offset], kSync1);
  std::printf("truncated tail at offset %llu: %llu of %llu bytes\n",
              static_cast<unsigned long long>(r.tail->offset),
              static_cast<unsigned long long>(r.tail->bytes_present),
              static_cast<unsigned long long>(r.tail->frame_bytes));

  // Garbage is exactly the NMEA between frames: every gap between frames (and before the first)
  // is a run of complete "$...*hh\r\n" sentences with valid NMEA checksums.
  uint64_t pos = 0;
  uint64_t nmea_bytes = 0;
  int sentences = 0;
  auto check_gap = [&](uint64_t from, uint64_t to) {
    std::string gap(data.begin() + static_cast<std::ptrdiff_t>(from),
                    data.begin() + static_cast<std::ptrdiff_t>(to));
    size_t i = 0;
    while (i < gap.size()) {
      ASSERT_EQ(gap[i], '$') << "non-NMEA garbage at offset " << from + i;
      const size_t star = gap.find('*', i);
      ASSERT_NE(star, std::string::npos);
      ASSERT_LE(star + 5, gap.size()) << "sentence cut at offset " << from + i;
      uint8_t x = 0;
      for (size_t k = i + 1; k < star; ++k) x ^= static_cast<uint8_t>(gap[k]);
      EXPECT_EQ(std::stoi(gap.substr(star + 1, 2), nullptr, 16), x) << "at " << from + i;
      EXPECT_EQ(gap.substr(star + 3, 2), "\r\n");
      i = star + 5;
      ++sentences;
    }
    nmea_bytes += to - from;
  };
  for (const auto& f : r.frames) {
    check_gap(pos, f.offset);
    pos = f.offset + f.bytes.size();
  }
  check_gap(pos, r.tail->offset);
  EXPECT_EQ(r.stats.garbage_bytes, nmea_bytes);
  EXPECT_GT(sentences, 0);
  std::printf("garbage: %llu bytes = %d NMEA sentences\n",
              static_cast<unsigned long long>(r.stats.garbage_bytes), sentences);
}

TEST(UbxRealData, RtklibSfrbGpsTopByteIsSignExtensionSbasIsData) {
  // The facts behind the RXM-SFRB word handling (docs/ubx.md): for GPS subframes the top byte of
  // every word is the sign extension of bit 23 (no data, masked); for SBAS messages it is not
  // (the message uses all 32 bits, kept).
  DGKIT_REQUIRE_FILE(data, kRtklibUbx);
  const Recording r = RunFramer(data, 0);
  int gps_words = 0, sbas_words = 0, sbas_not_sign_ext = 0;
  for (const auto& f : r.frames) {
    if (f.cls != kRxmSfrb.cls || f.id != kRxmSfrb.id) continue;
    const auto d = DecodeRxmSfrb(std::span<const uint8_t>(f.bytes).subspan(6, 42));
    ASSERT_TRUE(d.ok());
    for (int i = 0; i < 10; ++i) {
      const uint32_t w = bytes::LoadLE<uint32_t>(&f.bytes[6 + 2 + 4 * i]);
      EXPECT_EQ(d->raw_words[static_cast<size_t>(i)], w);
      const bool sign_ext = (w >> 24) == ((w & 0x800000u) ? 0xFFu : 0x00u);
      if (d->is_sbas()) {
        ++sbas_words;
        sbas_not_sign_ext += !sign_ext;
        EXPECT_EQ(d->words[static_cast<size_t>(i)], w);
      } else {
        ++gps_words;
        EXPECT_TRUE(sign_ext) << "GPS svid " << int{d->svid} << " word " << i;
        EXPECT_EQ(d->words[static_cast<size_t>(i)], w & 0x00FFFFFFu);
      }
    }
  }
  EXPECT_EQ(gps_words + sbas_words, 8420);
  EXPECT_GT(gps_words, 0);
  EXPECT_GT(sbas_not_sign_ext, 0);
  std::printf("RXM-SFRB: %d GPS words (all sign-extended), %d SBAS words (%d not)\n", gps_words,
              sbas_words, sbas_not_sign_ext);
}

TEST(UbxRealData, RtklibObsEqualsOurRxmRawToPrintedPrecision) {
  DGKIT_REQUIRE_FILE(data, kRtklibUbx);
  std::ifstream probe(kRtklibObs);
  if (!probe) GTEST_SKIP() << "real data file missing: " << kRtklibObs;
  std::vector<std::string> types;
  const auto rinex = ReadRinex3Obs(kRtklibObs, &types);
  ASSERT_EQ(types, (std::vector<std::string>{"C1C", "L1C", "D1C", "S1C"}));
  ASSERT_EQ(rinex.size(), 237u);

  // Our epochs, keyed by GPS time.
  const Recording r = RunFramer(data, 0);
  std::vector<RxmRaw> ours;
  for (const auto& f : r.frames) {
    if (f.cls != kRxmRaw.cls || f.id != kRxmRaw.id) continue;
    auto d = DecodeRxmRaw(std::span<const uint8_t>(f.bytes).subspan(6, f.bytes.size() - 8));
    ASSERT_TRUE(d.ok()) << d.message();
    ours.push_back(std::move(*d));
  }
  ASSERT_EQ(ours.size(), 242u);
  std::map<int64_t, size_t> by_time;
  for (size_t i = 0; i < ours.size(); ++i) {
    const GpsTime t = FromWeekTow(ours[i].week, int64_t{ours[i].itow_ms} * 1'000'000);
    by_time[t.ns] = i;
  }

  std::map<std::string, int> prev_lli;  // receiver lli of each satellite's previous epoch
  int compared = 0, ties = 0, mismatches = 0, slip_carried = 0;
  std::vector<size_t> matched_indices;
  for (const auto& e : rinex) {
    EXPECT_EQ(e.flag, 0);
    auto it = by_time.find(e.time.ns);
    ASSERT_NE(it, by_time.end()) << "RINEX epoch " << FormatIso(ToGpsCalendar(e.time))
                                 << " has no RXM-RAW";
    // convbin writes the receiver time tag as is: x.999 s.
    EXPECT_EQ(e.time.ns % kNsPerSecond, 999'000'000);
    const RxmRaw& raw = ours[it->second];
    matched_indices.push_back(it->second);
    ASSERT_EQ(e.sats.size(), raw.sats.size()) << FormatIso(ToGpsCalendar(e.time));
    for (const auto& rs : e.sats) {
      // G = GPS PRN; S = SBAS PRN - 100 (RTKLIB maps PRN >= 120 to SBAS).
      const int prn = std::stoi(rs.id.substr(1)) + (rs.id[0] == 'S' ? 100 : 0);
      const RxmRawSat* sat = nullptr;
      for (const auto& s : raw.sats) {
        if (s.sv == prn) sat = &s;
      }
      ASSERT_NE(sat, nullptr) << rs.id << " at " << FormatIso(ToGpsCalendar(e.time));
      const double values[4] = {sat->pr_m, sat->cp_cycles, sat->doppler_hz,
                                static_cast<double>(sat->cno_dbhz)};
      for (int k = 0; k < 4; ++k) {
        const auto& field = rs.fields[static_cast<size_t>(k)];
        ++compared;
        if (field.text.empty()) {
          // convbin leaves a value blank when it is 0 (no observation).
          EXPECT_EQ(values[k], 0.0) << rs.id << " " << types[static_cast<size_t>(k)];
          continue;
        }
        const int ties_before = ties;
        const bool match = MatchesPrinted3(values[k], field.text, &ties);
        if (ties != ties_before) {
          std::printf("exact tie: %s %s at %s: value %.6f printed %s (half to even)\n",
                      rs.id.c_str(), types[static_cast<size_t>(k)].c_str(),
                      FormatIso(ToGpsCalendar(e.time)).c_str(), values[k], field.text.c_str());
        }
        if (!match) {
          ++mismatches;
          char ourtext[64];
          std::snprintf(ourtext, sizeof ourtext, "%.6f", values[k]);
          ADD_FAILURE() << rs.id << " " << types[static_cast<size_t>(k)] << " at "
                        << FormatIso(ToGpsCalendar(e.time)) << ": RINEX " << field.text << ", ours "
                        << ourtext;
        }
      }
      // LLI on the phase. convbin prints the receiver's lli and may add the slip bit 0: always on
      // a satellite's first epoch in the output; and on some (not all) epochs right after a
      // receiver-flagged slip. The second is convbin's own bookkeeping, not in the UBX data;
      // docs/ubx.md lists the cases. We check: every receiver bit is printed, extra bits are bit
      // 0 only, and they appear only where those two rules allow.
      const int lli_printed = rs.fields[1].lli == ' ' ? 0 : rs.fields[1].lli - '0';
      const bool first = !prev_lli.count(rs.id);
      const bool after_slip = !first && (prev_lli[rs.id] & 1);
      const int extra = lli_printed & ~sat->lli;
      const std::string at = rs.id + " at " + FormatIso(ToGpsCalendar(e.time));
      EXPECT_EQ(lli_printed & sat->lli, sat->lli) << at;
      EXPECT_EQ(extra & ~1, 0) << at;
      if (first) {
        EXPECT_EQ(extra, 1) << at;
      } else if (extra != 0) {
        EXPECT_TRUE(after_slip) << at << ": slip bit added without a receiver slip before";
        ++slip_carried;
        std::printf("convbin added the slip bit after a receiver slip: %s (receiver lli %d)\n",
                    at.c_str(), sat->lli);
      } else if (after_slip) {
        std::printf(
            "convbin did not add the slip bit after a receiver slip: %s (receiver lli %d)\n",
            at.c_str(), sat->lli);
      }
      prev_lli[rs.id] = sat->lli;
    }
  }
  // RTKLIB dropped exactly our first 5 epochs; all the others are there, in order.
  ASSERT_EQ(matched_indices.size(), 237u);
  for (size_t i = 0; i < matched_indices.size(); ++i) EXPECT_EQ(matched_indices[i], i + 5);
  EXPECT_EQ(mismatches, 0);
  std::printf(
      "compared %d RINEX values with our RXM-RAW: %d mismatches, %d exact ties (ties to even), "
      "%d LLI slip bits carried to the next epoch\n",
      compared, mismatches, ties, slip_carried);
}

// ---------------------------------------------------------------------------------------------
// gpsd

std::vector<nlohmann::json> ReadChk(const std::string& path, const std::string& cls) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '{') continue;
    auto j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded() && j.value("class", "") == cls) out.push_back(std::move(j));
  }
  return out;
}

// gpsd prints these with "%f": equal to the print iff the 6-decimal print parses back to the
// same double (distinct 6-decimal strings below 1e9 are distinct doubles).
bool MatchesPrinted6(double ours, double printed) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", ours);
  return std::strtod(buf, nullptr) == printed;
}

// gpsd's RINEX-like observation code for (gnssId, sigId) (drivers/driver_ubx.c, rxm_rawx).
std::string GpsdObsCode(uint8_t gnss, uint8_t sig) {
  switch (gnss) {
    case 0:
      return sig == 3 ? "L2C" : sig == 4 ? "L2X" : "L1C";
    case 1:
      return "L1C";
    case 2:
      return sig == 1 ? "L1B" : sig == 5 ? "L7I" : sig == 6 ? "L7Q" : "L1C";
    case 3:
      return sig == 1 ? "L2I" : sig == 2 ? "L7Q" : sig == 3 ? "L7I" : "L2Q";
    case 5:
      return sig == 4 ? "L2S" : sig == 5 ? "L2L" : "L1C";
    case 6:
      return sig == 2 ? "L2C" : "L1C";
    default:
      return "";
  }
}

TEST(UbxRealData, GpsdNeoM8tRawxEqualsChk) {
  DGKIT_REQUIRE_FILE(file, kNeoM8t);
  std::ifstream probe(kNeoM8t + ".chk");
  if (!probe) GTEST_SKIP() << "real data file missing: " << kNeoM8t << ".chk";
  const size_t skip = testing::LeadingCommentLength(file);
  const auto data = std::span<const uint8_t>(file).subspan(skip);
  const Recording r = RunFramer(data, 0, 0, 0, skip);
  EXPECT_EQ(r.stats.checksum_errors, 0u);
  EXPECT_EQ(r.stats.garbage_bytes, 0u);
  std::vector<RxmRawx> ours;
  for (const auto& f : r.frames) {
    if (f.cls != kRxmRawx.cls || f.id != kRxmRawx.id) continue;
    auto d = DecodeRxmRawx(std::span<const uint8_t>(f.bytes).subspan(6, f.bytes.size() - 8));
    ASSERT_TRUE(d.ok()) << d.message();
    ours.push_back(std::move(*d));
  }
  ASSERT_EQ(ours.size(), 39u);
  ASSERT_TRUE(r.tail.has_value());  // a 40th RXM-RAWX is cut by the end of the log
  EXPECT_EQ(MessageName(data[r.tail->offset - skip + 2], data[r.tail->offset - skip + 3]),
            "RXM-RAWX");

  // gpsd's time: UTC = GPS epoch (Unix 315964800) + week + rcvTow - leapS; nsec = the fraction
  // of rcvTow truncated to ns (gpsd DTOTS: modf then cast).
  std::map<std::pair<int64_t, int64_t>, size_t> by_time;
  for (size_t i = 0; i < ours.size(); ++i) {
    double ip = 0;
    const double frac = std::modf(ours[i].rcv_tow_s, &ip);
    const int64_t sec =
        315964800 + int64_t{ours[i].week} * 604800 + static_cast<int64_t>(ip) - ours[i].leap_s;
    by_time[{sec, static_cast<int64_t>(frac * 1e9)}] = i;
  }
  const auto chk = ReadChk(kNeoM8t + ".chk", "RAW");
  ASSERT_FALSE(chk.empty());
  std::map<size_t, int> copies;
  int measurements = 0, phases = 0;
  for (const auto& j : chk) {
    auto it = by_time.find({j["time"].get<int64_t>(), j["nsec"].get<int64_t>()});
    ASSERT_NE(it, by_time.end()) << "chk RAW at " << j["time"] << " has no RXM-RAWX";
    ++copies[it->second];
    const RxmRawx& x = ours[it->second];
    const auto& rd = j["rawdata"];
    ASSERT_EQ(rd.size(), x.meas.size());
    for (size_t k = 0; k < rd.size(); ++k) {
      const auto& g = rd[k];
      const auto& m = x.meas[k];
      const std::string where =
          "epoch " + std::to_string(it->second) + " meas " + std::to_string(k);
      EXPECT_EQ(g["gnssid"], m.gnss_id) << where;
      // gpsd gives SBAS svid - 100 (the RINEX number).
      EXPECT_EQ(g["svid"], m.gnss_id == 1 ? m.sv_id - 100 : m.sv_id) << where;
      EXPECT_EQ(g["snr"], m.cno_dbhz) << where;
      EXPECT_EQ(g["locktime"], m.locktime_ms) << where;
      EXPECT_EQ(g["obs"], GpsdObsCode(m.gnss_id, m.sig_id)) << where;
      EXPECT_EQ(g["lli"], m.locktime_ms == 0 ? 2 : 0) << where;  // gpsd: possible slip
      EXPECT_EQ(g.contains("pseudorange"), m.pr_valid()) << where;
      if (g.contains("pseudorange")) {
        EXPECT_TRUE(MatchesPrinted6(m.pr_m, g["pseudorange"].get<double>())) << where;
      }
      const bool phase = m.cp_valid() && m.cp_stdev <= 5;  // gpsd's rule (RTKLIB's too)
      EXPECT_EQ(g.contains("carrierphase"), phase) << where;
      if (g.contains("carrierphase")) {
        EXPECT_TRUE(MatchesPrinted6(m.cp_cycles, g["carrierphase"].get<double>())) << where;
        ++phases;
      }
      EXPECT_TRUE(MatchesPrinted6(m.doppler_hz, g["doppler"].get<double>())) << where;
      ++measurements;
    }
  }
  // Every one of our epochs is in the .chk.
  EXPECT_EQ(copies.size(), ours.size());
  std::printf("gpsd .chk: %zu RAW objects for %zu epochs, %d measurements (%d with phase)\n",
              chk.size(), ours.size(), measurements, phases);
}

TEST(UbxRealData, GpsdAek4tCountsAndNavSolEqualsChk) {
  DGKIT_REQUIRE_FILE(file, kAek4t);
  std::ifstream probe(kAek4t + ".chk");
  if (!probe) GTEST_SKIP() << "real data file missing: " << kAek4t << ".chk";
  const size_t skip = testing::LeadingCommentLength(file);
  const Recording r = RunFramer(std::span<const uint8_t>(file).subspan(skip), 0, 0, 0, skip);
  EXPECT_EQ(r.stats.checksum_errors, 0u);
  std::map<std::string, int> counts;
  std::vector<NavSol> sols;
  for (const auto& f : r.frames) {
    const std::string name = MessageName(f.cls, f.id);
    ++counts[name];
    const auto payload = std::span<const uint8_t>(f.bytes).subspan(6, f.bytes.size() - 8);
    EXPECT_FALSE(UbxToJson(f.cls, f.id, payload).contains("error")) << name;
    if (name == "RXM-RAW") {
      auto d = DecodeRxmRaw(payload);
      ASSERT_TRUE(d.ok());
      EXPECT_GT(d->sats.size(), 0u);
    }
    if (name == "NAV-SOL") sols.push_back(*DecodeNavSol(payload));
  }
  EXPECT_EQ(counts["RXM-RAW"], 4);
  EXPECT_EQ(counts["RXM-SFRB"], 3);
  EXPECT_EQ(counts["TIM-TP"], 4);
  // gpsd has no RAW for this receiver; its TPV reports carry NAV-SOL's ECEF solution
  // ("%.2f" m and m/s), one TPV per NAV-SOL, in order.
  const auto tpv = ReadChk(kAek4t + ".chk", "TPV");
  ASSERT_EQ(tpv.size(), sols.size());
  for (size_t i = 0; i < tpv.size(); ++i) {
    const auto& t = tpv[i];
    EXPECT_DOUBLE_EQ(t["ecefx"].get<double>(), sols[i].ecef_x_m) << i;
    EXPECT_DOUBLE_EQ(t["ecefy"].get<double>(), sols[i].ecef_y_m) << i;
    EXPECT_DOUBLE_EQ(t["ecefz"].get<double>(), sols[i].ecef_z_m) << i;
    EXPECT_DOUBLE_EQ(t["ecefvx"].get<double>(), sols[i].ecef_vx_mps) << i;
    EXPECT_DOUBLE_EQ(t["ecefvy"].get<double>(), sols[i].ecef_vy_mps) << i;
    EXPECT_DOUBLE_EQ(t["ecefvz"].get<double>(), sols[i].ecef_vz_mps) << i;
    EXPECT_DOUBLE_EQ(t["ecefpAcc"].get<double>(), sols[i].p_acc_m) << i;
    EXPECT_DOUBLE_EQ(t["ecefvAcc"].get<double>(), sols[i].s_acc_mps) << i;
  }
}

// ---------------------------------------------------------------------------------------------
// Streaming on the real files

void ExpectSameRecording(const Recording& a, const Recording& b, const std::string& what) {
  ASSERT_EQ(a.frames.size(), b.frames.size()) << what;
  EXPECT_TRUE(a.frames == b.frames) << what;
  EXPECT_TRUE(a.stats == b.stats) << what;
  ASSERT_EQ(a.tail.has_value(), b.tail.has_value()) << what;
  if (a.tail) {
    EXPECT_TRUE(*a.tail == *b.tail) << what;
  }
}

TEST(UbxRealData, AnyChunkingGivesTheSameFramesAndCounters) {
  int files = 0;
  for (const std::string& path : {kRtklibUbx, kNeoM8t, kAek4t}) {
    auto data = ReadFileBytes(path);
    if (!data) {
      std::printf("skipping missing %s\n", path.c_str());
      continue;
    }
    ++files;
    const Recording whole = RunFramer(*data, 0);
    EXPECT_GT(whole.frames.size(), 0u);
    ExpectSameRecording(RunFramer(*data, 1), whole, path + " 1-byte chunks");
    for (uint32_t seed : {1u, 2u, 3u, 17u, 12345u}) {
      ExpectSameRecording(RunFramer(*data, 0, seed, 1500), whole,
                          path + " random chunks seed " + std::to_string(seed));
    }
    ExpectSameRecording(RunFramer(*data, 0, 777, 3), whole, path + " random 1..3-byte chunks");
  }
  if (files == 0) GTEST_SKIP() << "no real UBX file found under " << kDataDir;
}

}  // namespace
}  // namespace dgkit::ubx

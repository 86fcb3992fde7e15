// Test-only builders for the GNSS tests: an LNAV subframe encoder written from IS-GPS-200
// (field layout and parity, independent of ground/gnss/src/lnav.cpp), UBX RXM message payloads and
// frames, and file helpers.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dgkit/common/bytes.hpp"
#include "dgkit/common/ubx.hpp"
#include "test_paths.hpp"

namespace gnss_test {

// A truth path of rows (t_gps_s, x, y, z) sorted by time (dgsim's truth/antenna.csv), linearly
// interpolated at t; the end rows beyond the path.
inline Eigen::Vector3d InterpolatePath(const std::vector<std::array<double, 4>>& path, double t) {
  auto it = std::lower_bound(path.begin(), path.end(), t - 1e-6,
                             [](const std::array<double, 4>& a, double x) { return a[0] < x; });
  if (it == path.end()) --it;
  if (it == path.begin() || std::abs((*it)[0] - t) < 1e-6) return {(*it)[1], (*it)[2], (*it)[3]};
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double w = (t - a[0]) / (b[0] - a[0]);
  return {a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2]), a[3] + w * (b[3] - a[3])};
}

using Words = std::array<uint32_t, 10>;  // 24-bit data words d1..d24 (bit 23 = d1)

// Sets a field of `len` bits at ICD bit `b` (1-based) of word `w` (1-based).
inline void Put(Words* d, int w, int b, int len, int64_t value) {
  const uint32_t mask = len == 32 ? 0xFFFFFFFFu : ((1u << len) - 1);
  (*d)[static_cast<size_t>(w - 1)] |= (static_cast<uint32_t>(value) & mask) << (24 - (b - 1) - len);
}
// A 32-bit field split 8 MSBs at (w, b) and 24 LSBs in word w + 1.
inline void Put32(Words* d, int w, int b, int64_t value) {
  const uint32_t v = static_cast<uint32_t>(value);
  Put(d, w, b, 8, v >> 24);
  Put(d, w + 1, 1, 24, v & 0xFFFFFF);
}

// Parity of IS-GPS-200 Table 20-XIV, spelled out bit by bit (d[1..24], D29*, D30*).
inline uint32_t IcdParity(uint32_t data24, int d29s, int d30s) {
  auto d = [data24](int i) { return static_cast<int>((data24 >> (24 - i)) & 1); };
  auto x = [&](std::initializer_list<int> bits, int star) {
    int v = star;
    for (int b : bits) v ^= d(b);
    return static_cast<uint32_t>(v);
  };
  const uint32_t p25 = x({1, 2, 3, 5, 6, 10, 11, 12, 13, 14, 17, 18, 20, 23}, d29s);
  const uint32_t p26 = x({2, 3, 4, 6, 7, 11, 12, 13, 14, 15, 18, 19, 21, 24}, d30s);
  const uint32_t p27 = x({1, 3, 4, 5, 7, 8, 12, 13, 14, 15, 16, 19, 20, 22}, d29s);
  const uint32_t p28 = x({2, 4, 5, 6, 8, 9, 13, 14, 15, 16, 17, 20, 21, 23}, d30s);
  const uint32_t p29 = x({1, 3, 5, 6, 7, 9, 10, 14, 15, 16, 17, 18, 21, 22, 24}, d30s);
  const uint32_t p30 = x({3, 5, 6, 8, 9, 10, 11, 13, 15, 19, 22, 23, 24}, d29s);
  return (p25 << 5) | (p26 << 4) | (p27 << 3) | (p28 << 2) | (p29 << 1) | p30;
}

// TLM and HOW; the t bits of words 2 and 10 chosen so that their D29 = D30 = 0 (ICD 20.3.5.2).
inline void PutHeader(Words* d, int tow_count, int subframe_id) {
  Put(d, 1, 1, 8, 0x8B);
  Put(d, 1, 9, 14, 0x1234);
  Put(d, 2, 1, 17, tow_count);
  Put(d, 2, 20, 3, subframe_id);
}

// The ten RXM-SFRBX words of a subframe as a u-blox 8/9 receiver delivers them (docs/ubx.md,
// "RXM-SFRBX, GPS L1 C/A"), built from the ICD's transmitted words: the 32 bits D29* D30*
// D1..D30 of the broadcast, all complemented when D30* = 1 (so the data bits come out upright).
// Solves the t bits of words 2 and 10 for D29 = D30 = 0.
inline std::array<uint32_t, 10> ToWords30(Words d) {
  std::array<uint32_t, 10> out{};
  int d29 = 0, d30 = 0;
  for (size_t i = 0; i < 10; ++i) {
    if (i == 1 || i == 9) {
      d[i] &= ~3u;
      for (uint32_t t = 0; t < 4; ++t) {
        const uint32_t p = IcdParity(d[i] | t, d29, d30);
        if ((p & 3) == 0) {
          d[i] |= t;
          break;
        }
      }
    }
    const uint32_t p = IcdParity(d[i], d29, d30);
    const uint32_t on_air = ((d30 ? ~d[i] & 0xFFFFFFu : d[i]) << 6) | p;
    const uint32_t q =
        (static_cast<uint32_t>(d29) << 31) | (static_cast<uint32_t>(d30) << 30) | on_air;
    out[i] = d30 ? ~q : q;
    d29 = static_cast<int>((p >> 1) & 1);
    d30 = static_cast<int>(p & 1);
  }
  return out;
}

// Raw (integer) broadcast values of one data set; scales as IS-GPS-200 Table 20-III.
struct RawEphemeris {
  int wn10 = 1481 % 1024, codes_l2 = 1, ura = 0, health = 0, iodc = 58, l2p = 0;
  int tgd = -23, toc16 = 108000 / 16, af2 = 0, af1 = 34, af0 = -374105;
  int iode = 58, crs = 1405, dn = 10103, cuc = 4640, cus = 17866, toe16 = 108000 / 16;
  int64_t m0 = -1288247812, e = 39955555, sqrt_a = 2702215574LL;
  int fit = 0, aodo = 0;
  int cic = 70, cis = 70, crc = 6897, omega_dot = -21254, idot = -42;
  int64_t omega0 = 1259893442, i0 = 656000000, omega = -1119005530;
};

inline std::array<Words, 3> EncodeEphemeris(const RawEphemeris& r, int tow_count_sf1) {
  std::array<Words, 3> sf{};
  PutHeader(&sf[0], tow_count_sf1, 1);
  Put(&sf[0], 3, 1, 10, r.wn10);
  Put(&sf[0], 3, 11, 2, r.codes_l2);
  Put(&sf[0], 3, 13, 4, r.ura);
  Put(&sf[0], 3, 17, 6, r.health);
  Put(&sf[0], 3, 23, 2, r.iodc >> 8);
  Put(&sf[0], 4, 1, 1, r.l2p);
  Put(&sf[0], 7, 17, 8, r.tgd);
  Put(&sf[0], 8, 1, 8, r.iodc & 0xFF);
  Put(&sf[0], 8, 9, 16, r.toc16);
  Put(&sf[0], 9, 1, 8, r.af2);
  Put(&sf[0], 9, 9, 16, r.af1);
  Put(&sf[0], 10, 1, 22, r.af0);
  PutHeader(&sf[1], tow_count_sf1 + 1, 2);
  Put(&sf[1], 3, 1, 8, r.iode);
  Put(&sf[1], 3, 9, 16, r.crs);
  Put(&sf[1], 4, 1, 16, r.dn);
  Put32(&sf[1], 4, 17, r.m0);
  Put(&sf[1], 6, 1, 16, r.cuc);
  Put32(&sf[1], 6, 17, r.e);
  Put(&sf[1], 8, 1, 16, r.cus);
  Put32(&sf[1], 8, 17, r.sqrt_a);
  Put(&sf[1], 10, 1, 16, r.toe16);
  Put(&sf[1], 10, 17, 1, r.fit);
  Put(&sf[1], 10, 18, 5, r.aodo);
  PutHeader(&sf[2], tow_count_sf1 + 2, 3);
  Put(&sf[2], 3, 1, 16, r.cic);
  Put32(&sf[2], 3, 17, r.omega0);
  Put(&sf[2], 5, 1, 16, r.cis);
  Put32(&sf[2], 5, 17, r.i0);
  Put(&sf[2], 7, 1, 16, r.crc);
  Put32(&sf[2], 7, 17, r.omega);
  Put(&sf[2], 9, 1, 24, r.omega_dot);
  Put(&sf[2], 10, 1, 8, r.iode);
  Put(&sf[2], 10, 9, 14, r.idot);
  return sf;
}

// ---- UBX payloads ----

struct RawSat {
  double cp = 0, pr = 0;
  float dop = 0;
  uint8_t sv = 0;
  int8_t qi = 7, cno = 45;
  uint8_t lli = 0;
};
inline std::vector<uint8_t> RxmRawPayload(int32_t itow_ms, int16_t week,
                                          const std::vector<RawSat>& sats) {
  std::vector<uint8_t> p(8 + 24 * sats.size(), 0);
  dgkit::bytes::StoreLE<int32_t>(p.data(), itow_ms);
  dgkit::bytes::StoreLE<int16_t>(p.data() + 4, week);
  p[6] = static_cast<uint8_t>(sats.size());
  for (size_t i = 0; i < sats.size(); ++i) {
    uint8_t* q = p.data() + 8 + 24 * i;
    dgkit::bytes::StoreLE<double>(q, sats[i].cp);
    dgkit::bytes::StoreLE<double>(q + 8, sats[i].pr);
    dgkit::bytes::StoreLE<float>(q + 16, sats[i].dop);
    q[20] = sats[i].sv;
    q[21] = static_cast<uint8_t>(sats[i].qi);
    q[22] = static_cast<uint8_t>(sats[i].cno);
    q[23] = sats[i].lli;
  }
  return p;
}

struct RawxMeas {
  double pr = 2.2e7, cp = 1.1e8;
  float dop = -1000;
  uint8_t gnss = 0, sv = 1, sig = 0, freq = 0;
  uint16_t lock_ms = 10000;
  uint8_t cno = 40, trk = 0x07;  // pr valid, cp valid, half cycle resolved
};
inline std::vector<uint8_t> RxmRawxPayload(double tow_s, uint16_t week,
                                           const std::vector<RawxMeas>& m, uint8_t rec_stat = 1,
                                           uint8_t version = 0) {
  std::vector<uint8_t> p(16 + 32 * m.size(), 0);
  dgkit::bytes::StoreLE<double>(p.data(), tow_s);
  dgkit::bytes::StoreLE<uint16_t>(p.data() + 8, week);
  p[10] = 18;
  p[11] = static_cast<uint8_t>(m.size());
  p[12] = rec_stat;
  p[13] = version;
  for (size_t i = 0; i < m.size(); ++i) {
    uint8_t* q = p.data() + 16 + 32 * i;
    dgkit::bytes::StoreLE<double>(q, m[i].pr);
    dgkit::bytes::StoreLE<double>(q + 8, m[i].cp);
    dgkit::bytes::StoreLE<float>(q + 16, m[i].dop);
    q[20] = m[i].gnss;
    q[21] = m[i].sv;
    q[22] = m[i].sig;
    q[23] = m[i].freq;
    dgkit::bytes::StoreLE<uint16_t>(q + 24, m[i].lock_ms);
    q[26] = m[i].cno;
    q[30] = m[i].trk;
  }
  return p;
}

// RXM-SFRB (u-blox 6): channel, svid, ten words (24 data bits, top byte a sign extension).
inline std::vector<uint8_t> RxmSfrbPayload(uint8_t svid, const Words& d) {
  std::vector<uint8_t> p(42, 0);
  p[0] = 1;
  p[1] = svid;
  for (size_t i = 0; i < 10; ++i) {
    uint32_t w = d[i] & 0xFFFFFF;
    if (w & 0x800000) w |= 0xFF000000u;
    dgkit::bytes::StoreLE<uint32_t>(p.data() + 2 + 4 * i, w);
  }
  return p;
}

// RXM-SFRBX (u-blox 8, version 2 layout of the header): GPS L1 C/A, ten 30-bit words.
inline std::vector<uint8_t> RxmSfrbxPayload(uint8_t svid, const std::array<uint32_t, 10>& w30) {
  std::vector<uint8_t> p(8 + 40, 0);
  p[0] = 0;  // gnssId GPS
  p[1] = svid;
  p[4] = 10;  // numWords
  p[6] = 2;   // version
  for (size_t i = 0; i < 10; ++i) dgkit::bytes::StoreLE<uint32_t>(p.data() + 8 + 4 * i, w30[i]);
  return p;
}

inline std::vector<uint8_t> Frame(uint8_t cls, uint8_t id, const std::vector<uint8_t>& payload) {
  auto f = dgkit::ubx::EncodeFrame(cls, id, payload);
  return f.ok() ? *f : std::vector<uint8_t>{};
}

inline void Append(std::vector<uint8_t>* out, const std::vector<uint8_t>& bytes) {
  out->insert(out->end(), bytes.begin(), bytes.end());
}

inline bool WriteBytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  return static_cast<bool>(f);
}
inline bool WriteText(const std::string& path, const std::string& s) {
  std::ofstream f(path, std::ios::binary);
  f << s;
  return static_cast<bool>(f);
}
inline std::optional<std::string> ReadText(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return std::nullopt;
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// A fresh directory under the build tree for one test's files, named after the test too: CTest
// runs each test in its own process, in parallel, and two tests must not clobber one directory.
inline std::string TestDir(const std::string& name) {
  std::string d = DGKIT_BINARY_DIR + "/gnss_test_files/" + name;
  if (const auto* t = ::testing::UnitTest::GetInstance()->current_test_info())
    d += std::string("-") + t->test_suite_name() + "." + t->name();
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline bool HaveTool(const char* name) {
  const std::string cmd = std::string("command -v ") + name + " > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

// GPS navigation records as text, keyed by their first 23 characters ("G18 2008 05 26 06 00 00").
inline std::map<std::string, std::vector<std::string>> NavRecords(const std::string& text,
                                                                  int* other) {
  std::map<std::string, std::vector<std::string>> out;
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    while (!l.empty() && (l.back() == ' ' || l.back() == '\r')) l.pop_back();
    lines.push_back(l);
  }
  size_t i = 0;
  while (i < lines.size() && lines[i].find("END OF HEADER") == std::string::npos) ++i;
  for (++i; i < lines.size();) {
    const std::string& l = lines[i];
    if (l.empty()) {
      ++i;
      continue;
    }
    const size_t n = (l[0] == 'R' || l[0] == 'S') ? 4 : 8;
    if (l[0] == 'G') {
      out[l.substr(0, 23)] = std::vector<std::string>(
          lines.begin() + static_cast<long>(i),
          lines.begin() + static_cast<long>(std::min(i + n, lines.size())));
    } else if (other) {
      ++*other;
    }
    i += n;
  }
  return out;
}

}  // namespace gnss_test

// LNAV subframe encoder with parity (see lnav.hpp).
#include "dgsim/gnss/lnav.hpp"

#include "dgsim/gnss/models.hpp"

#include <cmath>
#include <vector>

namespace dgsim::gnss {
namespace {

// Integer count of a value in units of its LSB (2^scale_exp), to the nearest.
int64_t Count(double v, int scale_exp) {
  return static_cast<int64_t>(std::llround(std::ldexp(v, -scale_exp)));
}
double Quant(double v, int scale_exp) {
  return std::ldexp(static_cast<double>(Count(v, scale_exp)), scale_exp);
}
// Radians stored as semicircles.
double QuantSc(double v_rad, int scale_exp) {
  return Quant(v_rad / kGpsPi, scale_exp) * kGpsPi;
}
int64_t CountSc(double v_rad, int scale_exp) {
  return Count(v_rad / kGpsPi, scale_exp);
}

int UraIndex(double ura_m) {
  static const double kTable[] = {2.4,  3.4,   4.85,  6.85,  9.65,   13.65,  24.0,  48.0,
                                  96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};
  for (int i = 0; i < 15; ++i)
    if (ura_m <= kTable[i]) return i;
  return 15;
}

// Packs fields MSB first into the 240 data bits of a subframe (10 words x 24 bits). Split fields
// of IS-GPS-200 (MSBs at the end of one word, LSBs in the next) are contiguous in this stream.
class Packer {
 public:
  void Put(int64_t value, int bits) {
    // A field wider than 64 bits (a reserved block) is zeros above its low 64 bits; shifting a
    // 64-bit word by 64 or more would be undefined.
    for (; bits > 64; --bits) bits_.push_back(0);
    uint64_t u = static_cast<uint64_t>(value) & ((bits == 64) ? ~0ULL : ((1ULL << bits) - 1));
    for (int i = bits - 1; i >= 0; --i) bits_.push_back(static_cast<uint8_t>((u >> i) & 1));
  }
  void Alternating(int bits) {
    for (int i = 0; i < bits; ++i) bits_.push_back(static_cast<uint8_t>((i + 1) & 1));
  }
  size_t size() const { return bits_.size(); }
  std::array<uint32_t, 10> Words() const {
    std::array<uint32_t, 10> w{};
    for (size_t i = 0; i < 240 && i < bits_.size(); ++i)
      w[i / 24] |= static_cast<uint32_t>(bits_[i]) << (23 - i % 24);
    return w;
  }

 private:
  std::vector<uint8_t> bits_;
};

void PutTlmHow(Packer& p, GpsTime start, int id) {
  p.Put(0x8B, 8);  // preamble 10001011
  p.Put(0, 14);    // TLM message
  p.Put(0, 1);     // integrity status flag
  p.Put(0, 1);     // reserved
  // HOW: truncated TOW count of the start of the next subframe (6 s units), mod one week.
  int64_t tow_next_s = (ToWeekTow(start).tow_ns / kNsPerSecond + 6) % kSecondsPerWeek;
  p.Put(tow_next_s / 6, 17);
  p.Put(0, 1);  // alert
  p.Put(0, 1);  // anti-spoof
  p.Put(id, 3);
  p.Put(0, 2);  // solved for parity later
}

const LnavEphemeris* NearestEph(const NavData& nav, int prn, GpsTime t) {
  const LnavEphemeris* best = nullptr;
  for (const auto& e : nav.ephemerides) {
    if (e.prn != prn) continue;
    if (!best || std::llabs(t - e.toe) < std::llabs(t - best->toe)) best = &e;
  }
  if (best && std::llabs(t - best->toe) > 7LL * 86400 * kNsPerSecond) return nullptr;
  return best;
}

// Almanac page for SV `prn` from its ephemeris, reference time toa (IS-GPS-200 20.3.3.5.1.2).
void PutAlmanac(Packer& p, const NavData& nav, int prn, GpsTime toa) {
  const LnavEphemeris* e = NearestEph(nav, prn, toa);
  p.Put(1, 2);  // data ID
  if (!e) {
    p.Put(0, 6);  // dummy SV
    p.Alternating(16 + 24 * 7 - 2);
    p.Put(0, 2);
    return;
  }
  p.Put(prn, 6);
  const double dt = static_cast<double>(toa - e->toe) * 1e-9;
  const double a = e->sqrt_a_sqrt_m * e->sqrt_a_sqrt_m;
  const double n = std::sqrt(kMuEarth / (a * a * a)) + e->delta_n_rps;
  const double toa_s = ToWeekTow(toa).tow_seconds();
  const double omega0 = std::remainder(
      e->omega0_rad + e->omega_dot_rps * dt + kOmegaEarthRadPerS * (toa_s - e->toe_s - dt),
      2 * kGpsPi);
  const double m0 = std::remainder(e->m0_rad + n * dt, 2 * kGpsPi);
  p.Put(Count(e->e, -21), 16);
  p.Put(Count(toa_s, 12), 8);
  p.Put(CountSc(e->i0_rad + e->idot_rps * dt, -19) - Count(0.30, -19), 16);
  p.Put(CountSc(e->omega_dot_rps, -38), 16);
  p.Put(e->health, 8);
  p.Put(Count(e->sqrt_a_sqrt_m, -11), 24);
  p.Put(CountSc(omega0, -23), 24);
  p.Put(CountSc(e->omega_rad, -23), 24);
  p.Put(CountSc(m0, -23), 24);
  int64_t af0 = Count(e->af0_s + e->af1_s_per_s * static_cast<double>(toa - e->toc) * 1e-9, -20);
  p.Put(af0 >> 3, 8);
  p.Put(Count(e->af1_s_per_s, -38), 11);
  p.Put(af0 & 7, 3);
  p.Put(0, 2);
}

// Almanac reference time: the 4096 s grid point nearest to t, within the week.
GpsTime AlmanacToa(GpsTime t) {
  GpsWeekTime wt = ToWeekTow(t);
  int64_t toa_s = (wt.tow_ns / kNsPerSecond / 4096) * 4096;
  return FromWeekTow(wt.week, toa_s * kNsPerSecond);
}

}  // namespace

LnavEphemeris QuantizeLnav(const LnavEphemeris& in) {
  LnavEphemeris e = in;
  e.crs_m = Quant(e.crs_m, -5);
  e.crc_m = Quant(e.crc_m, -5);
  e.delta_n_rps = QuantSc(e.delta_n_rps, -43);
  e.m0_rad = QuantSc(e.m0_rad, -31);
  e.cuc_rad = Quant(e.cuc_rad, -29);
  e.cus_rad = Quant(e.cus_rad, -29);
  e.cic_rad = Quant(e.cic_rad, -29);
  e.cis_rad = Quant(e.cis_rad, -29);
  e.e = Quant(e.e, -33);
  e.sqrt_a_sqrt_m = Quant(e.sqrt_a_sqrt_m, -19);
  e.omega0_rad = QuantSc(e.omega0_rad, -31);
  e.i0_rad = QuantSc(e.i0_rad, -31);
  e.omega_rad = QuantSc(e.omega_rad, -31);
  e.omega_dot_rps = QuantSc(e.omega_dot_rps, -43);
  e.idot_rps = QuantSc(e.idot_rps, -43);
  e.tgd_s = Quant(e.tgd_s, -31);
  e.af0_s = Quant(e.af0_s, -31);
  e.af1_s_per_s = Quant(e.af1_s_per_s, -43);
  e.af2_s_per_s2 = Quant(e.af2_s_per_s2, -55);
  // toe and toc are multiples of 16 s by construction of the shift; enforce it.
  GpsWeekTime toe = ToWeekTow(e.toe);
  int64_t toe_s = (toe.tow_ns / kNsPerSecond / 16) * 16;
  e.toe = FromWeekTow(toe.week, toe_s * kNsPerSecond);
  e.week = toe.week;
  e.toe_s = static_cast<double>(toe_s);
  GpsWeekTime toc = ToWeekTow(e.toc);
  e.toc = FromWeekTow(toc.week, (toc.tow_ns / kNsPerSecond / 16) * 16 * kNsPerSecond);
  return e;
}

NavHeader QuantizeLnavHeader(const NavHeader& in) {
  NavHeader h = in;
  static const int kAlphaExp[4] = {-30, -27, -24, -24}, kBetaExp[4] = {11, 14, 16, 16};
  for (int i = 0; i < 4; ++i) {
    h.iono_alpha[i] = Quant(h.iono_alpha[i], kAlphaExp[i]);
    h.iono_beta[i] = Quant(h.iono_beta[i], kBetaExp[i]);
  }
  h.utc_a0_s = Quant(h.utc_a0_s, -30);
  h.utc_a1_s_per_s = Quant(h.utc_a1_s_per_s, -50);
  h.utc_tot_s = static_cast<int>(Count(h.utc_tot_s, 12) * 4096);
  return h;
}

uint32_t LnavParity(uint32_t data24, int d29s, int d30s) {
  auto d = [&](int i) { return static_cast<int>((data24 >> (24 - i)) & 1); };
  auto x = [&](std::initializer_list<int> idx) {
    int v = 0;
    for (int i : idx) v ^= d(i);
    return v;
  };
  int p25 = d29s ^ x({1, 2, 3, 5, 6, 10, 11, 12, 13, 14, 17, 18, 20, 23});
  int p26 = d30s ^ x({2, 3, 4, 6, 7, 11, 12, 13, 14, 15, 18, 19, 21, 24});
  int p27 = d29s ^ x({1, 3, 4, 5, 7, 8, 12, 13, 14, 15, 16, 19, 20, 22});
  int p28 = d30s ^ x({2, 4, 5, 6, 8, 9, 13, 14, 15, 16, 17, 20, 21, 23});
  int p29 = d30s ^ x({1, 3, 5, 6, 7, 9, 10, 14, 15, 16, 17, 18, 21, 22, 24});
  int p30 = d29s ^ x({3, 5, 6, 8, 9, 10, 11, 13, 15, 19, 22, 23, 24});
  return static_cast<uint32_t>((p25 << 5) | (p26 << 4) | (p27 << 3) | (p28 << 2) | (p29 << 1) |
                               p30);
}

uint32_t LnavOnAirWord(uint32_t data24, int d29s, int d30s) {
  uint32_t d = data24 & 0xFFFFFF;
  uint32_t sent = d30s ? (~d & 0xFFFFFF) : d;
  return (sent << 6) | LnavParity(d, d29s, d30s);
}

LnavSubframe BuildLnavSubframe(const LnavSource& src, GpsTime start, int d29s, int d30s) {
  LnavSubframe sf;
  sf.start = start;
  sf.d29_star = d29s;
  sf.d30_star = d30s;
  GpsWeekTime wt = ToWeekTow(start);
  int64_t tow_s = wt.tow_ns / kNsPerSecond;
  sf.id = static_cast<int>((tow_s / 6) % 5) + 1;
  const LnavEphemeris& e = *src.eph;
  const NavHeader& h = src.nav->header;
  Packer p;
  PutTlmHow(p, start, sf.id);
  if (sf.id == 1) {
    p.Put(wt.week % 1024, 10);
    p.Put(e.codes_on_l2, 2);
    p.Put(UraIndex(e.ura_m), 4);
    p.Put(e.health, 6);
    p.Put(e.iodc >> 8, 2);
    p.Put(e.l2p_data_flag, 1);
    p.Put(0, 23);
    p.Put(0, 24);
    p.Put(0, 24);
    p.Put(0, 16);
    p.Put(Count(e.tgd_s, -31), 8);
    p.Put(e.iodc & 0xFF, 8);
    p.Put(ToWeekTow(e.toc).tow_ns / kNsPerSecond / 16, 16);
    p.Put(Count(e.af2_s_per_s2, -55), 8);
    p.Put(Count(e.af1_s_per_s, -43), 16);
    p.Put(Count(e.af0_s, -31), 22);
    p.Put(0, 2);
  } else if (sf.id == 2) {
    p.Put(e.iode, 8);
    p.Put(Count(e.crs_m, -5), 16);
    p.Put(CountSc(e.delta_n_rps, -43), 16);
    p.Put(CountSc(e.m0_rad, -31), 32);
    p.Put(Count(e.cuc_rad, -29), 16);
    p.Put(Count(e.e, -33), 32);
    p.Put(Count(e.cus_rad, -29), 16);
    p.Put(Count(e.sqrt_a_sqrt_m, -19), 32);
    p.Put(static_cast<int64_t>(e.toe_s) / 16, 16);
    p.Put(e.fit_interval_h > 4 ? 1 : 0, 1);
    p.Put(0, 5);  // AODO
    p.Put(0, 2);
  } else if (sf.id == 3) {
    p.Put(Count(e.cic_rad, -29), 16);
    p.Put(CountSc(e.omega0_rad, -31), 32);
    p.Put(Count(e.cis_rad, -29), 16);
    p.Put(CountSc(e.i0_rad, -31), 32);
    p.Put(Count(e.crc_m, -5), 16);
    p.Put(CountSc(e.omega_rad, -31), 32);
    p.Put(CountSc(e.omega_dot_rps, -43), 24);
    p.Put(e.iode, 8);
    p.Put(CountSc(e.idot_rps, -43), 14);
    p.Put(0, 2);
  } else {
    // Frame start = start of subframe 1 of this frame.
    int64_t frame_tow = tow_s - (sf.id - 1) * 6;
    sf.page = static_cast<int>((frame_tow / 30) % 25) + 1;
    GpsTime toa = AlmanacToa(start);
    if (sf.id == 5 && sf.page <= 24) {
      PutAlmanac(p, *src.nav, sf.page, toa);
    } else if (sf.id == 5) {  // page 25: toa, WNa, health of SVs 1-24
      p.Put(1, 2);
      p.Put(51, 6);
      p.Put(ToWeekTow(toa).tow_ns / kNsPerSecond / 4096, 8);
      p.Put(ToWeekTow(toa).week % 256, 8);
      for (int prn = 1; prn <= 24; ++prn) p.Put(NearestEph(*src.nav, prn, toa) ? 0 : 0x3F, 6);
      p.Put(0, 22);
      p.Put(0, 2);
    } else {
      static const int kSvId4[25] = {57, 25, 26, 27, 28, 57, 29, 30, 31, 32, 57, 62, 52,
                                     53, 54, 57, 55, 56, 58, 59, 57, 60, 61, 62, 63};
      int svid = kSvId4[sf.page - 1];
      if (svid >= 25 && svid <= 32) {
        PutAlmanac(p, *src.nav, svid, toa);
      } else if (svid == 56) {  // ionosphere and UTC
        p.Put(1, 2);
        p.Put(56, 6);
        p.Put(Count(h.iono_alpha[0], -30), 8);
        p.Put(Count(h.iono_alpha[1], -27), 8);
        p.Put(Count(h.iono_alpha[2], -24), 8);
        p.Put(Count(h.iono_alpha[3], -24), 8);
        p.Put(Count(h.iono_beta[0], 11), 8);
        p.Put(Count(h.iono_beta[1], 14), 8);
        p.Put(Count(h.iono_beta[2], 16), 8);
        p.Put(Count(h.iono_beta[3], 16), 8);
        p.Put(Count(h.utc_a1_s_per_s, -50), 24);
        p.Put(Count(h.utc_a0_s, -30), 32);
        p.Put(h.utc_tot_s / 4096, 8);
        p.Put(h.utc_wnt % 256, 8);
        p.Put(src.gps_minus_utc_s, 8);  // delta t_LS
        p.Put(wt.week % 256, 8);        // WN_LSF: no leap second scheduled
        p.Put(7, 8);                    // DN
        p.Put(src.gps_minus_utc_s, 8);  // delta t_LSF
        p.Put(0, 14);
        p.Put(0, 2);
      } else if (svid == 63) {  // A-S flags / SV configurations, health of SVs 25-32
        p.Put(1, 2);
        p.Put(63, 6);
        for (int prn = 1; prn <= 32; ++prn) p.Put(1, 4);  // Block II/IIA/IIR, A-S off
        p.Put(0, 2);
        for (int prn = 25; prn <= 32; ++prn) p.Put(NearestEph(*src.nav, prn, start) ? 0 : 0x3F, 6);
        p.Put(0, 4);
        p.Put(0, 2);
      } else {  // reserved, NMCT, special messages: ID only
        p.Put(1, 2);
        p.Put(svid, 6);
        p.Put(0, 16 + 24 * 6);
        p.Put(0, 22);
        p.Put(0, 2);
      }
    }
  }
  sf.data24 = p.Words();
  // Parity with chaining; solve the last two data bits of words 2 and 10 for D29 = D30 = 0.
  int prev29 = d29s, prev30 = d30s;
  for (int w = 0; w < 10; ++w) {
    uint32_t d = sf.data24[w];
    if (w == 1 || w == 9) {
      for (uint32_t t = 0; t < 4; ++t) {
        uint32_t cand = (d & ~3u) | t;
        if ((LnavParity(cand, prev29, prev30) & 3u) == 0) {
          d = cand;
          break;
        }
      }
      sf.data24[w] = d;
    }
    sf.onair30[w] = LnavOnAirWord(d, prev29, prev30);
    prev29 = static_cast<int>((sf.onair30[w] >> 1) & 1);
    prev30 = static_cast<int>(sf.onair30[w] & 1);
  }
  return sf;
}

}  // namespace dgsim::gnss

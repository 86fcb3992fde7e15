// Satellite identifiers (docs/gnss.md, "Satellites"): a system and the satellite number as RINEX
// 3 writes it ("G05", "S29" = SBAS PRN 129, "J01" = QZSS PRN 193), with conversions from the
// u-blox numbering and a dense index for per-satellite arrays.
#pragma once

#include <compare>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace dgkit::gnss {

enum class System : uint8_t { kGps, kSbas, kGlonass, kGalileo, kBeidou, kQzss, kIrnss };
inline constexpr int kNumSystems = 7;

// RINEX 3 system letter: G S R E C J I.
char SystemLetter(System sys);
std::optional<System> SystemFromLetter(char letter);

struct SatId {
  System sys = System::kGps;
  uint8_t prn = 0;  // the RINEX satellite number: GPS PRN, SBAS PRN - 100, QZSS PRN - 192, ...

  auto operator<=>(const SatId&) const = default;
  bool valid() const { return prn >= 1 && prn < kPrnSlots; }
  // "G05".
  std::string ToString() const;
  // Dense index in [0, kMaxSatIndex): one slot per (system, number).
  int Index() const { return static_cast<int>(sys) * kPrnSlots + prn; }

  static constexpr int kPrnSlots = 64;
};
inline constexpr int kMaxSatIndex = kNumSystems * SatId::kPrnSlots;

// "G05", "G 5", "S29"; RINEX 2 also writes " 5" (a blank system letter means GPS). nullopt for
// anything else or a number out of 1..63.
std::optional<SatId> ParseSatId(std::string_view text);

// u-blox 6 RXM-RAW / RXM-SFRB numbering: 1..32 GPS, 120..158 SBAS, 193..202 QZSS.
std::optional<SatId> SatFromUbxSvid(int svid);
// u-blox 8+ gnssId (0 GPS, 1 SBAS, 2 Galileo, 3 BeiDou, 5 QZSS, 6 GLONASS, 7 NavIC) and svId.
std::optional<SatId> SatFromUbxGnssId(int gnss_id, int sv_id);

}  // namespace dgkit::gnss

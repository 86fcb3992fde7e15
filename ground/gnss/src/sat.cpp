// Satellite identifiers (docs/gnss.md, "Satellites").
#include "dgkit/gnss/sat.hpp"

#include <cstdio>

namespace dgkit::gnss {

namespace {
constexpr char kLetters[kNumSystems] = {'G', 'S', 'R', 'E', 'C', 'J', 'I'};
}  // namespace

char SystemLetter(System sys) {
  return kLetters[static_cast<int>(sys)];
}

std::optional<System> SystemFromLetter(char letter) {
  for (int i = 0; i < kNumSystems; ++i) {
    if (kLetters[i] == letter) return static_cast<System>(i);
  }
  return std::nullopt;
}

std::string SatId::ToString() const {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%c%02u", SystemLetter(sys), static_cast<unsigned>(prn));
  return buf;
}

std::optional<SatId> ParseSatId(std::string_view text) {
  if (text.size() != 3) return std::nullopt;
  System sys = System::kGps;
  if (text[0] != ' ') {
    auto s = SystemFromLetter(text[0]);
    if (!s) return std::nullopt;
    sys = *s;
  }
  int n = 0;
  bool digit = false;
  for (size_t i = 1; i < 3; ++i) {
    const char c = text[i];
    if (c == ' ' && !digit) continue;  // "G 5"
    if (c < '0' || c > '9') return std::nullopt;
    n = n * 10 + (c - '0');
    digit = true;
  }
  if (!digit || n < 1 || n >= SatId::kPrnSlots) return std::nullopt;
  return SatId{sys, static_cast<uint8_t>(n)};
}

std::optional<SatId> SatFromUbxSvid(int svid) {
  if (svid >= 1 && svid <= 32) return SatId{System::kGps, static_cast<uint8_t>(svid)};
  if (svid >= 120 && svid <= 158) return SatId{System::kSbas, static_cast<uint8_t>(svid - 100)};
  if (svid >= 193 && svid <= 202) return SatId{System::kQzss, static_cast<uint8_t>(svid - 192)};
  return std::nullopt;
}

std::optional<SatId> SatFromUbxGnssId(int gnss_id, int sv_id) {
  auto make = [](System s, int n) -> std::optional<SatId> {
    if (n < 1 || n >= SatId::kPrnSlots) return std::nullopt;
    return SatId{s, static_cast<uint8_t>(n)};
  };
  switch (gnss_id) {
    case 0:
      return make(System::kGps, sv_id);
    case 1:  // SBAS: svId is the PRN (120..158)
      return make(System::kSbas, sv_id - 100);
    case 2:
      return make(System::kGalileo, sv_id);
    case 3:
      return make(System::kBeidou, sv_id);
    case 5:  // QZSS: svId 1..10 (PRN 193..202)
      return make(System::kQzss, sv_id);
    case 6:  // GLONASS: slot 1..24; 255 = unknown slot
      return make(System::kGlonass, sv_id);
    case 7:
      return make(System::kIrnss, sv_id);
    default:
      return std::nullopt;
  }
}

}  // namespace dgkit::gnss

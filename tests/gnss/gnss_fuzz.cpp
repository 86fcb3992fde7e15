// libFuzzer target for the GNSS parsers (docs/gnss.md): the first byte picks the input kind —
// RINEX observation text, RINEX navigation text, or a u-blox byte stream. Besides "no crash, no
// UB": whatever the u-blox decoder or a RINEX reader accepts, our writers must write and our
// readers must read back (the same number of epochs and ephemerides), and single point
// positioning must run on it.
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>

#include "dgkit/common/ubx.hpp"
#include "dgkit/gnss/rinex.hpp"
#include "dgkit/gnss/spp.hpp"
#include "dgkit/gnss/ubx_input.hpp"

namespace {

using namespace dgkit::gnss;

void RoundTrip(const ObsData& obs, const NavStore& nav) {
  RinexWriteOptions w;
  w.date_utc = dgkit::CalendarTime{2026, 1, 1, 0, 0, 0, 0};
  auto o = ParseRinexObs(FormatRinexObs(obs, w), "roundtrip.obs");
  if (!o.ok() || o->epochs.size() != obs.epochs.size()) std::abort();
  auto n = ParseRinexNav(FormatRinexNav(nav, w), "roundtrip.nav");
  if (!n.ok() || n->size() != nav.size()) std::abort();
  SppOptions opt;
  auto sols = SolveSinglePointAll(obs, nav, opt);
  for (const PvtSolution& s : sols) {
    if (!s.r_e_m.allFinite()) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t kind = data[0] % 3;
  const std::span<const uint8_t> rest(data + 1, size - 1);
  const std::string_view text(reinterpret_cast<const char*>(rest.data()), rest.size());
  if (kind == 0) {
    auto obs = ParseRinexObs(text, "fuzz.obs");
    if (obs.ok()) RoundTrip(*obs, NavStore{});
  } else if (kind == 1) {
    auto nav = ParseRinexNav(text, "fuzz.nav");
    if (nav.ok()) RoundTrip(ObsData{}, *nav);
  } else {
    UbxGnssDecoder dec;
    dgkit::ubx::Framer f;
    auto on = [&](const dgkit::ubx::Frame& fr) { dec.AddFrame(fr.cls, fr.id, fr.payload); };
    f.Push(rest, on);
    f.Finish(on);
    GnssStreamData d = dec.Finish();
    RoundTrip(d.obs, d.nav);
  }
  return 0;
}

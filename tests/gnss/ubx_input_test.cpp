// u-blox raw data into epochs and ephemerides (ground/gnss/ubx_input.hpp): time tags, measurement
// validity, loss-of-lock and half-cycle flags, subframes, and damaged input that is skipped,
// counted and reported (plain captures and dgkit logs).
#include "dgkit/gnss/ubx_input.hpp"

#include <gtest/gtest.h>

#include "dgkit/common/log_writer.hpp"
#include "gnss/gnss_test_util.hpp"

namespace dgkit::gnss {
namespace {

using gnss_test::Append;
using gnss_test::Frame;
using gnss_test::RawSat;
using gnss_test::RawxMeas;

constexpr uint8_t kRxm = 0x02;

TEST(GnssUbxInput, RxmRawEpochsTimeTagsValidityAndArcStarts) {
  UbxGnssDecoder dec;
  // Epoch 1: G05 full, S29 (svid 129), G07 with code only (mesQI 4), G09 not locked (mesQI 3).
  dec.AddFrame(kRxm, 0x10,
               gnss_test::RxmRawPayload(107964999, 1481,
                                        {{1.0e8, 2.0e7, -955.5f, 5, 7, 49, 0},
                                         {1.9e8, 3.6e7, 555.8f, 129, 7, 44, 0},
                                         {1.1e8, 2.1e7, 100.f, 7, 4, 30, 0},
                                         {1.2e8, 2.2e7, 200.f, 9, 3, 20, 0}}));
  // Epoch 2: G05 with the receiver's slip and half-cycle flags; G07 now with phase.
  dec.AddFrame(kRxm, 0x10,
               gnss_test::RxmRawPayload(107965999, 1481,
                                        {{1.0e8 + 955, 2.0e7 + 181, -956.f, 5, 7, 49, 3},
                                         {1.1e8 + 10, 2.1e7 + 2, 101.f, 7, 6, 31, 0}}));
  // A repeat of epoch 2 and an older epoch: dropped and counted.
  dec.AddFrame(kRxm, 0x10,
               gnss_test::RxmRawPayload(107965999, 1481, {{1e8, 2e7, 0.f, 5, 7, 49, 0}}));
  dec.AddFrame(kRxm, 0x10,
               gnss_test::RxmRawPayload(107964000, 1481, {{1e8, 2e7, 0.f, 5, 7, 49, 0}}));
  // Epoch 3: G05 continues (no flag), G07 continues.
  dec.AddFrame(kRxm, 0x10,
               gnss_test::RxmRawPayload(107966999, 1481,
                                        {{1.0e8 + 1911, 2.0e7 + 362, -957.f, 5, 7, 49, 0},
                                         {1.1e8 + 20, 2.1e7 + 4, 102.f, 7, 7, 31, 0}}));
  // A payload of the wrong length is a decode error, not a crash.
  dec.AddFrame(kRxm, 0x10, std::vector<uint8_t>(13, 0));
  GnssStreamData d = dec.Finish();
  EXPECT_EQ(d.stats.rxm_raw, 6u);
  EXPECT_EQ(d.stats.epochs, 3u);
  EXPECT_EQ(d.stats.epochs_duplicate, 1u);
  EXPECT_EQ(d.stats.epochs_out_of_order, 1u);
  EXPECT_EQ(d.stats.decode_errors, 1u);
  ASSERT_EQ(d.obs.epochs.size(), 3u);
  const ObsEpoch& e1 = d.obs.epochs[0];
  EXPECT_EQ(e1.t, FromWeekTow(1481, int64_t{107964999} * 1'000'000));  // x.999 s kept as is
  ASSERT_EQ(e1.sats.size(), 4u);
  // G09 (mesQI 3): only its C/N0 is a measurement.
  EXPECT_EQ(e1.sats[3].signals[0].have, kHaveCn0);
  EXPECT_EQ(e1.sats[1].sat, (SatId{System::kSbas, 29}));
  const SignalObs& g05 = e1.sats[0].signals[0];
  EXPECT_EQ(g05.band, '1');
  EXPECT_EQ(g05.attr, 'C');
  EXPECT_EQ(g05.pr_m, 2.0e7);
  EXPECT_EQ(g05.cp_cycles, 1.0e8);
  EXPECT_EQ(g05.doppler_hz, -955.5);
  EXPECT_EQ(g05.cn0_dbhz, 49);
  EXPECT_EQ(g05.lli, kLliSlip);  // first epoch of the arc
  const SignalObs& g07 = e1.sats[2].signals[0];
  EXPECT_TRUE(g07.has_pr());
  EXPECT_FALSE(g07.has_cp());  // mesQI 4: no carrier lock
  const ObsEpoch& e2 = d.obs.epochs[1];
  EXPECT_EQ(e2.sats[0].signals[0].lli, kLliSlip | kLliHalfCycle);  // the receiver's flags
  EXPECT_EQ(e2.sats[1].signals[0].lli, kLliSlip);                  // G07's phase arc starts here
  const ObsEpoch& e3 = d.obs.epochs[2];
  EXPECT_EQ(e3.sats[0].signals[0].lli, 0);
  EXPECT_EQ(e3.sats[1].signals[0].lli, 0);
  EXPECT_DOUBLE_EQ(d.obs.header.interval_s, 1.0);
}

TEST(GnssUbxInput, RxmRawxLossOfLockAndHalfCycleFlags) {
  UbxGnssDecoder dec;
  auto m = [](uint8_t sv, uint16_t lock, uint8_t trk) {
    RawxMeas x;
    x.sv = sv;
    x.lock_ms = lock;
    x.trk = trk;
    return x;
  };
  // Satellites: 1 steady; 2 lock restarts; 3 half cycle unresolved then subtracted; 4 phase lost.
  const double t0 = 345600.2;
  dec.AddFrame(
      kRxm, 0x15,
      gnss_test::RxmRawxPayload(
          t0, 2200, {m(1, 5000, 0x07), m(2, 5000, 0x07), m(3, 5000, 0x03), m(4, 5000, 0x07)}));
  dec.AddFrame(
      kRxm, 0x15,
      gnss_test::RxmRawxPayload(
          t0 + 0.1, 2200, {m(1, 5100, 0x07), m(2, 50, 0x07), m(3, 5100, 0x0F), m(4, 5100, 0x01)}));
  dec.AddFrame(
      kRxm, 0x15,
      gnss_test::RxmRawxPayload(
          t0 + 0.2, 2200, {m(1, 5200, 0x07), m(2, 150, 0x07), m(3, 5200, 0x0F), m(4, 5200, 0x07)}));
  // A receiver clock reset (recStat bit 1) flags every phase.
  dec.AddFrame(kRxm, 0x15, gnss_test::RxmRawxPayload(t0 + 0.3, 2200, {m(1, 5300, 0x07)}, 0x03));
  // GLONASS slot 3 on frequency channel -2 (freqId 5), BeiDou.
  RawxMeas glo = m(3, 1000, 0x07);
  glo.gnss = 6;
  glo.freq = 5;
  RawxMeas bds = m(11, 1000, 0x07);
  bds.gnss = 3;
  dec.AddFrame(kRxm, 0x15, gnss_test::RxmRawxPayload(t0 + 0.4, 2200, {glo, bds}));
  GnssStreamData d = dec.Finish();
  ASSERT_EQ(d.obs.epochs.size(), 5u);
  auto lli = [&](size_t e, size_t s) { return d.obs.epochs[e].sats[s].signals[0].lli; };
  auto sig = [&](size_t e, size_t s) { return d.obs.epochs[e].sats[s].signals[0]; };
  EXPECT_EQ(d.obs.epochs[0].t, FromWeekTowSeconds(2200, t0));
  // Epoch 0: all start an arc; satellite 3's half cycle is unresolved.
  EXPECT_EQ(lli(0, 0), kLliSlip);
  EXPECT_EQ(lli(0, 2), kLliSlip | kLliHalfCycle);
  // Epoch 1: steady; lock time restarted; half cycle now subtracted (phase jumps by 1/2 cycle);
  // satellite 4 without a valid phase.
  EXPECT_EQ(lli(1, 0), 0);
  EXPECT_EQ(lli(1, 1), kLliSlip);
  EXPECT_EQ(lli(1, 2), kLliSlip);
  EXPECT_FALSE(sig(1, 3).has_cp());
  EXPECT_TRUE(sig(1, 3).has_pr());
  // Epoch 2: steady again; satellite 4's phase returns: a new arc.
  EXPECT_EQ(lli(2, 0), 0);
  EXPECT_EQ(lli(2, 1), 0);
  EXPECT_EQ(lli(2, 2), 0);
  EXPECT_EQ(lli(2, 3), kLliSlip);
  EXPECT_EQ(lli(3, 0), kLliSlip);  // clock reset
  EXPECT_EQ(d.obs.epochs[4].sats[0].sat, (SatId{System::kGlonass, 3}));
  EXPECT_EQ(d.obs.header.glonass_fcn.at(3), -2);
  EXPECT_EQ(d.obs.epochs[4].sats[1].sat, (SatId{System::kBeidou, 11}));
  EXPECT_EQ(sig(4, 1).band, '2');  // B1I is RINEX band 2
  EXPECT_EQ(sig(4, 1).attr, 'I');
}

std::vector<uint8_t> EphemerisFrames(bool sfrbx, int tow_count, bool corrupt_word = false) {
  gnss_test::RawEphemeris r;
  std::vector<uint8_t> out;
  const auto sf = gnss_test::EncodeEphemeris(r, tow_count);
  for (int k = 0; k < 3; ++k) {
    if (sfrbx) {
      auto w = gnss_test::ToWords30(sf[static_cast<size_t>(k)]);
      if (corrupt_word && k == 1) w[4] ^= 1u << 17;
      Append(&out, Frame(kRxm, 0x13, gnss_test::RxmSfrbxPayload(5, w)));
    } else {
      Append(&out, Frame(kRxm, 0x11, gnss_test::RxmSfrbPayload(5, sf[static_cast<size_t>(k)])));
    }
  }
  return out;
}

TEST(GnssUbxInput, CaptureWithDamageIsDecodedCountedAndReported) {
  std::vector<uint8_t> bytes;
  Append(&bytes, {'#', ' ', 'g', 'p', 's', 'd', '\n'});  // leading comment line
  Append(&bytes, Frame(kRxm, 0x10,
                       gnss_test::RxmRawPayload(107969999, 1481, {{1e8, 2e7, 1.f, 5, 7, 45, 0}})));
  Append(&bytes, EphemerisFrames(/*sfrbx=*/true, 17995, /*corrupt_word=*/true));  // bad parity
  Append(&bytes, {'$', 'G', 'P', 'G', 'G', 'A', ',', '\r', '\n'});                // NMEA noise
  std::vector<uint8_t> bad = Frame(kRxm, 0x10, gnss_test::RxmRawPayload(107970999, 1481, {}));
  bad[7] ^= 0xFF;  // checksum failure
  Append(&bytes, bad);
  Append(&bytes, EphemerisFrames(true, 18000));  // a good frame of subframes 30 s later
  Append(&bytes, Frame(kRxm, 0x10,
                       gnss_test::RxmRawPayload(107971999, 1481, {{1e8, 2e7, 1.f, 5, 7, 45, 0}})));
  std::vector<uint8_t> tail = Frame(kRxm, 0x10, gnss_test::RxmRawPayload(107972999, 1481, {}));
  tail.resize(10);  // truncated at the end
  Append(&bytes, tail);
  const std::string dir = gnss_test::TestDir("ubx_damage");
  ASSERT_TRUE(gnss_test::WriteBytes(dir + "/cap.ubx", bytes));
  auto d = ReadUbxFile(dir + "/cap.ubx");
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->stats.checksum_errors, 1u);
  EXPECT_EQ(d->stats.truncated_tail_bytes, 10u);
  EXPECT_EQ(d->stats.epochs, 2u);
  EXPECT_EQ(d->stats.lnav.subframes_bad_parity, 1u);
  EXPECT_EQ(d->stats.lnav.words_bad_parity, 1u);
  EXPECT_EQ(d->stats.lnav.ephemerides, 1u);
  EXPECT_EQ(d->nav.size(), 1u);
  std::string all;
  for (const std::string& p : d->problems) all += p + "\n";
  EXPECT_NE(all.find(dir + "/cap.ubx: 1 UBX frames with a bad checksum skipped"), std::string::npos)
      << all;
  EXPECT_NE(all.find("1 GPS subframes rejected for parity (1 bad words)"), std::string::npos)
      << all;
  EXPECT_NE(all.find(": truncated UBX frame at the end (10 of 16 bytes)"), std::string::npos)
      << all;
  // A missing file is the only error.
  auto missing = ReadUbxFile(dir + "/none.ubx");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.message(), dir + "/none.ubx: No such file or directory");
}

TEST(GnssUbxInput, SfrbSubframesOfUblox6GiveTheEphemerisAndSbasIsCounted) {
  UbxGnssDecoder dec;
  dec.AddFrame(kRxm, 0x10,
               gnss_test::RxmRawPayload(107969999, 1481, {{1e8, 2e7, 1.f, 5, 7, 45, 0}}));
  std::vector<uint8_t> stream = EphemerisFrames(false, 17995);
  ubx::Framer f;
  f.Push(stream, [&](const ubx::Frame& fr) { dec.AddFrame(fr.cls, fr.id, fr.payload); });
  gnss_test::Words sbas{};
  dec.AddFrame(kRxm, 0x11, gnss_test::RxmSfrbPayload(129, sbas));
  GnssStreamData d = dec.Finish();
  EXPECT_EQ(d.stats.rxm_sfrb, 4u);
  EXPECT_EQ(d.stats.sbas_subframes, 1u);
  ASSERT_EQ(d.nav.size(), 1u);
  const GpsEphemeris& e = d.nav.ForSat({System::kGps, 5}).at(0);
  EXPECT_EQ(e.week, 1481);
  EXPECT_EQ(e.iode, 58);
}

TEST(GnssUbxInput, LogGnssRawRecordsWithDamageAndOtherSources) {
  const std::string dir = gnss_test::TestDir("ubx_log");
  log::WriterOptions o;
  o.directory = dir;
  o.start_mono = MonoTime{1'000'000'000};
  o.sync = false;
  auto w = log::LogWriter::Open(o);
  ASSERT_TRUE(w.ok()) << w.message();
  int64_t t = 1'000'000'000;
  auto put = [&](uint16_t source, const std::vector<uint8_t>& payload) {
    t += 1'000'000;
    ASSERT_TRUE(w->Append(log::RecordType::kGnssRaw, 0, source, MonoTime{t}, payload).ok());
  };
  for (int k = 0; k < 3; ++k) {
    put(2, Frame(kRxm, 0x10,
                 gnss_test::RxmRawPayload(107969999 + 1000 * k, 1481,
                                          {{1e8, 2e7, 1.f, 5, 7, 45, 0}})));
  }
  put(2, {0xB5, 0x62, 0x02, 0x10, 0x00});  // not a whole frame
  auto bad = Frame(kRxm, 0x10, gnss_test::RxmRawPayload(107972999, 1481, {}));
  bad.back() ^= 1;  // checksum
  put(2, bad);
  put(7, Frame(kRxm, 0x10, gnss_test::RxmRawPayload(107973999, 1481, {})));  // another receiver
  ASSERT_TRUE(w->Close().ok());
  auto d = ReadGnssLog({dir});
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->log_source, 2);
  EXPECT_EQ(d->stats.epochs, 3u);
  EXPECT_EQ(d->stats.log_records_not_ubx, 2u);
  EXPECT_EQ(d->stats.log_other_source, 1u);
  ASSERT_EQ(d->problems.size(), 2u);
  EXPECT_NE(d->problems[0].find(": gnss_raw record is not one whole UBX frame (skipped)"),
            std::string::npos)
      << d->problems[0];
  // The other source on request.
  UbxDecodeOptions opt;
  opt.log_source = 7;
  auto d7 = ReadGnssLog({dir}, opt);
  ASSERT_TRUE(d7.ok());
  EXPECT_EQ(d7->stats.epochs, 1u);
  // ReadObservationInput recognizes the directory as a log.
  std::string kind;
  auto any = ReadObservationInput(dir, {}, &kind);
  ASSERT_TRUE(any.ok());
  EXPECT_EQ(kind, "log");
}

}  // namespace
}  // namespace dgkit::gnss

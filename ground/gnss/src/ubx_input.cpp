// u-blox raw data into observation epochs and navigation data (docs/gnss.md, "From u-blox raw
// data").
#include "dgkit/gnss/ubx_input.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>

#include "dgkit/common/log_format.hpp"
#include "dgkit/common/log_reader.hpp"
#include "dgkit/common/ubx.hpp"
#include "dgkit/common/ubx_messages.hpp"
#include "dgkit/gnss/rinex.hpp"

namespace dgkit::gnss {

namespace {

// RINEX 3 band and attribute of a u-blox signal (gnssId, sigId). u-blox 8 (message version 0)
// reports sigId 0 for every signal: the L1 band signal of each system.
std::pair<char, char> UbxSignalCode(int gnss_id, int sig_id) {
  switch (gnss_id) {
    case 0:  // GPS
      if (sig_id == 3) return {'2', 'L'};
      if (sig_id == 4) return {'2', 'S'};
      if (sig_id == 6) return {'5', 'I'};
      if (sig_id == 7) return {'5', 'Q'};
      return {'1', 'C'};
    case 1:  // SBAS
      return {'1', 'C'};
    case 2:  // Galileo: E1 C (pilot), E1 B (data), E5a, E5b
      if (sig_id == 1) return {'1', 'B'};
      if (sig_id == 3) return {'5', 'I'};
      if (sig_id == 4) return {'5', 'Q'};
      if (sig_id == 5) return {'7', 'I'};
      if (sig_id == 6) return {'7', 'Q'};
      return {'1', 'C'};
    case 3:  // BeiDou: B1I D1/D2 (RINEX band 2), B2I D1/D2 (band 7), B2a
      if (sig_id == 2 || sig_id == 3) return {'7', 'I'};
      if (sig_id == 7) return {'5', 'P'};
      return {'2', 'I'};
    case 5:  // QZSS
      if (sig_id == 4) return {'2', 'S'};
      if (sig_id == 5) return {'2', 'L'};
      return {'1', 'C'};
    case 6:  // GLONASS L1OF, L2OF
      if (sig_id == 2) return {'2', 'C'};
      return {'1', 'C'};
    default:
      return {'1', 'C'};
  }
}

int TrackKey(SatId sat, char band, char attr) {
  return sat.Index() * 4096 + (band - '0') * 256 + static_cast<uint8_t>(attr);
}

}  // namespace

UbxGnssDecoder::UbxGnssDecoder(const UbxDecodeOptions& options)
    : week_reference_(options.week_reference) {}

GpsTime UbxGnssDecoder::SubframeTime() {
  if (last_epoch_t_.ns > 0) return last_epoch_t_;
  ++data_.stats.subframes_dated_by_clock;
  if (week_reference_.ns <= 0) {
    // The computer's clock, UTC, to GPS time (whole seconds are plenty for a week).
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    CalendarTime c = UnixNsToCalendar(
        std::chrono::duration_cast<std::chrono::seconds>(now).count() * kNsPerSecond);
    week_reference_ = UtcToGps(c).value_or(GpsTime{});
  }
  return week_reference_;
}

void UbxGnssDecoder::AddFrame(uint8_t cls, uint8_t id, std::span<const uint8_t> payload) {
  if (cls != 0x02) return;
  switch (id) {
    case 0x10:
      AddRaw(payload);
      break;
    case 0x15:
      AddRawx(payload);
      break;
    case 0x11:
      AddSfrb(payload);
      break;
    case 0x13:
      AddSfrbx(payload);
      break;
    default:
      break;
  }
}

bool UbxGnssDecoder::AcceptTime(GpsTime t) {
  // Checked before the measurements touch the tracking state, so that a dropped epoch leaves
  // no trace in the next one's flags.
  if (!data_.obs.epochs.empty()) {
    const GpsTime last = data_.obs.epochs.back().t;
    if (t == last) {
      ++data_.stats.epochs_duplicate;
      return false;
    }
    if (t < last) {
      ++data_.stats.epochs_out_of_order;
      return false;
    }
  }
  return true;
}

void UbxGnssDecoder::AddEpoch(ObsEpoch&& epoch) {
  last_epoch_t_ = epoch.t;
  ++data_.stats.epochs;
  data_.obs.epochs.push_back(std::move(epoch));
}

void UbxGnssDecoder::AddRaw(std::span<const uint8_t> payload) {
  ++data_.stats.rxm_raw;
  auto raw = ubx::DecodeRxmRaw(payload);
  if (!raw.ok()) {
    ++data_.stats.decode_errors;
    return;
  }
  ObsEpoch ep;
  ep.t = FromWeekTow(raw->week, int64_t{raw->itow_ms} * 1'000'000);
  if (!AcceptTime(ep.t)) return;
  ep.sats.reserve(raw->sats.size());
  for (const ubx::RxmRawSat& m : raw->sats) {
    auto sat = SatFromUbxSvid(m.sv);
    if (!sat) {
      ++data_.stats.unknown_satellites;
      continue;
    }
    SatObs so;
    so.sat = *sat;
    SignalObs& s = *so.FindOrAdd('1', 'C');
    // u-blox 6 mesQI: >= 4 code and Doppler usable, >= 5 carrier phase usable. A value of 0
    // means "not measured".
    if (m.mes_qi >= 4 && m.pr_m != 0) {
      s.pr_m = m.pr_m;
      s.have |= kHavePr;
    }
    if (m.mes_qi >= 4 && m.doppler_hz != 0) {
      s.doppler_hz = m.doppler_hz;
      s.have |= kHaveDoppler;
    }
    if (m.cno_dbhz > 0) {
      s.cn0_dbhz = m.cno_dbhz;
      s.have |= kHaveCn0;
    }
    TrackState& tr = tracks_[TrackKey(*sat, '1', 'C')];
    if (m.mes_qi >= 5 && m.cp_cycles != 0) {
      s.cp_cycles = m.cp_cycles;
      s.have |= kHaveCp;
      // The receiver's RINEX-style lli; the start of an arc is a possible slip too.
      s.lli = m.lli & (kLliSlip | kLliHalfCycle);
      if (!tr.had_phase || tr.last_t != last_epoch_t_ || data_.obs.epochs.empty())
        s.lli |= kLliSlip;
    }
    tr.had_phase = s.has_cp();
    tr.last_t = ep.t;
    if (s.have == 0) continue;
    ep.sats.push_back(so);
  }
  AddEpoch(std::move(ep));
}

void UbxGnssDecoder::AddRawx(std::span<const uint8_t> payload) {
  ++data_.stats.rxm_rawx;
  auto raw = ubx::DecodeRxmRawx(payload);
  if (!raw.ok()) {
    ++data_.stats.decode_errors;
    return;
  }
  ObsEpoch ep;
  ep.t = FromWeekTowSeconds(raw->week, raw->rcv_tow_s);
  if (!AcceptTime(ep.t)) return;
  const bool clock_reset = raw->rec_stat & 0x02;
  const double dt_ms =
      data_.obs.epochs.empty() ? 0 : static_cast<double>(ep.t - last_epoch_t_) * 1e-6;
  for (const ubx::RxmRawxMeas& m : raw->meas) {
    auto sat = SatFromUbxGnssId(m.gnss_id, m.sv_id);
    if (!sat) {
      ++data_.stats.unknown_satellites;
      continue;
    }
    const auto [band, attr] = UbxSignalCode(m.gnss_id, raw->version >= 1 ? m.sig_id : 0);
    SatObs* so = nullptr;
    for (SatObs& x : ep.sats) {
      if (x.sat == *sat) so = &x;
    }
    if (!so) {
      ep.sats.push_back(SatObs{});
      so = &ep.sats.back();
      so->sat = *sat;
    }
    SignalObs* s = so->FindOrAdd(band, attr);
    if (!s) {
      ++data_.stats.signals_dropped;
      continue;
    }
    if (sat->sys == System::kGlonass && m.freq_id <= 13) {
      data_.obs.header.glonass_fcn[sat->prn] = static_cast<int>(m.freq_id) - 7;
    }
    if (m.pr_valid()) {
      s->pr_m = m.pr_m;
      s->have |= kHavePr;
    }
    if (m.pr_valid() || m.cp_valid()) {
      s->doppler_hz = m.doppler_hz;
      s->have |= kHaveDoppler;
    }
    if (m.cno_dbhz > 0) {
      s->cn0_dbhz = m.cno_dbhz;
      s->have |= kHaveCn0;
    }
    TrackState& tr = tracks_[TrackKey(*sat, band, attr)];
    const bool sub_half = m.trk_stat & 0x08;
    if (m.cp_valid()) {
      s->cp_cycles = m.cp_cycles;
      s->have |= kHaveCp;
      if (!(m.trk_stat & 0x04)) s->lli |= kLliHalfCycle;  // half-cycle ambiguity not resolved
      // Slip: start of an arc, lock time restarted (smaller than before, or shorter than the time
      // since the previous epoch), the half-cycle correction changed, or a receiver clock reset.
      const bool arc_start = !tr.had_phase || tr.last_t != last_epoch_t_;
      const bool lock_restarted =
          m.locktime_ms < tr.locktime_ms || (dt_ms > 0 && m.locktime_ms < dt_ms);
      if (arc_start || lock_restarted || sub_half != tr.sub_half_cycle || clock_reset) {
        s->lli |= kLliSlip;
      }
    }
    tr.had_phase = m.cp_valid();
    tr.locktime_ms = m.locktime_ms;
    tr.sub_half_cycle = sub_half;
    tr.last_t = ep.t;
  }
  std::erase_if(ep.sats, [](const SatObs& s) { return s.num_signals == 0; });
  AddEpoch(std::move(ep));
}

void UbxGnssDecoder::AddSfrb(std::span<const uint8_t> payload) {
  ++data_.stats.rxm_sfrb;
  auto sf = ubx::DecodeRxmSfrb(payload);
  if (!sf.ok()) {
    ++data_.stats.decode_errors;
    return;
  }
  if (sf->is_sbas()) {
    ++data_.stats.sbas_subframes;
    return;
  }
  auto sat = SatFromUbxSvid(sf->svid);
  if (!sat || sat->sys != System::kGps) {
    ++data_.stats.other_subframes;
    return;
  }
  std::array<uint32_t, 10> words = sf->words;
  LnavOutcome out = lnav_.AddData24(*sat, words, SubframeTime());
  if (out.ephemeris) data_.nav.Add(*out.ephemeris);
  if (out.iono_utc) {
    data_.nav.iono = lnav_.iono();
    data_.nav.utc = lnav_.utc();
    data_.nav.leap_seconds = lnav_.utc().dt_ls_s;
  }
}

void UbxGnssDecoder::AddSfrbx(std::span<const uint8_t> payload) {
  ++data_.stats.rxm_sfrbx;
  auto sf = ubx::DecodeRxmSfrbx(payload);
  if (!sf.ok()) {
    ++data_.stats.decode_errors;
    return;
  }
  // GPS LNAV: gnssId 0, L1 C/A (sigId 0; reserved and 0 before u-blox 9), ten words.
  auto sat = SatFromUbxGnssId(sf->gnss_id, sf->sv_id);
  if (sf->gnss_id != 0 || sf->sig_id != 0 || sf->words.size() != 10 || !sat) {
    ++data_.stats.other_subframes;
    return;
  }
  std::array<uint32_t, 10> words{};
  std::copy(sf->words.begin(), sf->words.end(), words.begin());
  LnavOutcome out = lnav_.AddWords30(*sat, words, SubframeTime());
  if (out.ephemeris) data_.nav.Add(*out.ephemeris);
  if (out.iono_utc) {
    data_.nav.iono = lnav_.iono();
    data_.nav.utc = lnav_.utc();
    data_.nav.leap_seconds = lnav_.utc().dt_ls_s;
  }
}

GnssStreamData UbxGnssDecoder::Finish() {
  data_.stats.lnav = lnav_.stats();
  ObsHeader& h = data_.obs.header;
  if (h.receiver_type.empty()) h.receiver_type = "u-blox";
  // Nominal interval: the most frequent spacing of the epochs (to 1 ms).
  std::map<int64_t, int> spacing;
  for (size_t i = 1; i < data_.obs.epochs.size(); ++i) {
    ++spacing[(data_.obs.epochs[i].t - data_.obs.epochs[i - 1].t + 500'000) / 1'000'000];
  }
  int best = 0;
  for (const auto& [ms, n] : spacing) {
    if (n > best) {
      best = n;
      h.interval_s = static_cast<double>(ms) * 1e-3;
    }
  }
  return std::move(data_);
}

namespace {

void AddLnavProblems(const std::string& name, const UbxDecodeStats& s,
                     std::vector<std::string>* problems) {
  const LnavStats& l = s.lnav;
  if (l.subframes_bad_parity > 0) {
    problems->push_back(name + ": " + std::to_string(l.subframes_bad_parity) +
                        " GPS subframes rejected for parity (" +
                        std::to_string(l.words_bad_parity) + " bad words)");
  }
  if (s.subframes_dated_by_clock > 0 && s.epochs == 0) {
    problems->push_back(name + ": no measurement epoch: the GPS week of " +
                        std::to_string(s.subframes_dated_by_clock) +
                        " subframes resolved from the computer's clock (right within 512 weeks)");
  }
  if (l.subframes_bad_preamble > 0) {
    problems->push_back(name + ": " + std::to_string(l.subframes_bad_preamble) +
                        " GPS subframes rejected: no preamble");
  }
  if (l.subframes_bad_id > 0) {
    problems->push_back(name + ": " + std::to_string(l.subframes_bad_id) +
                        " GPS subframes rejected: subframe id not 1..5");
  }
  if (l.iode_mismatches > 0) {
    problems->push_back(name + ": " + std::to_string(l.iode_mismatches) +
                        " frames rejected: IODE/IODC of subframes 1-3 disagree");
  }
  if (s.decode_errors > 0) {
    problems->push_back(name + ": " + std::to_string(s.decode_errors) +
                        " RXM messages with a malformed payload skipped");
  }
  if (s.epochs_out_of_order > 0) {
    problems->push_back(name + ": " + std::to_string(s.epochs_out_of_order) +
                        " epochs earlier than the previous one skipped");
  }
}

}  // namespace

Result<GnssStreamData> ReadUbxFile(const std::string& path, const UbxDecodeOptions& options) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Status::Error(path + ": " + std::strerror(errno));
  std::vector<uint8_t> buf(1 << 16);
  // Leading '#' comment lines are skipped by the one rule `dgkit ubx` uses (common/ubx.hpp),
  // however long the comment block is.
  ubx::LeadingCommentSkipper comments;
  bool skipping = options.skip_leading_comments;
  std::optional<ubx::Framer> framer;
  UbxGnssDecoder dec(options);
  auto on_frame = [&](const ubx::Frame& fr) { dec.AddFrame(fr.cls, fr.id, fr.payload); };
  uint64_t total = 0;
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) {
    std::span<const uint8_t> data(buf.data(), n);
    if (total == 0 && data[0] != '#') skipping = false;
    total += n;
    if (skipping) {
      data = data.subspan(comments.Consume(data));
      if (!comments.done()) continue;
      skipping = false;
    }
    if (!framer) framer.emplace(total - data.size());
    framer->Push(data, on_frame);
  }
  if (!framer) framer.emplace(total);  // empty, or nothing but comments
  const bool read_error = std::ferror(f);
  std::fclose(f);
  if (read_error) return Status::Error(path + ": read error");
  framer->Finish(on_frame);
  GnssStreamData data = dec.Finish();
  UbxDecodeStats& s = data.stats;
  const ubx::FramerStats& fs = framer->stats();
  s.bytes = total;
  s.frames = fs.frames;
  s.checksum_errors = fs.checksum_errors;
  s.garbage_bytes = fs.garbage_bytes;
  if (fs.checksum_errors > 0) {
    data.problems.push_back(path + ": " + std::to_string(fs.checksum_errors) +
                            " UBX frames with a bad checksum skipped");
  }
  if (const auto& tail = framer->truncated_tail()) {
    s.truncated_tail_bytes = tail->bytes_present;
    data.problems.push_back(
        path + ": byte " + std::to_string(tail->offset) + ": truncated UBX frame at the end (" +
        std::to_string(tail->bytes_present) + " of " +
        (tail->frame_bytes ? std::to_string(tail->frame_bytes) : "?") + " bytes)");
  }
  AddLnavProblems(path, s, &data.problems);
  data.obs.header.comments.push_back("format: u-blox UBX");
  return data;
}

Result<GnssStreamData> ReadGnssLog(const std::vector<std::string>& paths,
                                   const UbxDecodeOptions& options) {
  // A segment whose header was damaged is read anyway (one bad byte must not cost a flight); it
  // is reported below with the damage.
  auto reader = log::LogReader::Open(paths, log::ReaderOptions{.salvage_damaged_header = true});
  if (!reader.ok()) return reader.status();
  UbxGnssDecoder dec(options);
  int source = options.log_source;
  uint64_t not_ubx = 0, other_source = 0, frames = 0, bytes = 0;
  std::vector<std::string> problems;
  log::Record r;
  while (reader->Next(&r)) {
    if (r.type != log::RecordType::kGnssRaw) continue;
    if (source < 0) source = r.source;
    if (r.source != source) {
      ++other_source;
      continue;
    }
    bytes += r.payload.size();
    const auto& p = r.payload;
    const std::optional<ubx::FrameView> frame = ubx::AsWholeFrame(p);
    if (!frame) {
      if (not_ubx < 20) {
        problems.push_back(reader->segments()[0].path + ": segment " +
                           std::to_string(r.segment_index) + ": byte " + std::to_string(r.offset) +
                           ": gnss_raw record is not one whole UBX frame (skipped)");
      }
      ++not_ubx;
      continue;
    }
    ++frames;
    dec.AddFrame(frame->cls, frame->id, frame->payload);
  }
  GnssStreamData data = dec.Finish();
  data.log_source = source;
  UbxDecodeStats& s = data.stats;
  s.bytes = bytes;
  s.frames = frames;
  s.log_records_not_ubx = not_ubx;
  s.log_other_source = other_source;
  s.log_damaged_ranges = reader->damage().size();
  for (const log::SegmentInfo& seg : reader->segments()) {
    if (seg.header_valid) continue;
    problems.push_back("warning: " + seg.path + ": segment " + std::to_string(seg.segment_index) +
                       ": damaged header, salvaged: its intact records are read, its metadata "
                       "(run UUID, start time, configuration) is lost");
  }
  for (const log::Damage& d : reader->damage()) {
    problems.push_back(d.path + ": damaged bytes [" + std::to_string(d.begin) + ", " +
                       std::to_string(d.end) + "): " + d.reason);
  }
  for (const std::string& e : reader->read_errors()) problems.push_back(e);
  for (uint32_t i : reader->missing_segments()) {
    problems.push_back("segment " + std::to_string(i) + " of the run is missing");
  }
  AddLnavProblems(paths.empty() ? std::string("log") : paths[0], s, &problems);
  data.problems = std::move(problems);
  data.obs.header.comments.push_back("format: dgkit log, gnss_raw source " +
                                     std::to_string(source) + " (u-blox UBX)");
  return data;
}

Result<GnssStreamData> ReadObservationInput(const std::string& path,
                                            const UbxDecodeOptions& options, std::string* kind) {
  std::error_code ec;
  const bool is_dir = std::filesystem::is_directory(path, ec);
  if (is_dir || path.ends_with(".dglog")) {
    if (kind) *kind = "log";
    return ReadGnssLog({path}, options);
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Status::Error(path + ": " + std::strerror(errno));
  char head[81] = {};
  const size_t n = std::fread(head, 1, 80, f);
  std::fclose(f);
  if (std::string_view(head, n).find("CRINEX VERS") != std::string_view::npos) {
    return Status::Error(path +
                         ": Hatanaka-compressed RINEX is not read: expand it first "
                         "(crx2rnx)");
  }
  if (std::string_view(head, n).find("RINEX VERSION / TYPE") != std::string_view::npos) {
    if (kind) *kind = "rinex";
    auto obs = ReadRinexObs(path);
    if (!obs.ok()) return obs.status();
    GnssStreamData d;
    d.obs = std::move(*obs);
    return d;
  }
  if (kind) *kind = "ubx";
  return ReadUbxFile(path, options);
}

std::string FormatUbxDecodeStats(const UbxDecodeStats& s) {
  std::string o;
  auto line = [&o](const std::string& k, uint64_t v) {
    o += "  " + k + ": " + std::to_string(v) + "\n";
  };
  line("bytes", s.bytes);
  line("UBX frames", s.frames);
  if (s.checksum_errors) line("checksum errors (skipped)", s.checksum_errors);
  if (s.garbage_bytes) line("bytes outside UBX frames", s.garbage_bytes);
  if (s.truncated_tail_bytes) line("truncated tail bytes", s.truncated_tail_bytes);
  if (s.log_records_not_ubx) line("gnss_raw records not one UBX frame", s.log_records_not_ubx);
  if (s.log_other_source) line("gnss_raw records of other sources", s.log_other_source);
  if (s.log_damaged_ranges) line("damaged log ranges", s.log_damaged_ranges);
  line("RXM-RAW", s.rxm_raw);
  line("RXM-RAWX", s.rxm_rawx);
  line("RXM-SFRB", s.rxm_sfrb);
  line("RXM-SFRBX", s.rxm_sfrbx);
  if (s.subframes_dated_by_clock) line("subframes dated by the clock", s.subframes_dated_by_clock);
  if (s.decode_errors) line("malformed RXM payloads (skipped)", s.decode_errors);
  line("epochs", s.epochs);
  if (s.epochs_duplicate) line("duplicate epochs (skipped)", s.epochs_duplicate);
  if (s.epochs_out_of_order) line("out-of-order epochs (skipped)", s.epochs_out_of_order);
  if (s.unknown_satellites) line("measurements of unknown satellites", s.unknown_satellites);
  if (s.sbas_subframes) line("SBAS messages (not decoded)", s.sbas_subframes);
  if (s.other_subframes) line("other subframes (not decoded)", s.other_subframes);
  const LnavStats& l = s.lnav;
  line("GPS subframes", l.subframes);
  if (l.words_bad_parity) line("words with bad parity", l.words_bad_parity);
  if (l.subframes_bad_parity) line("subframes rejected for parity", l.subframes_bad_parity);
  if (l.subframes_bad_preamble) line("subframes rejected: preamble", l.subframes_bad_preamble);
  if (l.subframes_bad_id) line("subframes rejected: subframe id", l.subframes_bad_id);
  if (l.iode_mismatches) line("frames rejected: IODE/IODC mismatch", l.iode_mismatches);
  line("ephemerides", l.ephemerides);
  line("iono/UTC pages", l.iono_utc_pages);
  return o;
}

nlohmann::json RinexConversionSummaryJson(const std::string& input, const std::string& kind,
                                          const std::string& obs_file, const std::string& nav_file,
                                          const GnssStreamData& data) {
  nlohmann::json j;
  j["input"] = input;
  j["input_kind"] = kind;
  j["obs_file"] = obs_file;
  j["nav_file"] = nav_file;
  j["epochs"] = data.obs.epochs.size();
  j["ephemerides"] = data.nav.size();
  j["iono"] = data.nav.iono.valid;
  j["stats"] = UbxDecodeStatsToJson(data.stats);
  j["problems"] = data.problems;
  return j;
}

nlohmann::json UbxDecodeStatsToJson(const UbxDecodeStats& s) {
  nlohmann::json j;
  j["bytes"] = s.bytes;
  j["frames"] = s.frames;
  j["checksum_errors"] = s.checksum_errors;
  j["garbage_bytes"] = s.garbage_bytes;
  j["truncated_tail_bytes"] = s.truncated_tail_bytes;
  j["log_records_not_ubx"] = s.log_records_not_ubx;
  j["log_other_source"] = s.log_other_source;
  j["log_damaged_ranges"] = s.log_damaged_ranges;
  j["rxm_raw"] = s.rxm_raw;
  j["rxm_rawx"] = s.rxm_rawx;
  j["rxm_sfrb"] = s.rxm_sfrb;
  j["rxm_sfrbx"] = s.rxm_sfrbx;
  j["subframes_dated_by_clock"] = s.subframes_dated_by_clock;
  j["decode_errors"] = s.decode_errors;
  j["epochs"] = s.epochs;
  j["epochs_duplicate"] = s.epochs_duplicate;
  j["epochs_out_of_order"] = s.epochs_out_of_order;
  j["unknown_satellites"] = s.unknown_satellites;
  j["signals_dropped"] = s.signals_dropped;
  j["sbas_subframes"] = s.sbas_subframes;
  j["other_subframes"] = s.other_subframes;
  const LnavStats& l = s.lnav;
  j["lnav"] = {{"subframes", l.subframes},
               {"words_bad_parity", l.words_bad_parity},
               {"subframes_bad_parity", l.subframes_bad_parity},
               {"subframes_bad_preamble", l.subframes_bad_preamble},
               {"subframes_bad_id", l.subframes_bad_id},
               {"subframes_without_week", l.subframes_without_week},
               {"iode_mismatches", l.iode_mismatches},
               {"ephemerides", l.ephemerides},
               {"iono_utc_pages", l.iono_utc_pages}};
  return j;
}

}  // namespace dgkit::gnss

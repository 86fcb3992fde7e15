#include "dgkit/firmware/adis16488_driver.hpp"

#include <cstdio>

namespace dgkit::firmware {

namespace a = dgkit::adis16488;

namespace {

std::string Hex16(uint16_t v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%04X", v);
  return buf;
}

// BCD firmware revision 0x0106 -> "1.06".
std::string BcdRevision(uint16_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%x.%02x", v >> 8, v & 0xFF);
  return buf;
}

}  // namespace

int64_t SampleReadDurationNs(const hal::SpiWordTiming& t) {
  const int64_t frames = static_cast<int64_t>(a::kSampleWordCount) + 1;
  const int64_t bit_ns = 1'000'000'000 / std::max<int64_t>(1, t.speed_hz);
  return frames * (16 * bit_ns + int64_t{t.stall_us} * 1000);
}

Adis16488Driver::Adis16488Driver(Adis16488DriverOptions options, hal::SpiBus* spi,
                                 hal::EdgeEvents* data_ready)
    : options_(options), spi_(spi), data_ready_(data_ready) {
  sample_tx_ = a::SampleReadTx();
  sample_rx_.assign(sample_tx_.size(), 0);
}

Result<std::vector<uint16_t>> Adis16488Driver::Exchange(const a::SpiSequence& seq) {
  const std::vector<uint16_t> tx = seq.Tx();
  std::vector<uint16_t> rx(tx.size());
  if (Status st = spi_->Transfer16(tx, rx, options_.timing); !st.ok()) return st;
  return seq.Results(rx);
}

Status Adis16488Driver::Configure(hal::Clock*) {
  const std::string dev = std::string("imu (ADIS16488 on ") + spi_->name() + ")";
  if (options_.dec_rate > a::kMaxDecRate) {
    return Status::Error(dev + ": dec_rate " + std::to_string(options_.dec_rate) + " > " +
                         std::to_string(a::kMaxDecRate));
  }
  if (options_.dr_pin < 1 || options_.dr_pin > 4) {
    return Status::Error(dev + ": dr_pin must be 1..4 (DIO1..DIO4)");
  }
  // A sample read must end before the next DR edge, or every other sample is lost.
  const double period_ns = 1e9 / a::OutputRateHz(options_.dec_rate);
  const int64_t read_ns = SampleReadDurationNs(options_.timing);
  if (static_cast<double>(read_ns) > 0.9 * period_ns) {
    return Status::Error(dev + ": one sample read takes " + std::to_string(read_ns / 1000) +
                         " us at " + std::to_string(options_.timing.speed_hz) + " Hz with " +
                         std::to_string(options_.timing.stall_us) +
                         " us stall, more than 90 % of " + "the " +
                         std::to_string(static_cast<int64_t>(period_ns / 1000)) +
                         " us sample period: raise spi_speed_hz, lower spi_stall_us or dec_rate");
  }

  // Identification (PROD_ID first: nothing is written to a device that is not an ADIS16488).
  a::SpiSequence id(0xFF);  // the page is unknown after power-up: select it explicitly
  id.Page(0);
  id.Read(a::reg::kProdId);
  auto prod = Exchange(id);
  if (!prod.ok()) return Status::Error(dev + ": reading PROD_ID: " + prod.status().message());
  if ((*prod)[0] != a::kProdIdValue) {
    return Status::Error(dev + ": PROD_ID is " + Hex16((*prod)[0]) + ", expected " +
                         Hex16(a::kProdIdValue) + " (wrong device, wiring or SPI mode)");
  }
  a::SpiSequence info(0);
  info.Read(a::reg::kSerialNum);
  info.Read(a::reg::kFirmRev);
  info.Read(a::reg::kFirmDm);
  info.Read(a::reg::kFirmY);
  auto ids = Exchange(info);
  if (!ids.ok()) return Status::Error(dev + ": reading identification: " + ids.status().message());
  serial_number_ = (*ids)[0];
  firmware_rev_ = (*ids)[1];
  firmware_dm_ = (*ids)[2];
  firmware_y_ = (*ids)[3];

  // DEC_RATE, then data ready on DIOn, positive polarity, enabled (FNCTIO_CTRL bits [1:0], 2, 3).
  const uint16_t fnctio = static_cast<uint16_t>((options_.dr_pin - 1) | (1 << 2) | (1 << 3));
  a::SpiSequence cfg(info.final_page());
  cfg.Write16(a::reg::kDecRate, options_.dec_rate);
  cfg.Write16(a::reg::kFnctioCtrl, fnctio);
  cfg.Read(a::reg::kDecRate);
  cfg.Read(a::reg::kFnctioCtrl);
  cfg.Page(0);
  auto back = Exchange(cfg);
  if (!back.ok()) return Status::Error(dev + ": configuring: " + back.status().message());
  if ((*back)[0] != options_.dec_rate || ((*back)[1] & 0x0F) != fnctio) {
    return Status::Error(dev + ": read back DEC_RATE " + Hex16((*back)[0]) + " FNCTIO_CTRL " +
                         Hex16((*back)[1]) + ", wrote " + Hex16(options_.dec_rate) + " and " +
                         Hex16(fnctio));
  }
  return Status::Ok();
}

nlohmann::json Adis16488Driver::Metadata() const {
  return {{"source", options_.source},
          {"type", "imu_raw"},
          {"name", name()},
          {"model", "ADIS16488"},
          {"prod_id", a::kProdIdValue},
          {"serial", Hex16(serial_number_)},
          {"firmware_revision", BcdRevision(firmware_rev_)},
          {"firmware_date", Hex16(firmware_dm_) + "/" + Hex16(firmware_y_)},
          {"dec_rate", options_.dec_rate},
          {"output_rate_hz", a::OutputRateHz(options_.dec_rate)},
          {"record_layout", "adis16488-sample-v1"},
          {"record_layout_version", a::kSampleLayoutVersion},
          {"spi_speed_hz", options_.timing.speed_hz},
          {"spi_stall_us", options_.timing.stall_us},
          {"dr_pin", options_.dr_pin},
          {"scale",
           {{"gyro_deg_s_per_lsb32", a::kGyroDegPerSecPerLsb32},
            {"accel_mg_per_lsb32", a::kAccelMgPerLsb32},
            {"delta_angle_deg_per_lsb32", a::kDeltaAngleDegPerLsb32},
            {"delta_velocity_m_s_per_lsb32", a::kDeltaVelMpsPerLsb32}}}};
}

void Adis16488Driver::Run(DriverContext& ctx) {
  std::array<hal::EdgeEvent, 64> events;
  // The imu_raw payload: device id, encoding, 56 bytes of words (log-format §6.1).
  std::array<uint8_t, 4 + a::kSampleByteCount> payload{};
  uint8_t words_le[a::kSampleByteCount];
  bool have_seq = false;
  uint16_t last_seq = 0;
  bool discontinuity = false;
  SourceStats& stats = ctx.out->stats();
  SilenceWatch silence(options_.silence_timeout_ns);
  while (!ctx.stopping()) {
    Result<size_t> n = data_ready_->Wait(events, options_.dr_timeout_ns);
    if (!n.ok()) {
      // A failed GPIO read is not recoverable by waiting: note it once and stop this source.
      ctx.note(ctx.clock->Now(), "imu: data-ready line failed: " + n.status().message());
      break;
    }
    if (*n == 0) {
      if (data_ready_->exhausted()) break;  // replay: the simulated source has ended
      ++counters_.dr_timeouts;
      if (const MonoTime now = ctx.clock->Now(); silence.Quiet(now)) {
        ++counters_.silences;
        ctx.note(now, "imu: no data-ready edge for " +
                          std::to_string(options_.silence_timeout_ns / 1'000'000) +
                          " ms (cable, power or device?)");
      }
      continue;
    }
    if (const int64_t quiet_ns = silence.Data(events[*n - 1].kernel_time); quiet_ns > 0) {
      ctx.note(events[*n - 1].kernel_time, "imu: data-ready again after " +
                                               std::to_string((quiet_ns + 500'000) / 1'000'000) +
                                               " ms of silence");
      discontinuity = true;
    }
    // Only the newest edge's sample is still in the output registers.
    if (*n > 1) {
      counters_.missed_dr += *n - 1;
      stats.drops.fetch_add(static_cast<uint32_t>(*n - 1), std::memory_order_relaxed);
      discontinuity = true;
    }
    const hal::EdgeEvent& edge = events[*n - 1];
    if (Status st = spi_->Transfer16(sample_tx_, sample_rx_, options_.timing); !st.ok()) {
      ++counters_.spi_errors;
      stats.drops.fetch_add(1, std::memory_order_relaxed);
      discontinuity = true;
      continue;
    }
    // Pipelined: the answer to request k comes out during frame k + 1.
    for (size_t k = 0; k < a::kSampleWordCount; ++k) {
      const uint16_t w = sample_rx_[k + 1];
      words_le[2 * k] = static_cast<uint8_t>(w & 0xFF);
      words_le[2 * k + 1] = static_cast<uint8_t>(w >> 8);
    }
    const uint16_t seq = sample_rx_[1 + a::word::kSeqCnt];
    if (have_seq && static_cast<uint16_t>(seq - last_seq) != 1) {
      const uint16_t step = static_cast<uint16_t>(seq - last_seq);
      ++counters_.seq_gaps;
      // Missed samples, when the step is plausible (a reset restarts the count).
      if (step > 1 && step < 0x8000 && !discontinuity) {
        counters_.missed_dr += step - 1u;
        stats.drops.fetch_add(step - 1u, std::memory_order_relaxed);
      }
      discontinuity = true;
    }
    have_seq = true;
    last_seq = seq;
    if (sample_rx_[1 + a::word::kSysEFlag] != 0) ++counters_.error_flags;
    log::ImuRaw rec;
    rec.device_id = options_.source;
    rec.encoding = log::ImuEncoding::kRegisterWords;
    rec.data = {words_le, sizeof words_le};
    const size_t len = rec.Encode(payload);
    ctx.out->Emit(log::RecordType::kImuRaw, discontinuity ? log::kFlagDiscontinuity : 0,
                  edge.kernel_time, {payload.data(), len});
    discontinuity = false;
    ++counters_.samples;
  }
}

}  // namespace dgkit::firmware

#include "dgkit/firmware/serial_imu_driver.hpp"

#include <array>
#include <fstream>
#include <optional>
#include <sstream>

namespace dgkit::firmware {

SerialImuDriver::SerialImuDriver(SerialImuDriverOptions options, hal::ByteStream* stream)
    : options_(std::move(options)), stream_(stream) {}

Status SerialImuDriver::Configure(hal::Clock*) {
  const std::string dev = std::string("imu (serial on ") + stream_->name() + ")";
  std::ifstream in(options_.layout_path);
  if (!in) return Status::Error(dev + ": " + options_.layout_path + ": cannot open the layout");
  std::ostringstream ss;
  ss << in.rdbuf();
  layout_json_ = ss.str();
  auto layout = serial_imu::ParseLayout(layout_json_, options_.layout_path);
  if (!layout.ok()) return Status::Error(dev + ": " + layout.status().message());
  layout_ = *layout;
  if (layout_.frame_length + 4 > kSmallPayloadBytes) {
    return Status::Error(dev + ": " + options_.layout_path + ": frames of " +
                         std::to_string(layout_.frame_length) + " bytes do not fit a record slot");
  }
  if (Status st = stream_->SetBaud(options_.baud); !st.ok()) {
    return Status::Error(dev + ": " + st.message());
  }
  return Status::Ok();
}

nlohmann::json SerialImuDriver::Metadata() const {
  nlohmann::json layout = nlohmann::json::parse(layout_json_, nullptr, false);
  return {{"source", options_.source},
          {"type", "imu_raw"},
          {"name", name()},
          {"model", layout_.name},
          {"device", stream_->name()},
          {"baud", options_.baud},
          {"record_layout", "serial-frame"},
          {"layout_status", layout_.status},
          {"layout_path", options_.layout_path},
          {"layout", layout.is_discarded() ? nlohmann::json() : layout}};
}

void SerialImuDriver::Run(DriverContext& ctx) {
  std::optional<serial_imu::Framer> framer;
  framer.emplace(layout_);
  std::array<uint8_t, 4096> buf;
  std::array<uint8_t, kSmallPayloadBytes> payload{};
  SourceStats& stats = ctx.out->stats();
  bool discontinuity = false;
  uint64_t seen_checksum_errors = 0;
  // The frame counter followed live: a step other than +1 is a gap; a plausible step (less than
  // half the modulus) counts the frames it skipped as drops. A reconnect restarts the count.
  const std::optional<serial_imu::FrameCounterField> counter_field =
      serial_imu::CounterField(layout_);
  bool have_counter = false;
  uint64_t last_counter = 0;
  SilenceWatch silence(options_.silence_timeout_ns);
  while (!ctx.stopping()) {
    MonoTime capture;
    Result<size_t> n = stream_->Read(buf, options_.read_timeout_ns, &capture);
    if (!n.ok()) {
      const MonoTime lost = ctx.clock->Now();
      ctx.note(lost, "imu: " + n.status().message() + ": reconnecting");
      while (!ctx.stopping()) {
        ctx.clock->SleepUntil(ctx.clock->Now() + options_.reconnect_interval_ns);
        if (stream_->Reopen().ok() && stream_->SetBaud(options_.baud).ok()) break;
      }
      if (ctx.stopping()) break;
      silence.Disarm();  // the loss is noted already
      ++counters_.reconnects;
      stats.reconnects.fetch_add(1, std::memory_order_relaxed);
      const MonoTime back = ctx.clock->Now();
      ctx.note(back, "imu: reconnected after " + std::to_string((back - lost) / 1'000'000) + " ms");
      discontinuity = true;
      framer.emplace(layout_);  // a frame cut by the unplug is not completed
      seen_checksum_errors = 0;
      have_counter = false;
      continue;
    }
    if (*n == 0) {
      if (stream_->exhausted()) break;  // replay: the simulated stream has ended
      if (const MonoTime now = ctx.clock->Now(); silence.Quiet(now)) {
        ++counters_.silences;
        ctx.note(now, "imu: no data for " +
                          std::to_string(options_.silence_timeout_ns / 1'000'000) +
                          " ms (cable, power or device?)");
      }
      continue;
    }
    if (const int64_t quiet_ns = silence.Data(capture); quiet_ns > 0) {
      ctx.note(capture, "imu: data again after " +
                            std::to_string((quiet_ns + 500'000) / 1'000'000) + " ms of silence");
      discontinuity = true;
    }
    framer->Push({buf.data(), *n}, [&](const serial_imu::FrameView& f) {
      if (counter_field) {
        const uint64_t c = counter_field->Read(f.bytes);
        if (have_counter) {
          const uint64_t step =
              (c + counter_field->modulus - last_counter) % counter_field->modulus;
          if (step != 1) {
            ++counters_.counter_gaps;
            if (step > 1 && step < counter_field->modulus / 2) {
              counters_.missed_frames += step - 1;
              stats.drops.fetch_add(static_cast<uint32_t>(step - 1), std::memory_order_relaxed);
            }
            discontinuity = true;
          }
        }
        last_counter = c;
        have_counter = true;
      }
      log::ImuRaw rec;
      rec.device_id = options_.source;
      rec.encoding = log::ImuEncoding::kFrameBytes;
      rec.data = f.bytes;
      const size_t len = rec.Encode(payload);
      ctx.out->Emit(log::RecordType::kImuRaw, discontinuity ? log::kFlagDiscontinuity : 0, capture,
                    {payload.data(), len});
      discontinuity = false;
      ++counters_.frames;
    });
    const serial_imu::FramerCounters& c = framer->counters();
    if (c.checksum_errors > seen_checksum_errors) {
      stats.checksum_errors.fetch_add(
          static_cast<uint32_t>(c.checksum_errors - seen_checksum_errors),
          std::memory_order_relaxed);
      counters_.checksum_errors += c.checksum_errors - seen_checksum_errors;
      seen_checksum_errors = c.checksum_errors;
    }
    counters_.garbage_bytes = c.garbage_bytes;
  }
}

}  // namespace dgkit::firmware

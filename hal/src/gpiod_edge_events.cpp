#include <gpiod.h>
#include <poll.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "dgkit/hal/real.hpp"

namespace dgkit::hal {

struct GpiodEdgeEvents::Impl {
  gpiod_chip* chip = nullptr;
  struct Line {
    GpioLineConfig config;
    gpiod_line* line = nullptr;
    int fd = -1;
    uint64_t sequence = 0;
  };
  std::vector<Line> lines;
  std::vector<pollfd> pollfds;
  ~Impl() {
    for (Line& l : lines) {
      if (l.line) gpiod_line_release(l.line);
    }
    if (chip) gpiod_chip_close(chip);
  }
};

GpiodEdgeEvents::GpiodEdgeEvents(std::unique_ptr<Impl> impl, std::string chip_name)
    : impl_(std::move(impl)), chip_name_(std::move(chip_name)) {}
GpiodEdgeEvents::~GpiodEdgeEvents() = default;

Result<std::unique_ptr<GpiodEdgeEvents>> GpiodEdgeEvents::Open(
    const std::string& chip, std::span<const GpioLineConfig> lines, const std::string& consumer) {
  auto impl = std::make_unique<Impl>();
  impl->chip = gpiod_chip_open_lookup(chip.c_str());
  if (!impl->chip) return Status::Error(chip + ": open GPIO chip: " + std::strerror(errno));
  for (const GpioLineConfig& cfg : lines) {
    const std::string where = chip + " line " + std::to_string(cfg.offset);
    if (!cfg.rising && !cfg.falling) return Status::Error(where + ": no edge requested");
    gpiod_line* line = gpiod_chip_get_line(impl->chip, cfg.offset);
    if (!line) return Status::Error(where + ": " + std::strerror(errno));
    const int flags = cfg.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
    int rc;
    if (cfg.rising && cfg.falling) {
      rc = gpiod_line_request_both_edges_events_flags(line, consumer.c_str(), flags);
    } else if (cfg.rising) {
      rc = gpiod_line_request_rising_edge_events_flags(line, consumer.c_str(), flags);
    } else {
      rc = gpiod_line_request_falling_edge_events_flags(line, consumer.c_str(), flags);
    }
    if (rc < 0) return Status::Error(where + ": request edge events: " + std::strerror(errno));
    Impl::Line l{cfg, line, gpiod_line_event_get_fd(line), 0};
    impl->lines.push_back(l);
    impl->pollfds.push_back({l.fd, POLLIN | POLLPRI, 0});
  }
  return std::unique_ptr<GpiodEdgeEvents>(new GpiodEdgeEvents(std::move(impl), chip));
}

Result<size_t> GpiodEdgeEvents::Wait(std::span<EdgeEvent> out, int64_t timeout_ns) {
  timespec ts{static_cast<time_t>(timeout_ns / kNsPerSecond),
              static_cast<long>(timeout_ns % kNsPerSecond)};
  int rc;
  do {
    rc = ppoll(impl_->pollfds.data(), impl_->pollfds.size(), &ts, nullptr);
  } while (rc < 0 && errno == EINTR);
  if (rc < 0) return Status::Error(chip_name_ + ": ppoll: " + std::strerror(errno));
  size_t n = 0;
  gpiod_line_event events[16];  // the v1 kernel FIFO depth
  for (size_t i = 0; i < impl_->lines.size() && n < out.size(); ++i) {
    if (!(impl_->pollfds[i].revents & (POLLIN | POLLPRI))) continue;
    Impl::Line& l = impl_->lines[i];
    const unsigned want = static_cast<unsigned>(std::min<size_t>(16, out.size() - n));
    const int got = gpiod_line_event_read_fd_multiple(l.fd, events, want);
    if (got < 0) {
      return Status::Error(chip_name_ + " line " + std::to_string(l.config.offset) +
                           ": read events: " + std::strerror(errno));
    }
    for (int k = 0; k < got; ++k) {
      EdgeEvent& e = out[n++];
      e.line = l.config.id;
      e.edge =
          events[k].event_type == GPIOD_LINE_EVENT_RISING_EDGE ? Edge::kRising : Edge::kFalling;
      e.kernel_time =
          MonoTime{static_cast<int64_t>(events[k].ts.tv_sec) * kNsPerSecond + events[k].ts.tv_nsec};
      e.sequence = ++l.sequence;
    }
  }
  return n;
}

}  // namespace dgkit::hal

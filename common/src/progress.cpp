// Progress line on a terminal (progress.hpp).
#include "dgkit/common/progress.hpp"

#include <unistd.h>

#include <algorithm>

namespace dgkit {

ProgressLine::ProgressLine(std::string label, std::FILE* out)
    : ProgressLine(std::move(label), out, false, std::chrono::seconds(1)) {}

ProgressLine::ProgressLine(std::string label, std::FILE* out, bool force, Clock::duration delay,
                           std::function<Clock::time_point()> now)
    : label_(std::move(label)),
      out_(out),
      enabled_(out && (force || ::isatty(::fileno(out)) == 1)),
      delay_(delay),
      now_(std::move(now)) {
  start_ = Now();
  last_draw_ = start_;
}

ProgressLine::~ProgressLine() {
  Finish();
}

void ProgressLine::Update(uint64_t done, uint64_t total) {
  if (!enabled_) return;
  const Clock::time_point t = Now();
  if (t - start_ < delay_) return;
  if (drawn_ && t - last_draw_ < std::chrono::milliseconds(100) && done < total) return;
  constexpr int kBar = 30;
  const double f =
      total ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total)) : 0.0;
  const int n = static_cast<int>(f * kBar);
  std::string bar(static_cast<size_t>(n), '#');
  bar.append(static_cast<size_t>(kBar - n), '.');
  char tail[64];
  std::snprintf(tail, sizeof tail, "] %3d %%  %.1f s", static_cast<int>(f * 100),
                std::chrono::duration<double>(t - start_).count());
  const std::string line = label_ + "  [" + bar + tail;
  std::string pad(width_ > line.size() ? width_ - line.size() : 0, ' ');
  std::fprintf(out_, "\r%s%s", line.c_str(), pad.c_str());
  std::fflush(out_);
  width_ = line.size();
  drawn_ = true;
  last_draw_ = t;
  ++draws_;
}

void ProgressLine::Finish() {
  if (!drawn_) return;
  std::fprintf(out_, "\r%s\r", std::string(width_, ' ').c_str());
  std::fflush(out_);
  drawn_ = false;
  width_ = 0;
}

ProgressFn ProgressLine::Fn() {
  return [this](uint64_t done, uint64_t total) { Update(done, total); };
}

}  // namespace dgkit

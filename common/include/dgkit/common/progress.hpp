// Progress of long work (design guide: "a progress bar on stderr for anything longer than a
// second"). Libraries take a ProgressFn and call it as they go; the command lines draw it with a
// ProgressLine. docs/cli.md, "Progress".
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

namespace dgkit {

// Called with the units done so far and the total (epochs, bytes ...); done <= total. May be
// empty. Cheap to call often: a ProgressLine draws at most every 100 ms.
using ProgressFn = std::function<void(uint64_t done, uint64_t total)>;

// One line on a terminal, "label  [#####.....]  45 %  2.1 s", redrawn in place with '\r', first
// after `delay` (1 s) and then at most every 100 ms, erased by Finish() or the destructor. It
// draws nothing when `out` is not a terminal (logs and pipes stay clean) unless forced.
class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;
  explicit ProgressLine(std::string label, std::FILE* out = stderr);
  ProgressLine(std::string label, std::FILE* out, bool force, Clock::duration delay,
               std::function<Clock::time_point()> now = {});
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void Update(uint64_t done, uint64_t total);
  void Finish();    // erases the line if one was drawn; idempotent
  ProgressFn Fn();  // a callback that updates this line (valid while the line lives)
  int draws() const { return draws_; }

 private:
  Clock::time_point Now() const { return now_ ? now_() : Clock::now(); }
  std::string label_;
  std::FILE* out_;
  bool enabled_;
  Clock::duration delay_;
  std::function<Clock::time_point()> now_;
  Clock::time_point start_, last_draw_;
  bool drawn_ = false;
  int draws_ = 0;
  size_t width_ = 0;  // of the last line drawn
};

}  // namespace dgkit

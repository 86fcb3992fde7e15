// ProgressLine (common/progress.hpp): silent before its delay and when not on a terminal, at most
// one draw per 100 ms, the final 100 % always drawn, the line erased at the end.
#include "dgkit/common/progress.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace dgkit {
namespace {

struct FakeClock {
  ProgressLine::Clock::time_point t{};
  void Advance(int ms) { t += std::chrono::milliseconds(ms); }
};

std::string ReadAll(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

TEST(ProgressLine, DrawsAfterTheDelayAtMostEvery100msAndErases) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  FakeClock clock;
  {
    ProgressLine p("gnss kinematic", f, true, std::chrono::seconds(1), [&] { return clock.t; });
    for (int i = 0; i <= 1000; ++i) {  // 10 ms per unit: 10 s
      p.Update(static_cast<uint64_t>(i), 1000);
      clock.Advance(10);
    }
    // Nothing in the first second; then one draw per 100 ms up to 10 s, and the final 100 %.
    EXPECT_GE(p.draws(), 85);
    EXPECT_LE(p.draws(), 92);
  }
  const std::string out = ReadAll(f);
  EXPECT_EQ(out.find("  0 %"), std::string::npos) << "drawn before the delay";
  EXPECT_NE(out.find("gnss kinematic  [##############################] 100 %"), std::string::npos);
  EXPECT_NE(out.find("[###" + std::string(27, '.') + "]  10 %"), std::string::npos);
  // Erased at the end: the last thing written is spaces between carriage returns.
  const size_t last_cr = out.rfind('\r', out.size() - 2);
  ASSERT_NE(last_cr, std::string::npos);
  EXPECT_EQ(out.back(), '\r');
  EXPECT_EQ(out.substr(last_cr + 1, out.size() - last_cr - 2).find_first_not_of(' '),
            std::string::npos);
  std::fclose(f);
}

TEST(ProgressLine, ShortWorkDrawsNothing) {
  std::FILE* f = std::tmpfile();
  FakeClock clock;
  {
    ProgressLine p("rinex", f, true, std::chrono::seconds(1), [&] { return clock.t; });
    for (int i = 0; i <= 90; ++i, clock.Advance(10)) p.Update(static_cast<uint64_t>(i), 90);
    EXPECT_EQ(p.draws(), 0);
  }
  EXPECT_EQ(ReadAll(f), "");
  std::fclose(f);
}

TEST(ProgressLine, NotATerminalDrawsNothingUnlessForced) {
  std::FILE* f = std::tmpfile();  // a file is not a terminal
  FakeClock clock;
  ProgressLine p("x", f, false, std::chrono::seconds(0), [&] { return clock.t; });
  auto fn = p.Fn();
  for (int i = 0; i < 10; ++i, clock.Advance(200)) fn(static_cast<uint64_t>(i), 10);
  p.Finish();
  EXPECT_EQ(p.draws(), 0);
  EXPECT_EQ(ReadAll(f), "");
  std::fclose(f);
}

}  // namespace
}  // namespace dgkit

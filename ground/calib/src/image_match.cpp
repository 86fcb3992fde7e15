// Images matched to camera events (docs/calib.md §8).
#include "dgkit/calib/image_match.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "dgkit/common/csv.hpp"
#include "dgkit/common/gps_seconds.hpp"
#include "dgkit/common/json_text.hpp"

namespace dgkit::calib {

namespace {

constexpr double kNsToS = 1e-9;
// The final pass's margin beyond the ±0.5 s of the truncated second.
constexpr double kFineMarginS = 0.05;

double Sec(GpsTime t) {
  return static_cast<double>(t.ns) * kNsToS;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t n = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n), v.end());
  const double hi = v[n];
  if (v.size() % 2) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n));
  return 0.5 * (lo + hi);
}

// One-to-one assignment of images (sorted by camera time) to events (sorted by time) that keeps
// the time order, matches as many images as possible and, among those, has the smallest sum of
// |residual| (+0.5 s for an event without hot-shoe edge when the hot-shoe line was logged: a
// misfire is the last thing an image should be given). Dynamic programming over images × events.
struct Assignment {
  std::vector<std::pair<size_t, size_t>> pairs;  // (image, event) in time order
  double cost = 0;
  size_t count() const { return pairs.size(); }
};

struct Problem {
  std::vector<double> cam_s;    // image camera time + 0.5 (centre of the truncated second)
  std::vector<double> event_s;  // event GPS time, s
  std::vector<char> weak;       // event without hot-shoe edge although the line was logged
  double t_ref_s = 0;
};

double Predicted(const Problem& p, size_t j, double offset_s, double drift) {
  return p.event_s[j] + offset_s + drift * (p.event_s[j] - p.t_ref_s);
}

Assignment Assign(const Problem& p, double offset_s, double drift, double tol_s) {
  const size_t n = p.cam_s.size(), m = p.event_s.size();
  // Compatible events of image i: a contiguous range [lo[i], hi[i]) of the sorted events.
  std::vector<double> pred(m);
  for (size_t j = 0; j < m; ++j) pred[j] = Predicted(p, j, offset_s, drift);
  // Scores: matches dominate, the cost breaks ties (cost < 1e6 for any realistic input).
  constexpr double kMatch = 1e6;
  std::vector<double> prev(m + 1, 0.0), cur(m + 1, 0.0);
  std::vector<uint8_t> back((n + 1) * (m + 1), 0);  // 0 skip image, 1 skip event, 2 match
  for (size_t i = 1; i <= n; ++i) {
    cur[0] = 0;
    back[i * (m + 1)] = 0;
    const double c = p.cam_s[i - 1];
    for (size_t j = 1; j <= m; ++j) {
      double best = prev[j];
      uint8_t how = 0;
      if (cur[j - 1] > best) {
        best = cur[j - 1];
        how = 1;
      }
      const double r = c - pred[j - 1];
      if (std::abs(r) <= tol_s) {
        const double w = kMatch - (std::abs(r) + (p.weak[j - 1] ? 0.5 : 0.0));
        if (prev[j - 1] + w > best) {
          best = prev[j - 1] + w;
          how = 2;
        }
      }
      cur[j] = best;
      back[i * (m + 1) + j] = how;
    }
    std::swap(prev, cur);
  }
  Assignment a;
  size_t i = n, j = m;
  while (i > 0 && j > 0) {
    const uint8_t how = back[i * (m + 1) + j];
    if (how == 2) {
      a.pairs.emplace_back(i - 1, j - 1);
      a.cost += std::abs(p.cam_s[i - 1] - pred[j - 1]);
      --i;
      --j;
    } else if (how == 1) {
      --j;
    } else {
      --i;
    }
  }
  std::reverse(a.pairs.begin(), a.pairs.end());
  return a;
}

struct ClockFit {
  double offset_s = 0, drift = 0, drift_uncertainty = 0;
  bool drift_ok = false;
  double offset_any_s = 0, drift_any = 0;  // the best fit whether significant or not
};

// The camera clock from the pairs: y = camera + 0.5 − t = offset + drift·(t − t_ref) + e, e the
// truncation to the second, within ±0.5 s. A minimax (L∞) fit: the centre of the narrowest strip
// holding every pair — with a uniform error the efficient estimator (its error falls like 1/n,
// not 1/√n), and unbiased where least squares is not: at a fixed trigger interval the truncation
// errors are not random but a sawtooth of the drift. The drift is kept when the drifts for which
// every pair stays within ±(0.5 + 0.02) s exclude 0 (and it is within the limit); their
// half-range is the reported uncertainty.
ClockFit FitClock(const Problem& p, const Assignment& a, double max_drift_ppm) {
  ClockFit f;
  if (a.count() == 0) return f;
  std::vector<double> x, y;
  for (auto [i, j] : a.pairs) {
    x.push_back(p.event_s[j] - p.t_ref_s);
    y.push_back(p.cam_s[i] - p.event_s[j]);
  }
  auto half_range = [&](double k, double* mid) {
    double lo = y[0] - k * x[0], hi = lo;
    for (size_t n = 1; n < x.size(); ++n) {
      const double v = y[n] - k * x[n];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    *mid = 0.5 * (lo + hi);
    return 0.5 * (hi - lo);
  };
  double mid0 = 0;
  half_range(0.0, &mid0);
  f.offset_s = f.offset_any_s = mid0;
  const double K = max_drift_ppm * 1e-6;
  if (x.size() < 3 || !(K > 0)) return f;
  // Convex in k: ternary search, then the level set by bisection on either side.
  double lo = -K, hi = K, mid = 0;
  for (int it = 0; it < 200; ++it) {
    const double a1 = lo + (hi - lo) / 3, a2 = hi - (hi - lo) / 3;
    if (half_range(a1, &mid) <= half_range(a2, &mid)) {
      hi = a2;
    } else {
      lo = a1;
    }
  }
  const double k_best = 0.5 * (lo + hi);
  const double level = std::max(0.52, half_range(k_best, &mid) + 0.02);
  auto edge = [&](double inside, double outside) {
    if (half_range(outside, &mid) <= level) return outside;
    for (int it = 0; it < 100; ++it) {
      const double m = 0.5 * (inside + outside);
      (half_range(m, &mid) <= level ? inside : outside) = m;
    }
    return inside;
  };
  const double kl = edge(k_best, -K), kr = edge(k_best, K);
  f.drift_uncertainty = 0.5 * (kr - kl);
  f.drift_any = k_best;
  half_range(k_best, &f.offset_any_s);
  if ((kl > 0 || kr < 0) && std::abs(k_best) < 0.999 * K) {
    f.drift = k_best;
    f.drift_ok = true;
    half_range(k_best, &f.offset_s);
  }
  return f;
}

// The camera's file counter: the digits before the extension ("IMG_0042.JPG" -> 42).
std::optional<long long> FileCounter(const std::string& file) {
  size_t end = file.rfind('.');
  if (end == std::string::npos) end = file.size();
  size_t b = end;
  while (b > 0 && file[b - 1] >= '0' && file[b - 1] <= '9') --b;
  if (b == end || end - b > 9) return std::nullopt;
  return std::stoll(file.substr(b, end - b));
}

std::string Join(const std::vector<std::string>& v, size_t max_items) {
  std::string s;
  for (size_t i = 0; i < v.size() && i < max_items; ++i) s += (i ? ", " : "") + v[i];
  if (v.size() > max_items) s += ", … (" + std::to_string(v.size()) + " in all)";
  return s;
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

std::optional<int64_t> ParseDateTimeOriginal(const std::string& text) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0, used = 0;
  char a = 0, b = 0, t = 0;
  if (std::sscanf(text.c_str(), "%4d%c%2d%c%2d%c%2d:%2d:%2d%n", &y, &a, &mo, &b, &d, &t, &h, &mi,
                  &s, &used) != 9 ||
      static_cast<size_t>(used) != text.size())
    return std::nullopt;
  if (!((a == ':' && b == ':') || (a == '-' && b == '-')) || (t != ' ' && t != 'T'))
    return std::nullopt;
  if (h > 23 || mi > 59 || s > 59) return std::nullopt;
  CalendarTime c;
  c.year = y;
  c.month = mo;
  c.day = d;
  c.hour = h;
  c.minute = mi;
  c.second = s;
  const std::optional<GpsTime> g = FromGpsCalendar(c);
  if (!g) return std::nullopt;
  return g->ns / kNsPerSecond;
}

std::string FormatDateTimeOriginal(int64_t camera_time_s) {
  const CalendarTime c = ToGpsCalendar(GpsTime{camera_time_s * kNsPerSecond});
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d:%02d:%02d %02d:%02d:%02d", c.year, c.month, c.day, c.hour,
                c.minute, c.second);
  return buf;
}

Result<std::vector<CameraImage>> ReadCameraImages(const std::string& path) {
  CsvReader csv;
  if (Status st = csv.Open(path, {"image_id", "datetime_original"}); !st) return st;
  std::vector<CameraImage> out;
  std::set<std::string> seen;
  while (csv.Next()) {
    CameraImage im;
    im.line = csv.line();
    auto id = csv.Text("image_id");
    if (!id.ok()) return id.status();
    im.image_id = id.value();
    if (!seen.insert(im.image_id).second)
      return Status::Error(csv.Where() + ": field 'image_id': image '" + im.image_id +
                           "' listed twice");
    if (csv.Has("file") && !csv.Empty("file")) im.file = csv.Text("file").value();
    auto dto = csv.Text("datetime_original");
    if (!dto.ok()) return dto.status();
    const auto t = ParseDateTimeOriginal(dto.value());
    if (!t)
      return Status::Error(csv.Where() + ": field 'datetime_original': '" + dto.value() +
                           "' is not a date and time 'YYYY:MM:DD HH:MM:SS'");
    im.camera_time_s = *t;
    out.push_back(std::move(im));
  }
  if (out.empty()) return Status::Error(path + ": no images listed");
  return out;
}

Result<CameraEdges> ReadCameraEdges(const std::string& path, const std::string& trigger_name,
                                    const std::string& hotshoe_name) {
  CsvReader csv;
  if (Status st = csv.Open(path, {"name", "seq", "t_gps_s"}); !st) return st;
  CameraEdges out;
  while (csv.Next()) {
    auto name = csv.Text("name");
    if (!name.ok()) return name.status();
    const bool trig = name.value() == trigger_name, shoe = name.value() == hotshoe_name;
    if (!trig && !shoe) continue;
    CameraEdge e;
    e.line = csv.line();
    auto seq = csv.Integer("seq");
    if (!seq.ok()) return seq.status();
    e.seq = seq.value();
    auto tt = csv.Text("t_gps_s");
    if (!tt.ok()) return tt.status();
    const auto t = ParseGpsSeconds(tt.value());
    if (!t)
      return Status::Error(csv.Where() + ": field 't_gps_s': '" + tt.value() +
                           "' is not GPS seconds (digits, '.' and up to 9 decimals)");
    e.t = *t;
    if (csv.Has("edge") && !csv.Empty("edge")) {
      const std::string k = csv.Text("edge").value();
      if (k == "falling") {
        e.kind = EdgeKind::kFalling;
      } else if (k != "rising") {
        return Status::Error(csv.Where() + ": field 'edge': '" + k + "' is not rising/falling");
      }
    }
    (trig ? out.triggers : out.hotshoes).push_back(e);
  }
  auto by_time = [](const CameraEdge& a, const CameraEdge& b) { return a.t < b.t; };
  std::stable_sort(out.triggers.begin(), out.triggers.end(), by_time);
  std::stable_sort(out.hotshoes.begin(), out.hotshoes.end(), by_time);
  return out;
}

Result<MatchResult> MatchImagesToEvents(const std::vector<CameraImage>& images_in,
                                        const std::vector<CameraEdge>& triggers_in,
                                        const std::vector<CameraEdge>& hotshoes_in,
                                        const MatchOptions& opt) {
  MatchResult r;
  if (images_in.empty()) return Status::Error("no images to match");
  if (triggers_in.empty() && hotshoes_in.empty())
    return Status::Error("no trigger and no hot-shoe edges: nothing to match the images to");
  if (!(opt.tolerance_s > 0 && opt.tolerance_s < 5) || !(opt.hotshoe_max_delay_s > 0) ||
      !(opt.hotshoe_min_delay_s >= 0) || opt.hotshoe_min_delay_s >= opt.hotshoe_max_delay_s ||
      !(opt.hotshoe_delay_tolerance_s > 0) || !(opt.debounce_s >= 0))
    return Status::Error(
        "bad match options (tolerance in (0, 5) s, 0 <= min delay < max delay, "
        "delay tolerance > 0, debounce >= 0)");

  // Images in camera-time order (ties: as listed — the file order of the card).
  r.images = images_in;
  std::stable_sort(
      r.images.begin(), r.images.end(),
      [](const CameraImage& a, const CameraImage& b) { return a.camera_time_s < b.camera_time_s; });
  auto by_time = [](const CameraEdge& a, const CameraEdge& b) { return a.t < b.t; };
  r.triggers = triggers_in;
  std::stable_sort(r.triggers.begin(), r.triggers.end(), by_time);
  // Hot-shoe: the chosen polarity, debounced.
  {
    std::vector<CameraEdge> h;
    for (const CameraEdge& e : hotshoes_in) {
      if (e.kind == opt.hotshoe_polarity) {
        h.push_back(e);
      } else {
        ++r.hotshoe_other_polarity;
      }
    }
    std::stable_sort(h.begin(), h.end(), by_time);
    for (const CameraEdge& e : h) {
      if (!r.hotshoes.empty() && Sec(e.t) - Sec(r.hotshoes.back().t) < opt.debounce_s) {
        ++r.hotshoe_bounces;
        continue;
      }
      r.hotshoes.push_back(e);
    }
    if (!hotshoes_in.empty() && r.hotshoes.empty())
      r.warnings.push_back("no hot-shoe edge of the chosen polarity (" +
                           std::to_string(r.hotshoe_other_polarity) +
                           " of the other): the triggers alone are matched");
  }
  const bool have_hotshoe = !r.hotshoes.empty();

  // ---- Trigger -> hot-shoe ----
  std::vector<std::optional<size_t>> shoe_of(r.triggers.size());
  if (have_hotshoe && !r.triggers.empty()) {
    // Pass 1: the first hot-shoe edge in the window after each trigger -> the delay.
    std::vector<double> delays;
    size_t k = 0;
    for (const CameraEdge& t : r.triggers) {
      while (k < r.hotshoes.size() && Sec(r.hotshoes[k].t) - Sec(t.t) <= opt.hotshoe_min_delay_s)
        ++k;
      if (k < r.hotshoes.size() && Sec(r.hotshoes[k].t) - Sec(t.t) <= opt.hotshoe_max_delay_s)
        delays.push_back(Sec(r.hotshoes[k].t) - Sec(t.t));
    }
    if (!delays.empty()) {
      r.median_delay_s = Median(delays);
      std::vector<double> dev;
      for (double d : delays) dev.push_back(std::abs(d - r.median_delay_s));
      r.delay_sd_s = 1.4826 * Median(dev);
      // Pass 2: the unused hot-shoe edge nearest to trigger + median, within the tolerance.
      std::vector<char> used(r.hotshoes.size(), 0);
      size_t lo = 0;
      for (size_t i = 0; i < r.triggers.size(); ++i) {
        const double tt = Sec(r.triggers[i].t), want = tt + r.median_delay_s;
        while (lo < r.hotshoes.size() &&
               Sec(r.hotshoes[lo].t) < want - opt.hotshoe_delay_tolerance_s)
          ++lo;
        std::optional<size_t> best;
        for (size_t j = lo; j < r.hotshoes.size(); ++j) {
          const double th = Sec(r.hotshoes[j].t);
          if (th > want + opt.hotshoe_delay_tolerance_s) break;
          if (used[j] || th - tt <= opt.hotshoe_min_delay_s || th - tt > opt.hotshoe_max_delay_s)
            continue;
          if (!best || std::abs(th - want) < std::abs(Sec(r.hotshoes[*best].t) - want)) best = j;
        }
        if (best) {
          used[*best] = 1;
          shoe_of[i] = best;
        }
      }
    } else {
      r.warnings.push_back("no hot-shoe edge within " + Fixed(opt.hotshoe_max_delay_s, 3) +
                           " s after any trigger: triggers and hot-shoe edges are unrelated "
                           "events here");
    }
  } else if (!have_hotshoe) {
    r.warnings.push_back(
        "no hot-shoe edges: images are matched to the triggers, misfires cannot be told");
  }
  {
    std::vector<char> shoe_used(r.hotshoes.size(), 0);
    for (size_t i = 0; i < r.triggers.size(); ++i) {
      ExposureEvent ev;
      ev.trigger = i;
      ev.hotshoe = shoe_of[i];
      if (shoe_of[i]) {
        shoe_used[*shoe_of[i]] = 1;
        ev.t = r.hotshoes[*shoe_of[i]].t;
      } else {
        ev.t = r.triggers[i].t + static_cast<int64_t>(std::llround(r.median_delay_s * 1e9));
        if (have_hotshoe) r.misfires.push_back(i);
      }
      r.events.push_back(ev);
    }
    for (size_t j = 0; j < r.hotshoes.size(); ++j)
      if (!shoe_used[j]) r.events.push_back({std::nullopt, j, r.hotshoes[j].t});
    std::stable_sort(r.events.begin(), r.events.end(),
                     [](const ExposureEvent& a, const ExposureEvent& b) { return a.t < b.t; });
    for (size_t e = 0; e < r.events.size(); ++e)
      if (!r.events[e].trigger) r.shots_without_trigger.push_back(e);
  }

  if (r.events.empty())
    return Status::Error(
        "no events: no trigger edge and no hot-shoe edge of the chosen polarity (" +
        std::to_string(r.hotshoe_other_polarity) + " of the other)");

  // ---- Image <-> event: vote over the offsets of every pair, then assign ----
  Problem p;
  for (const CameraImage& im : r.images)
    p.cam_s.push_back(static_cast<double>(im.camera_time_s) + 0.5);
  for (const ExposureEvent& e : r.events) {
    p.event_s.push_back(Sec(e.t));
    p.weak.push_back(have_hotshoe && !e.hotshoe);
  }
  r.t_ref = r.events.front().t;
  p.t_ref_s = Sec(r.t_ref);
  const double kBin = 0.25;
  std::map<int64_t, uint32_t> votes;
  for (double c : p.cam_s)
    for (double t : p.event_s) {
      const double d = c - t;
      if (opt.offset_min_s && d < *opt.offset_min_s - opt.tolerance_s) continue;
      if (opt.offset_max_s && d > *opt.offset_max_s + opt.tolerance_s) continue;
      ++votes[static_cast<int64_t>(std::floor(d / kBin))];
    }
  if (votes.empty())
    return Status::Error("no image-event time difference inside the offset range given");
  // Windows of 2·tolerance: the sum of the bins whose start lies in [b, b + width).
  const int64_t width = std::max<int64_t>(1, std::llround(2 * opt.tolerance_s / kBin));
  std::vector<std::pair<uint32_t, int64_t>> windows;  // (votes, first bin)
  {
    std::vector<std::pair<int64_t, uint32_t>> bins(votes.begin(), votes.end());
    size_t hi = 0;
    uint64_t sum = 0;
    for (size_t lo = 0; lo < bins.size(); ++lo) {
      while (hi < bins.size() && bins[hi].first < bins[lo].first + width) sum += bins[hi++].second;
      windows.emplace_back(static_cast<uint32_t>(sum), bins[lo].first);
      sum -= bins[lo].second;
    }
  }
  std::sort(windows.begin(), windows.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  // The strongest windows, at least 1 s apart: candidate offsets.
  std::vector<double> candidates;
  for (const auto& [count, bin] : windows) {
    const double centre = (static_cast<double>(bin) + 0.5 * static_cast<double>(width)) * kBin;
    bool near = false;
    for (double c : candidates) near |= std::abs(c - centre) < 1.0;
    if (near) continue;
    candidates.push_back(centre);
    if (candidates.size() >= 8) break;
  }
  struct Tried {
    double offset_s;
    ClockFit fit;
    Assignment a;
  };
  std::vector<Tried> tried;
  for (double c : candidates) {
    // A wide pass at the window's centre, the clock fitted to its pairs, then the final pass.
    Assignment a = Assign(p, c, 0.0, opt.tolerance_s + kBin);
    ClockFit f = FitClock(p, a, opt.max_drift_ppm);
    if (a.count() == 0) f.offset_s = c;
    // Iterate with the best fit, significant or not (a drift shows only once the pairs of the
    // whole flight are in), then keep the drift only when significant.
    for (int it = 0; it < 4; ++it) {
      const Assignment a2 = Assign(p, f.offset_any_s, f.drift_any, opt.tolerance_s);
      if (a2.count() == 0) break;
      const ClockFit f2 = FitClock(p, a2, opt.max_drift_ppm);
      const bool same =
          std::abs(f2.offset_any_s - f.offset_any_s) < 1e-6 && f2.drift_any == f.drift_any;
      f = f2;
      a = a2;
      if (same) break;
    }
    a = Assign(p, f.offset_s, f.drift, opt.tolerance_s);
    tried.push_back({f.offset_s, f, std::move(a)});
  }
  std::stable_sort(tried.begin(), tried.end(), [](const Tried& x, const Tried& y) {
    return x.a.count() != y.a.count() ? x.a.count() > y.a.count() : x.a.cost < y.a.cost;
  });
  const Tried& best = tried.front();
  for (size_t k = 1; k < tried.size(); ++k)
    if (std::abs(tried[k].offset_s - best.offset_s) >= 1.0) {
      r.runner_up_offset_s = tried[k].offset_s;
      r.runner_up_matched = tried[k].a.count();
      break;
    }
  if (best.a.count() < 2 && !(images_in.size() == 1 && best.a.count() == 1)) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "no camera-clock offset matches two or more of the %zu images to the %zu "
                  "events (images %s .. %s on the camera clock, events %.3f .. %.3f GPS s): no "
                  "usable overlap",
                  r.images.size(), r.events.size(),
                  FormatDateTimeOriginal(r.images.front().camera_time_s).c_str(),
                  FormatDateTimeOriginal(r.images.back().camera_time_s).c_str(),
                  Sec(r.events.front().t), Sec(r.events.back().t));
    return Status::Error(buf);
  }
  r.offset_s = best.fit.offset_s;
  r.drift_ppm = best.fit.drift * 1e6;
  r.drift_uncertainty_ppm = best.fit.drift_uncertainty * 1e6;
  r.drift_estimated = best.fit.drift_ok;
  if (r.runner_up_matched >= best.a.count())
    r.warnings.push_back("ambiguous camera-clock offset: " + Fixed(r.runner_up_offset_s, 3) +
                         " s matches as many images (" + std::to_string(r.runner_up_matched) +
                         ") as " + Fixed(r.offset_s, 3) +
                         " s: the events are too regular to tell them apart (give "
                         "--offset-range)");

  // ---- The final pass: with the clock known to a fraction of a second (minimax over all
  // pairs), an image's event must lie inside its own truncated second (±0.5 s, + a margin for
  // the offset's error and the shutter's jitter). Kept when it matches as many images; it tells
  // apart events that the loose tolerance could not (two events a second apart: the right one
  // is in the image's second, the other is not). ----
  Assignment final_a = best.a;
  double tol_used = opt.tolerance_s;
  {
    const double tight = std::min(opt.tolerance_s, 0.5 + kFineMarginS);
    Assignment t = Assign(p, r.offset_s, best.fit.drift, tight);
    if (t.count() >= final_a.count()) {
      final_a = std::move(t);
      tol_used = tight;
    }
  }

  // ---- The camera's file counter (IMG_0042.JPG): every exposure advances it by one, so with
  // the clock known, image i is exposure u_i + shift (u the counter unwrapped over 9999 -> 0).
  // The shift most of the time-based pairs agree on; the images whose exposure lies inside their
  // own camera second are kept. Used when it matches at least as many images: it resolves what
  // the order alone cannot (events within one camera second, a lost image among them). ----
  {
    std::vector<long long> u(r.images.size());
    bool usable = r.images.size() >= 2;
    long long wrap = 0;
    for (size_t i = 0; i < r.images.size() && usable; ++i) {
      const auto n = FileCounter(r.images[i].file);
      if (!n) {
        usable = false;
        break;
      }
      if (i > 0 && *n + wrap <= u[i - 1]) {
        if (u[i - 1] - wrap - *n < 5000) usable = false;  // out of order, or a counter repeated
        wrap += 10000;
      }
      u[i] = *n + wrap;
    }
    if (usable) {
      std::vector<size_t> expo;  // event indices of the exposures
      std::vector<long long> pos(r.events.size(), -1);
      for (size_t j = 0; j < r.events.size(); ++j)
        if (!have_hotshoe || r.events[j].hotshoe) {
          pos[j] = static_cast<long long>(expo.size());
          expo.push_back(j);
        }
      std::map<long long, size_t> shifts;
      for (auto [i, j] : final_a.pairs)
        if (pos[j] >= 0) ++shifts[pos[j] - u[i]];
      if (!shifts.empty()) {
        long long shift = shifts.begin()->first;
        for (const auto& [sh, n] : shifts)
          if (n > shifts[shift]) shift = sh;
        const double tight = std::min(opt.tolerance_s, 0.5 + kFineMarginS);
        Assignment c;
        for (size_t i = 0; i < r.images.size(); ++i) {
          const long long k = u[i] + shift;
          if (k < 0 || k >= static_cast<long long>(expo.size())) continue;
          const double res = p.cam_s[i] - Predicted(p, expo[k], r.offset_s, best.fit.drift);
          if (std::abs(res) > tight) continue;
          c.pairs.emplace_back(i, expo[k]);
          c.cost += std::abs(res);
        }
        if (c.count() >= final_a.count()) {
          final_a = std::move(c);
          tol_used = tight;
          r.file_counter_used = true;
        }
      }
    }
  }

  // ---- Results ----
  std::vector<char> image_matched(r.images.size(), 0), event_matched(r.events.size(), 0);
  double ss = 0;
  for (auto [i, j] : final_a.pairs) {
    ImageMatch m;
    m.image = i;
    m.event = j;
    m.residual_s = p.cam_s[i] - Predicted(p, j, r.offset_s, best.fit.drift);
    // Ambiguous: a neighbouring event is compatible with this image too.
    for (size_t k = j > 0 ? j - 1 : 0; k <= j + 1 && k < r.events.size(); ++k)
      if (k != j && std::abs(p.cam_s[i] - Predicted(p, k, r.offset_s, best.fit.drift)) <= tol_used)
        m.ambiguous = true;
    r.ambiguous += m.ambiguous;
    ss += m.residual_s * m.residual_s;
    r.residual_max_s = std::max(r.residual_max_s, std::abs(m.residual_s));
    image_matched[i] = 1;
    event_matched[j] = 1;
    r.matches.push_back(m);
    const ExposureEvent& ev = r.events[j];
    if (ev.trigger) {
      ImageEvent ie;
      ie.image_id = r.images[i].image_id;
      ie.trigger_seq = r.triggers[*ev.trigger].seq;
      ie.t_trigger = r.triggers[*ev.trigger].t;
      if (ev.hotshoe) ie.t_hotshoe = r.hotshoes[*ev.hotshoe].t;
      r.image_events.push_back(std::move(ie));
    }
  }
  r.residual_rms_s = std::sqrt(ss / static_cast<double>(r.matches.size()));
  for (size_t i = 0; i < r.images.size(); ++i)
    if (!image_matched[i]) r.unmatched_images.push_back(i);
  for (size_t j = 0; j < r.events.size(); ++j)
    if (!event_matched[j]) r.unmatched_events.push_back(j);
  // ---- The file counter check ----
  {
    std::vector<size_t> exposed_upto(r.events.size() + 1, 0);  // exposures among events [0, j)
    for (size_t j = 0; j < r.events.size(); ++j)
      exposed_upto[j + 1] = exposed_upto[j] + (!have_hotshoe || r.events[j].hotshoe ? 1 : 0);
    for (size_t k = 1; k < r.matches.size(); ++k) {
      const auto na = FileCounter(r.images[r.matches[k - 1].image].file);
      const auto nb = FileCounter(r.images[r.matches[k].image].file);
      if (!na || !nb) continue;
      ++r.file_counter_checked;
      const long long step = ((*nb - *na) % 10000 + 10000) % 10000;
      const long long exposures = static_cast<long long>(exposed_upto[r.matches[k].event + 1] -
                                                         exposed_upto[r.matches[k - 1].event + 1]);
      if (step != exposures % 10000) r.file_counter_disagreements.push_back(k);
    }
    if (!r.file_counter_disagreements.empty()) {
      std::vector<std::string> ids;
      for (size_t k : r.file_counter_disagreements)
        ids.push_back(r.images[r.matches[k].image].image_id);
      r.warnings.push_back(std::to_string(r.file_counter_disagreements.size()) +
                           " places where the file counter disagrees with the matching (the "
                           "exposures between two images): at image " +
                           Join(ids, 10));
    }
  }
  if (r.ambiguous > 0 && !r.file_counter_used)
    r.warnings.push_back(std::to_string(r.ambiguous) +
                         " images matched by their order alone: another event lies within the "
                         "tolerance of their camera time");
  size_t matched_misfires = 0;
  for (size_t i : r.misfires)
    for (const ImageMatch& m : r.matches) matched_misfires += r.events[m.event].trigger == i;
  if (matched_misfires > 0)
    r.warnings.push_back(std::to_string(matched_misfires) +
                         " images matched to triggers without a hot-shoe edge (hot-shoe edges "
                         "lost?)");
  size_t hotshoe_only = 0;
  for (const ImageMatch& m : r.matches) hotshoe_only += !r.events[m.event].trigger;
  if (hotshoe_only > 0)
    r.warnings.push_back(std::to_string(hotshoe_only) +
                         " images matched to hot-shoe edges without a trigger (test shots?): "
                         "not in the image-events file (no trigger time)");
  return r;
}

namespace {

nlohmann::json EventJson(const MatchResult& r, size_t e) {
  const ExposureEvent& ev = r.events[e];
  nlohmann::json j;
  j["trigger_seq"] = ev.trigger ? nlohmann::json(r.triggers[*ev.trigger].seq) : nlohmann::json();
  j["t_trigger_gps_s"] =
      ev.trigger ? nlohmann::json(Sec(r.triggers[*ev.trigger].t)) : nlohmann::json();
  j["hotshoe_seq"] = ev.hotshoe ? nlohmann::json(r.hotshoes[*ev.hotshoe].seq) : nlohmann::json();
  j["t_hotshoe_gps_s"] =
      ev.hotshoe ? nlohmann::json(Sec(r.hotshoes[*ev.hotshoe].t)) : nlohmann::json();
  j["image_id"] = nullptr;
  for (const ImageMatch& m : r.matches)
    if (m.event == e) j["image_id"] = r.images[m.image].image_id;
  return j;
}

}  // namespace

std::string MatchReportJson(const MatchResult& r) {
  nlohmann::json j;
  size_t with_trigger = 0;
  for (const ImageMatch& m : r.matches) with_trigger += r.events[m.event].trigger.has_value();
  j["images"] = r.images.size();
  j["triggers"] = r.triggers.size();
  j["hotshoe_edges"] = r.hotshoes.size();
  j["hotshoe_bounces"] = r.hotshoe_bounces;
  j["hotshoe_other_polarity"] = r.hotshoe_other_polarity;
  j["events"] = r.events.size();
  j["matched"] = r.matches.size();
  j["matched_with_trigger"] = with_trigger;
  j["hotshoe_delay_s"] = {{"median", r.median_delay_s}, {"sd", r.delay_sd_s}};
  j["camera_clock"] = {{"offset_s", r.offset_s},
                       {"t_ref_gps_s", Sec(r.t_ref)},
                       {"drift_ppm", r.drift_ppm},
                       {"drift_uncertainty_ppm", r.drift_uncertainty_ppm},
                       {"drift_estimated", r.drift_estimated},
                       {"residual_rms_s", r.residual_rms_s},
                       {"residual_max_s", r.residual_max_s},
                       {"runner_up_offset_s", r.runner_up_offset_s},
                       {"runner_up_matched", r.runner_up_matched}};
  j["misfires"] = nlohmann::json::array();
  for (size_t i : r.misfires) {
    for (size_t e = 0; e < r.events.size(); ++e)
      if (r.events[e].trigger == i) j["misfires"].push_back(EventJson(r, e));
  }
  j["shots_without_trigger"] = nlohmann::json::array();
  for (size_t e : r.shots_without_trigger) j["shots_without_trigger"].push_back(EventJson(r, e));
  j["unmatched_events"] = nlohmann::json::array();
  for (size_t e : r.unmatched_events) j["unmatched_events"].push_back(EventJson(r, e));
  j["unmatched_images"] = nlohmann::json::array();
  for (size_t i : r.unmatched_images)
    j["unmatched_images"].push_back(
        {{"image_id", r.images[i].image_id},
         {"file", r.images[i].file},
         {"datetime_original", FormatDateTimeOriginal(r.images[i].camera_time_s)}});
  j["file_counter"] = {{"used", r.file_counter_used},
                       {"checked", r.file_counter_checked},
                       {"disagreements", nlohmann::json::array()}};
  for (size_t k : r.file_counter_disagreements)
    j["file_counter"]["disagreements"].push_back(r.images[r.matches[k].image].image_id);
  j["ambiguous"] = r.ambiguous;
  j["ambiguous_images"] = nlohmann::json::array();
  for (const ImageMatch& m : r.matches)
    if (m.ambiguous) j["ambiguous_images"].push_back(r.images[m.image].image_id);
  j["warnings"] = r.warnings;
  return JsonText(j, 2) + "\n";
}

std::string MatchReportText(const MatchResult& r) {
  std::ostringstream o;
  o << r.images.size() << " images, " << r.triggers.size() << " triggers, " << r.hotshoes.size()
    << " hot-shoe edges";
  if (r.hotshoe_bounces) o << " (" << r.hotshoe_bounces << " bounces ignored)";
  o << ": " << r.matches.size() << " images matched, " << r.image_events.size() << " with a trigger"
    << (r.file_counter_used ? " (file counter used)" : "") << "\n";
  o << "hot-shoe delay after the trigger: median " << Fixed(r.median_delay_s * 1e3, 1) << " ms, sd "
    << Fixed(r.delay_sd_s * 1e3, 1) << " ms\n";
  o << "camera clock - GPS: " << Fixed(r.offset_s, 3) << " s at GPS " << Fixed(Sec(r.t_ref), 3);
  if (r.drift_estimated) {
    o << ", drift " << Fixed(r.drift_ppm, 1) << " +- " << Fixed(r.drift_uncertainty_ppm, 1)
      << " ppm";
  } else {
    o << ", drift not significant (" << Fixed(r.drift_ppm, 1) << " +- "
      << Fixed(r.drift_uncertainty_ppm, 1) << " ppm, kept 0)";
  }
  o << "; residuals rms " << Fixed(r.residual_rms_s, 3)
    << " s (0.289 from the 1-s resolution), max " << Fixed(r.residual_max_s, 3) << " s\n";
  auto ev_text = [&](size_t e) {
    const ExposureEvent& ev = r.events[e];
    std::string s;
    if (ev.trigger) s += "trigger " + std::to_string(r.triggers[*ev.trigger].seq);
    if (ev.hotshoe)
      s += std::string(s.empty() ? "" : " + ") + "hot-shoe " +
           std::to_string(r.hotshoes[*ev.hotshoe].seq);
    return s + " at " + Fixed(Sec(ev.t), 3);
  };
  std::vector<std::string> v;
  for (size_t i : r.misfires)
    for (size_t e = 0; e < r.events.size(); ++e)
      if (r.events[e].trigger == i) v.push_back(ev_text(e));
  o << "misfires (trigger, no hot-shoe edge): " << r.misfires.size()
    << (v.empty() ? "" : ": " + Join(v, 50)) << "\n";
  v.clear();
  for (size_t e : r.shots_without_trigger) v.push_back(ev_text(e));
  o << "shots without trigger (hot-shoe only): " << r.shots_without_trigger.size()
    << (v.empty() ? "" : ": " + Join(v, 50)) << "\n";
  v.clear();
  for (size_t e : r.unmatched_events) v.push_back(ev_text(e));
  o << "events without an image: " << r.unmatched_events.size()
    << (v.empty() ? "" : ": " + Join(v, 50)) << "\n";
  v.clear();
  for (size_t i : r.unmatched_images)
    v.push_back(r.images[i].image_id + " (" + FormatDateTimeOriginal(r.images[i].camera_time_s) +
                ")");
  o << "images without an event: " << r.unmatched_images.size()
    << (v.empty() ? "" : ": " + Join(v, 50)) << "\n";
  return o.str();
}

}  // namespace dgkit::calib

// dgsim: truncated Taylor series ("jets") for exact derivatives of the analytic flight path.
//
// A Jet holds the normalized Taylor coefficients c[k] = f^(k)(t0) / k! of a function of time, up to
// order kJetOrder. Arithmetic and the elementary functions below propagate them exactly (to
// rounding), so velocity, acceleration, attitude rates and their derivatives come from the same
// formulas as the values themselves: no finite differences, no hand-written derivative chains.
// After Deriv() the top coefficient is no longer valid (one order is spent).
#pragma once

#include <array>
#include <cmath>

namespace dgsim {

inline constexpr int kJetOrder = 3;  // value + 3 derivatives: position -> jerk, heading -> psi'''

struct Jet {
  std::array<double, kJetOrder + 1> c{};

  Jet() = default;
  explicit Jet(double value) { c[0] = value; }
  // The independent variable t at t0: t0 + 1·(t - t0).
  static Jet Variable(double t0) {
    Jet j(t0);
    j.c[1] = 1.0;
    return j;
  }
  double value() const { return c[0]; }
  // k-th derivative (not the Taylor coefficient).
  double d(int k) const {
    double f = 1.0;
    for (int i = 2; i <= k; ++i) f *= i;
    return c[k] * f;
  }
  bool IsZero() const {
    for (double x : c)
      if (x != 0.0) return false;
    return true;
  }
};

inline Jet operator+(Jet a, const Jet& b) {
  for (int k = 0; k <= kJetOrder; ++k) a.c[k] += b.c[k];
  return a;
}
inline Jet operator-(Jet a, const Jet& b) {
  for (int k = 0; k <= kJetOrder; ++k) a.c[k] -= b.c[k];
  return a;
}
inline Jet operator-(Jet a) {
  for (double& x : a.c) x = -x;
  return a;
}
inline Jet operator+(Jet a, double b) {
  a.c[0] += b;
  return a;
}
inline Jet operator+(double b, Jet a) {
  a.c[0] += b;
  return a;
}
inline Jet operator-(Jet a, double b) {
  a.c[0] -= b;
  return a;
}
inline Jet operator-(double b, const Jet& a) {
  return Jet(b) - a;
}
inline Jet operator*(Jet a, double b) {
  for (double& x : a.c) x *= b;
  return a;
}
inline Jet operator*(double b, Jet a) {
  return a * b;
}
inline Jet operator/(Jet a, double b) {
  for (double& x : a.c) x /= b;
  return a;
}
inline Jet operator*(const Jet& a, const Jet& b) {
  Jet r;
  for (int k = 0; k <= kJetOrder; ++k) {
    double s = 0.0;
    for (int i = 0; i <= k; ++i) s += a.c[i] * b.c[k - i];
    r.c[k] = s;
  }
  return r;
}
inline Jet operator/(const Jet& a, const Jet& b) {
  Jet q;
  for (int k = 0; k <= kJetOrder; ++k) {
    double s = a.c[k];
    for (int i = 1; i <= k; ++i) s -= b.c[i] * q.c[k - i];
    q.c[k] = s / b.c[0];
  }
  return q;
}
inline Jet& operator+=(Jet& a, const Jet& b) {
  return a = a + b;
}

// d/dt as a jet (its top coefficient is invalid afterwards).
inline Jet Deriv(const Jet& a) {
  Jet r;
  for (int k = 0; k < kJetOrder; ++k) r.c[k] = (k + 1) * a.c[k + 1];
  return r;
}
// Antiderivative with the given value at t0 (restores the order Deriv spent).
inline Jet Integ(const Jet& a, double value) {
  Jet r(value);
  for (int k = 0; k < kJetOrder; ++k) r.c[k + 1] = a.c[k] / (k + 1);
  return r;
}

inline void SinCos(const Jet& u, Jet* s, Jet* co) {
  s->c[0] = std::sin(u.c[0]);
  co->c[0] = std::cos(u.c[0]);
  for (int k = 1; k <= kJetOrder; ++k) {
    double ss = 0.0, cc = 0.0;
    for (int j = 1; j <= k; ++j) {
      ss += j * u.c[j] * co->c[k - j];
      cc -= j * u.c[j] * s->c[k - j];
    }
    s->c[k] = ss / k;
    co->c[k] = cc / k;
  }
}
inline Jet Sin(const Jet& u) {
  Jet s, c;
  SinCos(u, &s, &c);
  return s;
}
inline Jet Cos(const Jet& u) {
  Jet s, c;
  SinCos(u, &s, &c);
  return c;
}
inline Jet Sqrt(const Jet& a) {
  Jet s(std::sqrt(a.c[0]));
  for (int k = 1; k <= kJetOrder; ++k) {
    double x = a.c[k];
    for (int i = 1; i < k; ++i) x -= s.c[i] * s.c[k - i];
    s.c[k] = x / (2.0 * s.c[0]);
  }
  return s;
}
inline Jet Atan(const Jet& u) {
  return Integ(Deriv(u) / (1.0 + u * u), std::atan(u.c[0]));
}
inline Jet Atan2(const Jet& y, const Jet& x) {
  return Integ((x * Deriv(y) - y * Deriv(x)) / (x * x + y * y), std::atan2(y.c[0], x.c[0]));
}

// Scalar versions so that templates work on double and Jet alike.
inline double Sin(double x) {
  return std::sin(x);
}
inline double Cos(double x) {
  return std::cos(x);
}
inline double Sqrt(double x) {
  return std::sqrt(x);
}
inline double Atan(double x) {
  return std::atan(x);
}
inline double Atan2(double y, double x) {
  return std::atan2(y, x);
}
inline double Value(double x) {
  return x;
}
inline double Value(const Jet& x) {
  return x.c[0];
}

}  // namespace dgsim

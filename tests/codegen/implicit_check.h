// Shared by the M-form emitted-code tests (test_implicit.cpp, slow_implicit_building.cpp).
#pragma once

#include "check.h"
#include "isd/synth/derive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace isd::codegen::test {

using isd::synth::DerivedModel;

inline isd::Model compile(const DerivedModel& dm) { return compile_private(dm, "isd-codegen-implicit"); }

inline double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

inline void expect_equal(const std::vector<double>& a, const std::vector<double>& b, double tol,
                         const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, std::fabs(a[i] - b[i]));
  EXPECT_LE(d, tol * std::max(max_abs(a), max_abs(b)) + 1e-300) << what;
}

/// One RK4 step of dx/dt = f(x, u(t)) with u = (q, q̇, q̈) of q(t) = a·sin(ωt).
template <class F>
inline void rk4(F f, std::vector<double>& x, double t, double h) {
  const size_t n = x.size();
  auto u = [](double s) {
    const double a = 0.01, w = 7.0;
    return std::vector<double>{a * std::sin(w * s), a * w * std::cos(w * s), -a * w * w * std::sin(w * s)};
  };
  std::vector<double> k1(n), k2(n), k3(n), k4(n), y(n);
  f(x, u(t), k1);
  for (size_t i = 0; i < n; ++i) y[i] = x[i] + 0.5 * h * k1[i];
  f(y, u(t + 0.5 * h), k2);
  for (size_t i = 0; i < n; ++i) y[i] = x[i] + 0.5 * h * k2[i];
  f(y, u(t + 0.5 * h), k3);
  for (size_t i = 0; i < n; ++i) y[i] = x[i] + h * k3[i];
  f(y, u(t + h), k4);
  for (size_t i = 0; i < n; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

}  // namespace isd::codegen::test

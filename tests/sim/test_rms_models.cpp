// The hand-written reference models: names and sizes as the network files say, prepare()'s
// refusals, and every Jacobian, linear() and the batched forms against the scalar right-hand side.
#include "isd/reference/reference.h"
#include "isd/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace {

const char* const kModels[] = {"passive", "parallel_isd", "series_isd"};

isd::Model ref(const char* name) { return isd::Model(isd_reference_model(name)); }

/// A random operating point with a strong cubic spring, so the Jacobians are far from the linear ones.
struct Point {
  std::vector<double> p, cache, x, u;
};
Point random_point(const isd::Model& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Point pt;
  pt.p = m.defaults();
  for (auto& v : pt.p) v *= 1.0 + 0.2 * U(rng);
  pt.p[static_cast<size_t>(m.param_index("eps"))] = 0.7;
  pt.p[static_cast<size_t>(m.param_index("k3"))] = 3e7;
  if (m.param_index("b") >= 0) pt.p[static_cast<size_t>(m.param_index("b"))] = 50 + 20 * U(rng);
  pt.cache.resize(static_cast<size_t>(m->n_cache));
  EXPECT_EQ(m->prepare(pt.p.data(), pt.cache.data()), 0);
  for (int j = 0; j < m.n_states(); ++j) pt.x.push_back(0.05 * U(rng));
  pt.u = {0.02 * U(rng), 0.1 * U(rng), 0.0};
  return pt;
}

// Central differences with a step relative to the variable; tolerance relative to each column's
// scale (parameter columns differ by many orders of magnitude: ∂/∂k3 ~ x³, ∂/∂eps ~ k3 x³).
template <class F>
void check_jacobian(const std::vector<double>& analytic, int rows, std::vector<double> at, F&& f,
                    const std::string& what) {
  const int cols = static_cast<int>(at.size());
  for (int j = 0; j < cols; ++j) {
    double scale = 1e-300;
    for (int i = 0; i < rows; ++i) scale = std::max(scale, std::fabs(analytic[static_cast<size_t>(i * cols + j)]));
    const double h = 1e-6 * std::max(std::fabs(at[static_cast<size_t>(j)]), 1e-2);
    std::vector<double> xp = at, xm = at;
    xp[static_cast<size_t>(j)] += h;
    xm[static_cast<size_t>(j)] -= h;
    const std::vector<double> fp = f(xp), fm = f(xm);
    for (int i = 0; i < rows; ++i) {
      const double fd = (fp[static_cast<size_t>(i)] - fm[static_cast<size_t>(i)]) / (2 * h);
      EXPECT_NEAR(analytic[static_cast<size_t>(i * cols + j)], fd, 1e-6 * scale + 1e-6 * std::fabs(fd))
          << what << " (" << i << ", " << j << ")";
    }
  }
}

}  // namespace

TEST(ReferenceModels, NamesAndSizesFollowTheNetworkFiles) {
  EXPECT_EQ(isd_reference_model("nope"), nullptr);
  EXPECT_EQ(isd_reference_model(nullptr), nullptr);
  const auto p = ref("passive"), par = ref("parallel_isd"), ser = ref("series_isd");
  EXPECT_EQ(p.param_names(), (std::vector<std::string>{"m1", "m2", "k2", "k1", "c", "eps", "k3"}));
  EXPECT_EQ(par.param_names(), (std::vector<std::string>{"m1", "m2", "k2", "k1", "b", "c", "eps", "k3"}));
  EXPECT_EQ(ser.param_names(), par.param_names());
  EXPECT_EQ(p.state_names(), (std::vector<std::string>{"x_sprung", "v_sprung", "x_unsprung", "v_unsprung"}));
  EXPECT_EQ(par.state_names(), p.state_names());
  EXPECT_EQ(ser.state_names(), (std::vector<std::string>{"x_sprung", "v_sprung", "x_unsprung", "v_unsprung", "v_mid"}));
  for (const char* name : kModels) {
    const auto m = ref(name);
    EXPECT_EQ(m.name(), name);
    EXPECT_EQ(m.output_names(), (std::vector<std::string>{"BA", "SWS", "DTL"}));
    EXPECT_EQ(m->input_order, 0);
    EXPECT_EQ(m->output_input_order[1], -1);
    EXPECT_EQ(m->output_input_order[2], 0);
    EXPECT_EQ(m->is_nonlinear, 1);
  }
  EXPECT_DOUBLE_EQ(ser.defaults()[static_cast<size_t>(ser.param_index("b"))], 298.64);
  EXPECT_DOUBLE_EQ(par.defaults()[static_cast<size_t>(par.param_index("k1"))], 13005);
}

TEST(ReferenceModels, PrepareRefusesWithAReason) {
  const auto ser = ref("series_isd");
  auto p = ser.defaults();
  p[static_cast<size_t>(ser.param_index("b"))] = 0;
  try {
    (void)isd::prepare(ser, p);
    FAIL() << "b = 0 must be refused";
  } catch (const isd::InadmissibleError& e) {
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
  for (const char* name : kModels) {
    const auto m = ref(name);
    auto q = m.defaults();
    q[0] = -1;  // m1
    EXPECT_THROW((void)isd::prepare(m, q), isd::InadmissibleError) << name;
    q = m.defaults();
    q[1] = 0;  // m2
    EXPECT_THROW((void)isd::prepare(m, q), isd::InadmissibleError) << name;
    q = m.defaults();
    q[3] = std::nan("");
    EXPECT_THROW((void)isd::prepare(m, q), isd::InadmissibleError) << name;
  }
}

TEST(ReferenceModels, SeriesAccelerationsSolveTheNodeEquations) {
  // M a = r with M = [[m1+b, 0, −b], [0, m2, 0], [−b, 0, b]]: check the solved form against it.
  const auto m = ref("series_isd");
  std::mt19937_64 rng(5);
  const Point pt = random_point(m, rng);
  std::vector<double> f(5);
  m->rhs(pt.cache.data(), pt.x.data(), pt.u.data(), f.data());
  const double m1 = pt.p[0], m2 = pt.p[1], k2 = pt.p[2], k1 = pt.p[3], b = pt.p[4], c = pt.p[5], eps = pt.p[6],
               k3 = pt.p[7];
  const double d = pt.x[0] - pt.x[2];
  const double Fs = k1 * d + eps * k3 * d * d * d, Fd = c * (pt.x[4] - pt.x[3]), Ft = k2 * (pt.x[2] - pt.u[0]);
  const double a1 = f[1], a2 = f[3], am = f[4];
  EXPECT_NEAR((m1 + b) * a1 - b * am, -Fs, 1e-9 * std::fabs(Fs));
  EXPECT_NEAR(m2 * a2, Fs + Fd - Ft, 1e-9 * std::fabs(Ft));
  EXPECT_NEAR(-b * a1 + b * am, -Fd, 1e-9 * std::fabs(Fd));
  EXPECT_EQ(f[0], pt.x[1]);
  EXPECT_EQ(f[2], pt.x[3]);
}

TEST(ReferenceModels, ParallelAccelerationsSolveTheInertanceSystem) {
  const auto m = ref("parallel_isd");
  std::mt19937_64 rng(6);
  const Point pt = random_point(m, rng);
  std::vector<double> f(4);
  m->rhs(pt.cache.data(), pt.x.data(), pt.u.data(), f.data());
  const double m1 = pt.p[0], m2 = pt.p[1], k2 = pt.p[2], k1 = pt.p[3], b = pt.p[4], c = pt.p[5], eps = pt.p[6],
               k3 = pt.p[7];
  const double d = pt.x[0] - pt.x[2];
  const double F = k1 * d + eps * k3 * d * d * d + c * (pt.x[1] - pt.x[3]), Ft = k2 * (pt.x[2] - pt.u[0]);
  EXPECT_NEAR((m1 + b) * f[1] - b * f[3], -F, 1e-9 * std::fabs(F));
  EXPECT_NEAR(-b * f[1] + (m2 + b) * f[3], F - Ft, 1e-9 * std::fabs(Ft));
}

TEST(ReferenceModels, JacobiansMatchFiniteDifferences) {
  std::mt19937_64 rng(2024);
  for (const char* name : kModels) {
    const auto m = ref(name);
    const int n = m.n_states(), np = m.n_params(), ny = m.n_outputs();
    for (int trial = 0; trial < 3; ++trial) {
      const Point pt = random_point(m, rng);
      auto rhs_x = [&](const std::vector<double>& x) {
        std::vector<double> f(static_cast<size_t>(n));
        m->rhs(pt.cache.data(), x.data(), pt.u.data(), f.data());
        return f;
      };
      auto rhs_u = [&](const std::vector<double>& u) {
        std::vector<double> f(static_cast<size_t>(n));
        m->rhs(pt.cache.data(), pt.x.data(), u.data(), f.data());
        return f;
      };
      auto rhs_p = [&](const std::vector<double>& p) {
        std::vector<double> f(static_cast<size_t>(n)), cache(static_cast<size_t>(m->n_cache));
        EXPECT_EQ(m->prepare(p.data(), cache.data()), 0);
        m->rhs(cache.data(), pt.x.data(), pt.u.data(), f.data());
        return f;
      };
      auto out_x = [&](const std::vector<double>& x) {
        std::vector<double> y(static_cast<size_t>(ny));
        m->outputs(pt.cache.data(), x.data(), pt.u.data(), y.data());
        return y;
      };
      auto out_u = [&](const std::vector<double>& u) {
        std::vector<double> y(static_cast<size_t>(ny));
        m->outputs(pt.cache.data(), pt.x.data(), u.data(), y.data());
        return y;
      };
      std::vector<double> Jx(static_cast<size_t>(n * n)), Ju(static_cast<size_t>(n * 3)),
          Jp(static_cast<size_t>(n * np)), Ox(static_cast<size_t>(ny * n)), Ou(static_cast<size_t>(ny * 3));
      const double* P = pt.p.data();
      const double* K = pt.cache.data();
      m->jac_x(P, K, pt.x.data(), pt.u.data(), Jx.data());
      m->jac_u(P, K, pt.x.data(), pt.u.data(), Ju.data());
      m->jac_p(P, K, pt.x.data(), pt.u.data(), Jp.data());
      m->out_jac_x(P, K, pt.x.data(), pt.u.data(), Ox.data());
      m->out_jac_u(P, K, pt.x.data(), pt.u.data(), Ou.data());
      const std::string tag = std::string(name) + " trial " + std::to_string(trial) + ": ";
      check_jacobian(Jx, n, pt.x, rhs_x, tag + "jac_x");
      check_jacobian(Ju, n, pt.u, rhs_u, tag + "jac_u");
      check_jacobian(Jp, n, pt.p, rhs_p, tag + "jac_p");
      check_jacobian(Ox, ny, pt.x, out_x, tag + "out_jac_x");
      check_jacobian(Ou, ny, pt.u, out_u, tag + "out_jac_u");
    }
  }
}

TEST(ReferenceModels, LinearIsTheJacobianAtZeroAndOutputInputOrderMatchesD) {
  for (const char* name : kModels) {
    const auto m = ref(name);
    const int n = m.n_states(), ny = m.n_outputs();
    const auto prep = isd::prepare(m, m.defaults());
    std::vector<double> A(static_cast<size_t>(n * n)), B(static_cast<size_t>(n * 3)), C(static_cast<size_t>(ny * n)),
        D(static_cast<size_t>(ny * 3)), J(A.size()), Jo(C.size()), Jd(D.size());
    m->linear(prep.p.data(), prep.cache.data(), A.data(), B.data(), C.data(), D.data());
    const std::vector<double> x0(static_cast<size_t>(n), 0.0), u0(3, 0.0);
    m->jac_x(prep.p.data(), prep.cache.data(), x0.data(), u0.data(), J.data());
    m->out_jac_x(prep.p.data(), prep.cache.data(), x0.data(), u0.data(), Jo.data());
    m->out_jac_u(prep.p.data(), prep.cache.data(), x0.data(), u0.data(), Jd.data());
    EXPECT_EQ(A, J) << name;
    EXPECT_EQ(C, Jo) << name;
    EXPECT_EQ(D, Jd) << name;
    for (int o = 0; o < ny; ++o) {
      int order = -1;
      for (int k = 0; k < 3; ++k)
        if (D[static_cast<size_t>(o * 3 + k)] != 0) order = k;
      EXPECT_EQ(m->output_input_order[o], order) << name << " output " << o;
    }
    for (int i = 0; i < n; ++i) EXPECT_EQ(B[static_cast<size_t>(i * 3 + 1)], 0.0) << name;  // input_order 0
  }
}

TEST(ReferenceModels, BatchFormsEqualScalarForms) {
  std::mt19937_64 rng(77);
  for (const char* name : kModels) {
    const auto m = ref(name);
    const int n = m.n_states(), ny = m.n_outputs(), nc = m->n_cache;
    const size_t count = 13;
    std::vector<Point> pts;
    for (size_t i = 0; i < count; ++i) pts.push_back(random_point(m, rng));
    std::vector<double> cache(static_cast<size_t>(nc) * count), x(static_cast<size_t>(n) * count), u(3 * count);
    for (size_t i = 0; i < count; ++i) {
      for (int k = 0; k < nc; ++k) cache[static_cast<size_t>(k) * count + i] = pts[i].cache[static_cast<size_t>(k)];
      for (int j = 0; j < n; ++j) x[static_cast<size_t>(j) * count + i] = pts[i].x[static_cast<size_t>(j)];
      for (int k = 0; k < 3; ++k) u[static_cast<size_t>(k) * count + i] = pts[i].u[static_cast<size_t>(k)];
    }
    std::vector<double> f(static_cast<size_t>(n) * count), y(static_cast<size_t>(ny) * count);
    m->rhs_batch(count, cache.data(), x.data(), u.data(), f.data());
    m->outputs_batch(count, cache.data(), x.data(), u.data(), y.data());
    for (size_t i = 0; i < count; ++i) {
      std::vector<double> fs(static_cast<size_t>(n)), ys(static_cast<size_t>(ny));
      m->rhs(pts[i].cache.data(), pts[i].x.data(), pts[i].u.data(), fs.data());
      m->outputs(pts[i].cache.data(), pts[i].x.data(), pts[i].u.data(), ys.data());
      for (int j = 0; j < n; ++j)
        EXPECT_NEAR(f[static_cast<size_t>(j) * count + i], fs[static_cast<size_t>(j)],
                    1e-13 * std::fabs(fs[static_cast<size_t>(j)]));
      for (int o = 0; o < ny; ++o)
        EXPECT_NEAR(y[static_cast<size_t>(o) * count + i], ys[static_cast<size_t>(o)],
                    1e-13 * std::fabs(ys[static_cast<size_t>(o)]));
    }
  }
}

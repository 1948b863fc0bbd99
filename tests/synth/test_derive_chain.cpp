// Generated chains far larger than the shipped networks (isd/synth/chain.h), derived by the block-wise
// solves, against an independent route: the nodal inertance, damping and stiffness matrices M, Cd,
// K assembled here element by element, which the linearisation must satisfy as
// M·(dv/dt) + Cd·v + K·x = f(q) column by column (no inverse needed). And a network with many
// parameters in one expression (the cheap normal form of linearise) against its closed form.
#include "isd/synth/chain.h"
#include "isd/synth/derive_linear.h"
#include "isd/synth/progress.h"
#include "synth_test_util.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace isd::synth::test {
namespace {

using GiNaC::ex;
using Matrix = std::vector<std::vector<double>>;

struct Nodal {
  std::vector<std::string> coords;  ///< inertial nodes: masses n1 … and the massless mid nodes
  Matrix M, Cd, K;                  ///< over coords (K is zero on the mid nodes: no spring reaches them)
  std::vector<double> tyre;         ///< K's column for the road displacement q
};

// Coordinates in the chain's naming; ground and the road are not coordinates.
Nodal assemble(const Network& net) {
  Nodal n;
  std::map<std::string, size_t> at;
  for (const std::string& node : net.nodes)
    if (node != "road" && node != "ground") at[node] = n.coords.size(), n.coords.push_back(node);
  const size_t N = n.coords.size();
  n.M = n.Cd = n.K = Matrix(N, std::vector<double>(N, 0.0));
  n.tyre.assign(N, 0.0);
  const GiNaC::exmap defaults = net.defaults();
  auto value = [&](const ex& e) { return evaluate(e, defaults); };
  // y·δδᵀ for an element of coefficient y between a and b (the road contributes to `tyre` only).
  auto add = [&](Matrix& W, const Element& e, double y) {
    const bool ra = at.count(e.a) > 0, rb = at.count(e.b) > 0;
    if (ra) W[at[e.a]][at[e.a]] += y;
    if (rb) W[at[e.b]][at[e.b]] += y;
    if (ra && rb) W[at[e.a]][at[e.b]] -= y, W[at[e.b]][at[e.a]] -= y;
    if (&W == &n.K && ra && e.b == "road") n.tyre[at[e.a]] += y;
  };
  for (const Element& e : net.elements) {
    const double y = value(*e.coefficient);
    switch (e.kind) {
      case ElementKind::Mass:
        n.M[at[e.a]][at[e.a]] += y;
        break;
      case ElementKind::Inerter:
        add(n.M, e, y);
        break;
      case ElementKind::Damper:
        add(n.Cd, e, y);
        break;
      case ElementKind::Spring:
        add(n.K, e, y);
        break;
      default:
        ADD_FAILURE() << "unexpected element " << e.name;
    }
  }
  return n;
}

double numeric_entry(const GiNaC::matrix& A, unsigned r, unsigned c, const GiNaC::exmap& defaults) {
  return evaluate(A(r, c), defaults);
}

void check_against_nodal_matrices(const std::string& text) {
  const Network net = parse_network(text, "chain.isd");
  const DerivedModel m = derive_linear(net);
  const Nodal n = assemble(net);
  const GiNaC::exmap defaults = net.defaults();
  const size_t N = n.coords.size();
  // Every inertial node has a velocity state; the n-nodes (springs) a displacement state too.
  std::vector<int> x_of(N, -1), v_of(N, -1);
  for (size_t i = 0; i < N; ++i) {
    for (size_t k = 0; k < m.state_names.size(); ++k) {
      if (m.state_names[k] == "x_" + n.coords[i]) x_of[i] = static_cast<int>(k);
      if (m.state_names[k] == "v_" + n.coords[i]) v_of[i] = static_cast<int>(k);
    }
    ASSERT_GE(v_of[i], 0) << n.coords[i];
    ASSERT_EQ(x_of[i] >= 0, n.coords[i].rfind("mid", 0) != 0) << n.coords[i];
  }
  size_t expected_states = 0;
  for (size_t i = 0; i < N; ++i) expected_states += x_of[i] >= 0 ? 2 : 1;
  ASSERT_EQ(m.states.size(), expected_states);
  const unsigned ns = static_cast<unsigned>(m.states.size());
  // Column j of A (and the column of q in B): dx/dt rows are the velocity state, dv/dt rows obey
  // M·(dv/dt) = −Cd·v − K·x (+ the tyre's stiffness times q).
  for (unsigned j = 0; j <= ns; ++j) {
    const bool input = j == ns;
    auto col = [&](int state) -> double {
      return input ? numeric_entry(m.B, static_cast<unsigned>(state), 0, defaults)
                   : numeric_entry(m.A, static_cast<unsigned>(state), j, defaults);
    };
    double scale = 1;
    for (size_t i = 0; i < N; ++i) scale = std::max(scale, std::abs(n.K[i][i]));
    for (size_t i = 0; i < N; ++i) {
      if (x_of[i] >= 0) {
        EXPECT_EQ(col(x_of[i]), !input && static_cast<int>(j) == v_of[i] ? 1.0 : 0.0);
      }
      double residual = 0;
      for (size_t c = 0; c < N; ++c) {
        residual += n.M[i][c] * col(v_of[c]);
        if (!input && static_cast<int>(j) == v_of[c]) residual += n.Cd[i][c];
        if (!input && static_cast<int>(j) == x_of[c]) residual += n.K[i][c];
      }
      if (input) residual -= n.tyre[i];
      EXPECT_NEAR(residual, 0.0, 1e-9 * scale) << "row " << n.coords[i] << ", column " << j;
    }
  }
}

TEST(Chain, ThirtyMassesWithSeriesInerterBranchesMatchTheNodalMatrices) {
  check_against_nodal_matrices(chain_network_text(30, ChainInerter::Series));
}

TEST(Chain, ParallelInertersMatchTheNodalMatrices) {
  check_against_nodal_matrices(chain_network_text(4, ChainInerter::Parallel));
}

TEST(Chain, TheSingularityConditionsAreTheBlocksDeterminants) {
  // The inertance matrix of the series chain is block diagonal, {n1} and {n_i, mid_i}: det M is the
  // product of m1 and the blocks' m_i·b_i, kept as that product (expanded it has one term anyway).
  const Network net = parse_network(chain_network_text(3, ChainInerter::Series), "chain.isd");
  const DerivedModel m = derive_linear(net);
  ASSERT_EQ(m.conditions.size(), 1u);
  const ex expected = param(net, "m1") * param(net, "m2") * param(net, "b2") * param(net, "m3") * param(net, "b3");
  EXPECT_TRUE((m.conditions[0].expr - expected).normal().is_zero()) << m.conditions[0].reason;
  EXPECT_EQ(m.conditions[0].reason, "inertance matrix is singular (det = b2*b3*m1*m2*m3 = 0)");
}

TEST(Chain, ManyParametersInOneStiffness) {
  // 200 parameters: GiNaC's normal() still finishes here, so the cheap normal form of the
  // linearisation is compared with the closed form exactly.
  const size_t P = 200;
  const Network net = parse_network(many_parameters_network_text(P), "many.isd");
  const DerivedModel m = derive_linear(net);
  ex k = 0;
  for (size_t i = 1; i <= P; ++i) k += param(net, "p" + std::to_string(i));
  const ex m1 = param(net, "m1"), m2 = param(net, "m2"), b = param(net, "b");
  // Body and wheel coupled by the inerter: M = [[m1 + b, −b], [−b, m2 + b]], det = m1 m2 + b(m1 + m2);
  // the spring's column of M⁻¹ in the body row is −(m2 + b)·k/det + b·k/det = −m2·k/det.
  const ex det = m1 * m2 + b * (m1 + m2);
  const unsigned xs = static_cast<unsigned>(state_index(m, "x_sprung"));
  const unsigned vs = static_cast<unsigned>(state_index(m, "v_sprung"));
  const unsigned vu = static_cast<unsigned>(state_index(m, "v_unsprung"));
  EXPECT_TRUE((m.A(vs, xs) + m2 * k / det).normal().is_zero()) << m.A(vs, xs);
  EXPECT_TRUE((m.A(vu, xs) - m1 * k / det).normal().is_zero()) << m.A(vu, xs);
  // And it evaluates as the sum of the defaults (p_i = 1 + i mod 7).
  double ksum = 0;
  for (size_t i = 1; i <= P; ++i) ksum += 1 + static_cast<double>(i % 7);
  EXPECT_NEAR(evaluate(m.A(vs, xs), net.defaults()), -45 * ksum / (320 * 45 + 200 * (320 + 45)), 1e-12);
}

// ---- long derivations are announced and show progress; too many states are refused (issue 28) ----

/// Collects the notices of one scope (isd/synth/progress.h) instead of printing them.
struct CapturedNotices {
  std::vector<std::string> lines;
  std::mutex m;
  CapturedNotices() {
    set_progress_sink([this](const std::string& l) {
      const std::lock_guard<std::mutex> lock(m);
      lines.push_back(l);
    });
  }
  ~CapturedNotices() {
    set_progress_sink([](const std::string& l) { std::cerr << "isd: " << l << std::endl; });
  }
};

// n masses with a spring, a damper and an inerter between neighbours, every value a number: the
// inertance block couples all n nodes (the costly shape), yet with numbers it is cheap to derive.
std::string numeric_inerter_chain(int n) {
  std::string t = "network numeric_chain\nroad road\nspring tyre n1 road k = 200000\n";
  for (int i = 1; i <= n; ++i) {
    const std::string node = "n" + std::to_string(i);
    t += "mass M" + std::to_string(i) + " " + node + " " + std::to_string(100 + i) + "\n";
    if (i > 1) {
      const std::string prev = "n" + std::to_string(i - 1), tag = std::to_string(i);
      t += "spring k" + tag + " " + prev + " " + node + " k = 20000\n";
      t += "damper c" + tag + " " + prev + " " + node + " c = 1500\n";
      t += "inerter b" + tag + " " + prev + " " + node + " b = " + std::to_string(10 + i) + "\n";
    }
  }
  return t + "output top = acc(n" + std::to_string(n) + ")\n";
}

TEST(DeriveNotices, CoupledInertanceBlockIsAnnouncedUpFront) {
  const CapturedNotices notices;
  (void)derive_linear(parse_network(numeric_inerter_chain(6), "chain6.isd"));
  ASSERT_FALSE(notices.lines.empty());
  EXPECT_EQ(notices.lines.front(),
            "deriving 'numeric_chain' with a coupled inertance block of 6 nodes: this may take minutes");
}

TEST(DeriveNotices, SmallBlocksAreNotAnnounced) {
  const CapturedNotices notices;
  (void)derive_linear(parse_network(numeric_inerter_chain(5), "chain5.isd"));
  EXPECT_TRUE(notices.lines.empty()) << notices.lines.front();
}

TEST(DeriveNotices, HeartbeatReportsTheStepAndTheTime) {
  CapturedNotices notices;
  {
    detail::Heartbeat beat("deriving 'x'", std::chrono::milliseconds(20));
    beat.step("the inertance block");
    std::this_thread::sleep_for(std::chrono::milliseconds(130));
  }
  const std::lock_guard<std::mutex> lock(notices.m);
  ASSERT_GE(notices.lines.size(), 2u);
  EXPECT_EQ(notices.lines[0], "still deriving 'x' (the inertance block, 0 s so far)");
  const size_t n = notices.lines.size();
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  EXPECT_EQ(notices.lines.size(), n) << "the heartbeat outlived its scope";
}

TEST(DeriveLimits, TooManyStatesAreRefusedBeforeTheSolve) {
  ::setenv("ISD_MAX_STATES", "9", 1);
  try {
    (void)derive_linear(parse_network(numeric_inerter_chain(5), "chain5.isd"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "chain5.isd:1:1: error: the model of 'numeric_chain' would have 10 states, more than the limit of 9; "
              "set ISD_MAX_STATES to allow more");
  }
  ::unsetenv("ISD_MAX_STATES");
  EXPECT_EQ(derive_linear(parse_network(numeric_inerter_chain(5), "chain5.isd")).states.size(), 10u);
}

}  // namespace
}  // namespace isd::synth::test

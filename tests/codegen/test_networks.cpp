// Derived networks: the checked-in generated/ models and run-time compiled networks against GiNaC's
// own evaluation of the DerivedModel, and against the hand-written references.
#include "check.h"
#include "isd/codegen/emit.h"
#include "isd/codegen/emit_network.h"
#include "isd/codegen/loader.h"
#include "isd/generated/registry.h"
#include "isd/reference/reference.h"
#include "isd/synth/derive.h"
#include "isd/synth/network.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace isd::codegen::test {
namespace {

isd::synth::DerivedModel derive_text(const std::string& text, const std::string& file) {
  return isd::synth::derive(isd::synth::parse_network(text, file));
}

isd::Model compile(const isd::synth::DerivedModel& dm) { return compile_private(dm, "isd-codegen-networks"); }

class Shipped : public ::testing::TestWithParam<const char*> {};

TEST_P(Shipped, GeneratedAgreesWithGinacAndIsFresh) {
  const isd_model* gen = isd_generated_model(GetParam());
  ASSERT_NE(gen, nullptr) << "generated/ has no built-in " << GetParam() << " (run the regenerate target)";
  isd::synth::DerivedModel dm;
  const EmittedCode code = emit_network_file(resolve_network(GetParam()), {}, nullptr, &dm);
  check_against_ginac(dm, *gen, 21);
  // The built-in table is what the current emitter writes (else the loader would not use it).
  EXPECT_EQ(code.hash, gen->source_hash);
}

TEST_P(Shipped, GeneratedEqualsHandWrittenReference) {
  const isd_model* gen = isd_generated_model(GetParam());
  const isd_model* ref = isd_reference_model(GetParam());
  ASSERT_TRUE(gen != nullptr && ref != nullptr) << "no generated or reference model " << GetParam();
  ASSERT_EQ(gen->n_states, ref->n_states);
  ASSERT_EQ(gen->n_params, ref->n_params);
  ASSERT_EQ(gen->n_outputs, ref->n_outputs);
  for (int j = 0; j < gen->n_states; ++j) ASSERT_STREQ(gen->state_names[j], ref->state_names[j]);
  for (int i = 0; i < gen->n_params; ++i) ASSERT_STREQ(gen->param_names[i], ref->param_names[i]);
  const isd::synth::DerivedModel dm = derive_shipped(GetParam());
  std::mt19937_64 rng(31);
  for (int t = 0; t < 10; ++t) {
    const Point pt = random_point(dm, rng);
    std::vector<double> cg(static_cast<size_t>(std::max(gen->n_cache, 1))),
        cr(static_cast<size_t>(std::max(ref->n_cache, 1)));
    ASSERT_EQ(gen->prepare(pt.p.data(), cg.data()), 0);
    ASSERT_EQ(ref->prepare(pt.p.data(), cr.data()), 0);
    const size_t n = static_cast<size_t>(gen->n_states), ny = static_cast<size_t>(gen->n_outputs);
    std::vector<double> fg(n), fr(n), yg(ny), yr(ny), Jg(n * n), Jr(n * n);
    gen->rhs(cg.data(), pt.x.data(), pt.u.data(), fg.data());
    ref->rhs(cr.data(), pt.x.data(), pt.u.data(), fr.data());
    gen->outputs(cg.data(), pt.x.data(), pt.u.data(), yg.data());
    ref->outputs(cr.data(), pt.x.data(), pt.u.data(), yr.data());
    gen->jac_x(pt.p.data(), cg.data(), pt.x.data(), pt.u.data(), Jg.data());
    ref->jac_x(pt.p.data(), cr.data(), pt.x.data(), pt.u.data(), Jr.data());
    expect_close(fg, fr, 1e-12, "rhs generated vs reference");
    expect_close(yg, yr, 1e-12, "outputs generated vs reference");
    expect_close(Jg, Jr, 1e-12, "jac_x generated vs reference");
  }
}

INSTANTIATE_TEST_SUITE_P(Codegen, Shipped, ::testing::Values("passive", "parallel_isd", "series_isd"));

TEST(Shipped, SeriesIsdRefusesZeroInertanceWithTheSingularReason) {
  const isd::Model m = compile(derive_shipped("series_isd"));
  const int k = refusal(m.raw(), "b", 0.0);
  ASSERT_GT(k, 0);
  std::string why = m->reasons[k - 1];
  for (char& c : why) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  EXPECT_NE(why.find("singular"), std::string::npos) << m->reasons[k - 1];
  EXPECT_EQ(refusal(m.raw(), "b", 100.0), 0);
}

TEST(Shipped, SeriesIsdCompiledAgreesWithGinac) {
  const isd::synth::DerivedModel dm = derive_shipped("series_isd");
  check_against_ginac(dm, compile(dm).raw(), 22);
}

TEST(Shipped, PassiveCompiledAgreesWithGinac) {
  const isd::synth::DerivedModel dm = derive_shipped("passive");
  check_against_ginac(dm, compile(dm).raw(), 23);
}

// Two networks that do not ship: a Maxwell element (spring in series with the damper, a massless
// node with a first-order state) and a progressive cubic damper (nonlinear in v).
constexpr const char* kMaxwellCar = R"(network maxwell_car
param m1 = 320
param m2 = 45
param k2 = 190000
param k1 = 15000 [0, 30000]
param kd = 8000 [0, 50000]
param c  = 1500 [0, 3000]
mass body  sprung   m1
mass wheel unsprung m2
spring main  sprung   unsprung k = k1
spring relax sprung   mid      k = kd
damper damp  mid      unsprung c = c
spring tyre  unsprung road     k = k2
road road
output BA  = acc(sprung)
output SWS = disp(sprung) - disp(unsprung)
output DTL = force(tyre)
output FD  = force(damp)
)";

constexpr const char* kCubicDamper = R"(network cubic_damper
param m1 = 320
param m2 = 45
param k2 = 190000
param k1 = 17000 [0, 30000]
param c  = 1200 [0, 3000]
param c3 = 800
mass body  sprung   m1
mass wheel unsprung m2
spring  suspension sprung unsprung k = k1
damper  damper     sprung unsprung F = c*v + c3*v^3
spring  tyre       unsprung road     k = k2
road road
output BA   = acc(sprung)
output SWS  = disp(sprung) - disp(unsprung)
output DTL  = force(tyre)
output FDMP = force(damper)
)";

TEST(OtherNetworks, MaxwellCarAgreesWithGinac) {
  const isd::synth::DerivedModel dm = derive_text(kMaxwellCar, "maxwell_car.isd");
  check_against_ginac(dm, compile(dm).raw(), 24);
}

TEST(OtherNetworks, CubicDamperAgreesWithGinac) {
  const isd::synth::DerivedModel dm = derive_text(kCubicDamper, "cubic_damper.isd");
  ASSERT_TRUE(dm.nonlinear);
  check_against_ginac(dm, compile(dm).raw(), 25);
}

}  // namespace
}  // namespace isd::codegen::test

// Weighted outputs (`output NAME = EXPR weight = W`, docs/weightings.md) end to end: a bad weight is
// refused with its place and exit status 2 before anything is compiled, and the shipped comfort
// example's weighted output reaches `isd rms` and `isd hinf` (against `isd freq`'s dense samples)
// like any output.
#include "cli_fixture.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

using nlohmann::json;

namespace {

const std::string kExample = std::string(ISD_SOURCE_DIR) + "/examples/comfort/quarter_car_comfort.isd";

class WeightsCli : public isd::test::CliScratchSharedCache<WeightsCli> {
 protected:
  WeightsCli() : CliScratchSharedCache("weights-cli") {}
};

TEST_F(WeightsCli, UnknownWeightingIsRefusedWithItsPlace) {
  std::ifstream in(kExample);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("weight = Wk"), 11, "weight = Wd2");
  std::ofstream(dir_ / "bad.isd") << text;
  const auto r = isd("rms bad.isd");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.isd:21:35: error: unknown weighting 'Wd2' (expected one of Wk Wd Wb Wc We Wf Wj Wm, or "
                       "a rational expression in s) (did you mean 'Wd'?)"),
            std::string::npos)
      << r.err;
}

TEST_F(WeightsCli, TheComfortExampleThroughRmsAndHinf) {
  const json rms = isd::test::json_of(isd("rms " + kExample + " --json"));
  const double ba = rms["rms"]["BA"].get<double>(), baw = rms["rms"]["BAw"].get<double>();
  EXPECT_GT(baw / ba, 0.7);  // "the weighting moves BA by about a fifth"
  EXPECT_LT(baw / ba, 0.85);
  const json h = isd::test::json_of(isd("hinf " + kExample + " --json"));
  const double norm = h["hinf"]["BAw"].get<double>(), at = h["frequency_hz"]["BAw"].get<double>();
  // The exact norm bounds every sample of |G| from above and is reached near its peak frequency.
  const json f = isd::test::json_of(isd("freq " + kExample + " --from 8 --to 14 --points 2001 --json"));
  double peak = 0, peak_f = 0;
  const json& mag = f["magnitude"]["BAw"];
  for (size_t i = 0; i < mag.size(); ++i)
    if (mag[i].get<double>() > peak) peak = mag[i].get<double>(), peak_f = f["frequency_hz"][i].get<double>();
  EXPECT_GE(norm, peak * (1 - 1e-12));
  EXPECT_LT(norm, peak * (1 + 1e-5));
  EXPECT_NEAR(at, peak_f, 0.01);
}

}  // namespace

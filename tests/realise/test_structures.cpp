// The structure search's candidates: every series–parallel one-port within a budget, once each,
// their forms and admittances, and the merging of structures with the same admittance family.
#include "isd/realise/structures.h"

#include <gtest/gtest.h>

#include <set>

namespace {

using isd::realise::Budget;
using isd::realise::Structure;

std::set<std::string> texts(const std::vector<Structure>& v) {
  std::set<std::string> out;
  for (const Structure& s : v) out.insert(isd::realise::structure_text(s));
  return out;
}

TEST(Structures, TwoElementsAreEveryPairInSeriesAndInParallel) {
  const auto all = isd::realise::series_parallel_structures(Budget{2});
  // 3 single elements + 6 unordered pairs (with repetition) × {series, parallel}.
  EXPECT_EQ(all.size(), 15u);
  const auto t = texts(all);
  EXPECT_EQ(t.size(), all.size());  // no structure twice
  for (const char* s : {"k", "c", "b", "k ∥ k", "k — c", "c ∥ b", "c — b", "b — b"}) EXPECT_TRUE(t.count(s)) << s;
}

TEST(Structures, CountsGrowAsTheSeriesParallelNumbersWithThreeKinds) {
  // Exactly 3 kinds of leaf: reordering-distinct series–parallel networks of n labelled-by-kind
  // elements. Checked by an independent count: n = 3 from the multisets of parts by hand.
  //   series or parallel of 3 leaves: 10 multisets × 2 = 20;
  //   (leaf) ∘ (pair of the other composition): 3 leaves × 6 pairs × 2 = 36.
  const auto three = isd::realise::series_parallel_structures(Budget{3});
  EXPECT_EQ(three.size(), 15u + 56u);
  EXPECT_EQ(texts(three).size(), three.size());
}

TEST(Structures, BudgetsPerKindAreRespected) {
  Budget b{4};
  b.springs = 1;
  b.dampers = 1;
  b.inerters = 2;
  for (const Structure& s : isd::realise::series_parallel_structures(b)) {
    EXPECT_LE(s.count(Structure::Kind::Spring), 1);
    EXPECT_LE(s.count(Structure::Kind::Damper), 1);
    EXPECT_LE(s.count(Structure::Kind::Inerter), 2);
    EXPECT_LE(s.elements(), 4);
  }
}

TEST(Structures, AdmittanceOfTheSeriesIsdStrut) {
  const auto all = isd::realise::series_parallel_structures(Budget{3});
  const Structure* strut = nullptr;
  for (const Structure& s : all)
    if (isd::realise::structure_text(s) == "k ∥ (c — b)") strut = &s;
  ASSERT_NE(strut, nullptr);
  GiNaC::symbol s("s");
  std::vector<GiNaC::symbol> p;
  const GiNaC::ex y = isd::realise::structure_admittance(*strut, s, &p);
  ASSERT_EQ(p.size(), 3u);  // k1, c1, b1 in depth-first order
  EXPECT_EQ(p[0].get_name(), "k1");
  EXPECT_EQ(p[1].get_name(), "c1");
  EXPECT_EQ(p[2].get_name(), "b1");
  EXPECT_TRUE((y - (p[0] / s + p[2] * p[1] * s / (p[2] * s + p[1]))).normal().is_zero());
}

TEST(Structures, NetworkTextPlacesSeriesPartsOnInternalNodes) {
  const auto all = isd::realise::series_parallel_structures(Budget{3});
  for (const Structure& s : all) {
    if (isd::realise::structure_text(s) != "k ∥ (c — b)") continue;
    const std::string text = isd::realise::structure_network_text(s, "strut", {1e4, 2e3, 300});
    EXPECT_NE(text.find("port a b\n"), std::string::npos) << text;
    EXPECT_NE(text.find("spring k1 a b k = k1\n"), std::string::npos) << text;
    EXPECT_NE(text.find("damper c1 a n1 c = c1\n"), std::string::npos) << text;
    EXPECT_NE(text.find("inerter b1 n1 b b = b1\n"), std::string::npos) << text;
    EXPECT_NE(text.find("param b1 = 300\n"), std::string::npos) << text;
  }
}

TEST(Families, RedundantPairsMergeIntoTheSingleElement) {
  const auto all = isd::realise::series_parallel_structures(Budget{2});
  const auto d = isd::realise::distinct_by_admittance(all, 7);
  // k∥k, k—k, c∥c, c—c, b∥b, b—b are one element each; the six mixed pairs are new.
  EXPECT_EQ(texts(d.kept),
            (std::set<std::string>{"k", "c", "b", "k ∥ c", "k — c", "k ∥ b", "k — b", "c ∥ b", "c — b"}));
  for (size_t i = 0; i < all.size(); ++i) {
    const std::string t = isd::realise::structure_text(all[i]);
    if (t == "k ∥ k" || t == "k — k") {
      EXPECT_EQ(isd::realise::structure_text(all[d.merged_into[i]]), "k");
    }
  }
}

TEST(Families, ThreeElementsKeepOnlyGenuinelyNewFamilies) {
  const auto all = isd::realise::series_parallel_structures(Budget{3});
  const auto d = isd::realise::distinct_by_admittance(all, 7);
  const auto kept = texts(d.kept);
  // The layouts of the inerter literature are distinct families.
  for (const char* s : {"k ∥ c ∥ b", "k ∥ (c — b)", "b — (k ∥ c)", "k — c — b", "c — (k ∥ b)", "k — (c ∥ b)",
                        "c ∥ (k — b)", "b ∥ (k — c)"})
    EXPECT_TRUE(kept.count(s)) << s;
  EXPECT_EQ(d.kept.size(), 23u);  // of 71 (the rest listed in docs/search.md)
  // Redundant ones are not: a second spring in series or parallel with a spring adds nothing.
  for (const char* s : {"k ∥ k ∥ c", "c ∥ (k — k)", "k ∥ k ∥ k", "b — b — c"}) EXPECT_FALSE(kept.count(s)) << s;
  // Same seed, same answer; another seed, the same answer (the test is not a coin toss).
  EXPECT_EQ(texts(isd::realise::distinct_by_admittance(all, 7).kept), kept);
  EXPECT_EQ(texts(isd::realise::distinct_by_admittance(all, 12345).kept), kept);
}

}  // namespace

// Compound states: offsets come from the layout by name, and ⊞/⊟ act part by part.
#include "manifold/state.hpp"

#include <gtest/gtest.h>

#include "support/random_samples.hpp"

namespace rvs {
namespace {

TEST(StateLayout, OffsetsAndDimensionsFollowThePaper) {
  static_assert(HoverOneTargetLayout::kTangentDim == 8);
  static_assert(HoverTwoTargetsLayout::kTangentDim == 10);
  static_assert(AvoidLayout::kTangentDim == 16);
  static_assert(AvoidLayout::kAmbientDim == 18);
  static_assert(AvoidLayout::tangent(Part::kPObs) == 6);
  static_assert(AvoidLayout::tangent(Part::kG) == 12);
  static_assert(AvoidLayout::tangent(Part::kR) == 14);
  static_assert(AvoidLayout::ambient(Part::kR) == 15);
  static_assert(!HoverOneTargetLayout::has(Part::kR));
  using Filter = Append<HoverTwoTargetsLayout, Part::kBg, Part::kBa>::type;
  static_assert(Filter::kTangentDim == 16 && Filter::tangent(Part::kBa) == 13);
  EXPECT_STREQ(name_of(Part::kPObs), "p_obs");
}


TEST(ManifoldState, BoxplusBoxminusIdentities) {
  testing::Samples s(20);
  using L = AvoidLayout;
  for (int i = 0; i < 10000; ++i) {
    const auto x = testing::random_state<L>(s);
    const auto y = testing::random_state<L>(s);
    EXPECT_LT((y.boxplus(x.boxminus(y)).x - x.x).norm(), 1e-8);
    ManifoldState<L>::Tangent u = s.uniform_vector<L::kTangentDim>(-0.5, 0.5);
    EXPECT_LT((y.boxplus(u).boxminus(y) - u).norm(), 1e-9);
  }
}

TEST(ManifoldState, BoxminusJacobianIsBlockDiagonal) {
  testing::Samples s(21);
  using L = HoverTwoTargetsLayout;
  const auto y = testing::random_state<L>(s);
  const auto x = y.boxplus(s.uniform_vector<L::kTangentDim>(-0.3, 0.3));
  const auto J = x.boxminus_jacobian(y);
  EXPECT_TRUE((J.block<6, 6>(0, 0).isIdentity()));
  EXPECT_TRUE((J.block<6, 4>(0, 6).isZero()));
  EXPECT_TRUE((J.block<2, 2>(6, 6) - s2::boxminus_jacobian(x[Part::kG], y[Part::kG])).isZero());
}

}  // namespace
}  // namespace rvs

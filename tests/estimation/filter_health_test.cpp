// Divergence detection: each test of the monitor fires on its own evidence and not on a
// consistent filter's innovations.
#include "estimation/filter_health.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "support/random_samples.hpp"

namespace rvs {
namespace {

TEST(FilterHealth, AConsistentFilterIsNeverFlagged) {
  // NIS of a consistent 5-dimensional update is χ²(5): a sum of five squared unit normals.
  FilterHealth health;
  testing::Samples s(21);
  for (int k = 0; k < 20000; ++k) {
    const double nis = s.normal_vector<5>().squaredNorm();
    const EkfStatus st = nis > 50.0 ? EkfStatus::kRejectedByGate : EkfStatus::kOk;
    ASSERT_EQ(health.observe_update(st, nis, 5), FilterFault::kNone) << k;
  }
  EXPECT_NEAR(health.mean_nis(), 1.0, 0.35);
  EXPECT_EQ(health.observe_state(true, 0.5), FilterFault::kNone);
}

TEST(FilterHealth, ConsecutiveGateRejectionsDeclareDivergence) {
  FilterHealth health;
  const int n = health.settings().max_gate_rejections;
  for (int k = 0; k < n - 1; ++k) ASSERT_EQ(health.observe_update(EkfStatus::kRejectedByGate, 400.0, 5), FilterFault::kNone);
  // One accepted update in between starts the count again.
  EXPECT_EQ(health.observe_update(EkfStatus::kOk, 3.0, 5), FilterFault::kNone);
  EXPECT_EQ(health.consecutive_rejections(), 0);
  for (int k = 0; k < n - 1; ++k) ASSERT_EQ(health.observe_update(EkfStatus::kRejectedByGate, 400.0, 5), FilterFault::kNone);
  // Frames without a usable measurement neither count nor reset.
  EXPECT_EQ(health.observe_update(EkfStatus::kNoMeasurement, 0.0, 0), FilterFault::kNone);
  EXPECT_EQ(health.observe_update(EkfStatus::kRejectedByGate, 400.0, 5), FilterFault::kGateRejections);
}

TEST(FilterHealth, InnovationsConsistentlyNearTheGateAreInconsistent) {
  FilterHealth health;
  const int window = health.settings().nis_window;
  // NIS / dof = 9 on every update: each one passes the gate (45 < 50), the window does not.
  for (int k = 0; k < window - 1; ++k) ASSERT_EQ(health.observe_update(EkfStatus::kOk, 45.0, 5), FilterFault::kNone) << k;
  EXPECT_EQ(health.observe_update(EkfStatus::kOk, 45.0, 5), FilterFault::kInconsistent);
  health.reset();
  EXPECT_EQ(health.mean_nis(), 0.0);
  // Half the window at 9 and half at 1: a mean of 5, below the bound.
  for (int k = 0; k < window; ++k) ASSERT_EQ(health.observe_update(EkfStatus::kOk, k % 2 ? 45.0 : 5.0, 5), FilterFault::kNone);
}

TEST(FilterHealth, NonFiniteOrExplodedCovarianceIsDivergence) {
  const FilterHealth health;
  EXPECT_EQ(health.observe_state(false, 1.0), FilterFault::kNonFinite);
  EXPECT_EQ(health.observe_state(true, std::numeric_limits<double>::quiet_NaN()), FilterFault::kNonFinite);
  EXPECT_EQ(health.observe_state(true, 2e3), FilterFault::kCovarianceExploded);
  EXPECT_EQ(health.observe_state(true, 10.0), FilterFault::kNone);
}

TEST(FilterHealth, ImpossibleSettingsAreNamed) {
  FilterHealthSettings s;
  EXPECT_TRUE(s.validate().empty());
  s.nis_window = FilterHealth::kMaxWindow + 1;
  EXPECT_NE(s.validate().find("nis_window"), std::string::npos);
  s = {};
  s.max_mean_nis = 0.5;
  EXPECT_NE(s.validate().find("max_mean_nis"), std::string::npos);
}

}  // namespace
}  // namespace rvs

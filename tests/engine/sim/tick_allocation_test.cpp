// The tick as a whole allocates nothing once the run is under way: every stage and observer
// reserves at world assembly (the components have zero-allocation tests of their own). The camera
// run's claim is in known_failing_test.cpp: the onboard blob detection allocates.
#include <gtest/gtest.h>

#include "quiet_second.hpp"

namespace rvs::engine {
namespace {

TEST(TickAllocation, AnOracleRunAllocatesNothingPerTick) {
  EXPECT_EQ(quiet::allocations_in_a_quiet_second(PerceptionMode::kOracle), 0u);
}

}  // namespace
}  // namespace rvs::engine

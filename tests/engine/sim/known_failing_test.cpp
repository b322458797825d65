// Claims rvs makes of itself and does not meet yet (label known-failing; tools/test leaves the
// label out, `tools/test -L known-failing` runs them). Each says what was measured instead.
#include <gtest/gtest.h>

#include <cstdio>

#include "dodge_stats.hpp"
#include "quiet_second.hpp"

namespace rvs::engine {
namespace {

// Five of six seeds of episode 1 without contact. Measured 4 of 6 since a contact in the physics
// (Bullet touching the ball from a few millimetres away, its convex hulls being fuller than the
// mesh) counts as a collision: the dodges are millimetre misses.
TEST(KnownFailing, AvoidanceDodgesBallsThrownAt7_4MetresPerSecond) {
  const dodge::DodgeStats avoid = dodge::fly_seeds(Task::kAvoid);
  std::printf("avoid over 6 seeds: %d without contact, %d stayed airborne, worst clearance %.3f m\n", avoid.no_contact,
              avoid.airborne, avoid.worst_clearance);
  EXPECT_GE(avoid.no_contact, 5);
  EXPECT_GE(avoid.airborne, 5);
}

// Nothing allocated per tick with the camera either. Measured about 1,200 allocations a second,
// all in the onboard blob detection (cv::SimpleBlobDetector::detect, some 30 a frame; heaptrack).
TEST(KnownFailing, ACameraRunAllocatesNothingPerTick) {
  EXPECT_EQ(quiet::allocations_in_a_quiet_second(PerceptionMode::kCamera), 0u);
}

}  // namespace
}  // namespace rvs::engine

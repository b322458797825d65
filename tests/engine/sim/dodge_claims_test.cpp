// What rvs claims of its own dodge, over the six seeds of dodge_stats.hpp. Label known-failing:
// the claim does not hold since a contact in the physics (Bullet touching the ball from a few
// millimetres away, its convex hulls being fuller than the mesh) counts as a collision; the README
// says what was measured. tools/test leaves the label out; `tools/test -L known-failing` runs it.
#include <gtest/gtest.h>

#include <cstdio>

#include "dodge_stats.hpp"

namespace rvs::engine {
namespace {

TEST(DodgeClaims, AvoidanceDodgesBallsThrownAt7_4MetresPerSecond) {
  const dodge::DodgeStats avoid = dodge::fly_seeds(Task::kAvoid);
  std::printf("avoid over 6 seeds: %d without contact, %d stayed airborne, worst clearance %.3f m\n", avoid.no_contact,
              avoid.airborne, avoid.worst_clearance);
  EXPECT_GE(avoid.no_contact, 5);
  EXPECT_GE(avoid.airborne, 5);
}

}  // namespace
}  // namespace rvs::engine

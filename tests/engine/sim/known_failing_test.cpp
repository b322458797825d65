// Claims rvs makes of itself and does not meet yet (label known-failing; tools/test leaves the
// label out, `tools/test -L known-failing` runs them). Each says what was measured instead.
#include <gtest/gtest.h>

#include "quiet_second.hpp"

namespace rvs::engine {
namespace {

// Nothing allocated per tick with the camera either. Measured about 1,200 allocations a second,
// all in the onboard blob detection (cv::SimpleBlobDetector::detect, some 30 a frame; heaptrack).
TEST(KnownFailing, ACameraRunAllocatesNothingPerTick) {
  EXPECT_EQ(quiet::allocations_in_a_quiet_second(PerceptionMode::kCamera), 0u);
}

}  // namespace
}  // namespace rvs::engine

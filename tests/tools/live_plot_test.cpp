// The operator window's live plots: the ring of samples and the axis that grows with them.
#include "live_plot.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace rvs::view {
namespace {

TEST(LivePlot, TheAxisGrowsToTheNextOneTwoFiveStepAboveTheData) {
  EXPECT_FLOAT_EQ(axis_top(0.2f, 1.f), 1.f) << "a calm hover keeps the floor";
  EXPECT_FLOAT_EQ(axis_top(1.3f, 1.f), 2.f);
  EXPECT_FLOAT_EQ(axis_top(2.0f, 1.f), 2.f);
  EXPECT_FLOAT_EQ(axis_top(3.1f, 1.f), 5.f) << "a 3 m error after a dodge is not clipped at 1 m";
  EXPECT_FLOAT_EQ(axis_top(7.f, 1.f), 10.f);
  EXPECT_FLOAT_EQ(axis_top(12.f, 3.f), 20.f);
  EXPECT_FLOAT_EQ(axis_top(std::numeric_limits<float>::quiet_NaN(), 3.f), 3.f);
}

TEST(LivePlot, TheRingKeepsTheLastSamplesAndItsLargestFiniteOne) {
  RingPlot plot;
  EXPECT_EQ(plot.largest(), 0.f);
  plot.add(0.5);
  plot.add(std::numeric_limits<double>::quiet_NaN());
  plot.add(4.0);
  EXPECT_EQ(plot.largest(), 4.f);
  for (int i = 0; i < kPlotSamples; ++i) plot.add(0.1);
  EXPECT_FLOAT_EQ(plot.largest(), 0.1f) << "the 4 m sample has left the 10 s window";
  EXPECT_FLOAT_EQ(plot.last(), 0.1f);
  EXPECT_EQ(plot.count, kPlotSamples);
}

}  // namespace
}  // namespace rvs::view

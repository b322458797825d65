// The operator window's live plots: the ring of samples, the axes (1-2-5 values with units,
// seconds of simulated time), the marks of events and collisions, and the numbers' texts.
#include "live_plot.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "support/allocation_counter.hpp"

namespace rvs::view {
namespace {

std::string labels(const AxisTicks& ticks) {
  std::string out;
  for (int i = 0; i < ticks.count; ++i) out += std::string(i ? " | " : "") + ticks.items[i].label.c_str();
  return out;
}

TEST(LivePlot, TheAxisGrowsToTheNextOneTwoFiveStepAboveTheData) {
  EXPECT_FLOAT_EQ(axis_top(0.2f, 1.f), 1.f) << "a calm hover keeps the floor";
  EXPECT_FLOAT_EQ(axis_top(1.3f, 1.f), 2.f);
  EXPECT_FLOAT_EQ(axis_top(2.0f, 1.f), 2.f);
  EXPECT_FLOAT_EQ(axis_top(3.1f, 1.f), 5.f) << "a 3 m error after a dodge is not clipped at 1 m";
  EXPECT_FLOAT_EQ(axis_top(7.f, 1.f), 10.f);
  EXPECT_FLOAT_EQ(axis_top(12.f, 3.f), 20.f);
  EXPECT_FLOAT_EQ(axis_top(std::numeric_limits<float>::quiet_NaN(), 3.f), 3.f);
}

TEST(LivePlot, TheRingKeepsTheLastSamplesWithTheirTimesAndItsLargestFiniteOne) {
  RingPlot plot;
  EXPECT_EQ(plot.largest(), 0.f);
  plot.add(0.01, 0.5);
  plot.add(0.02, std::numeric_limits<double>::quiet_NaN());
  plot.add(0.03, 4.0);
  EXPECT_EQ(plot.largest(), 4.f);
  EXPECT_FLOAT_EQ(plot.at(0), 0.5f) << "oldest first";
  EXPECT_DOUBLE_EQ(plot.time_at(0), 0.01);
  for (int i = 0; i < kPlotSamples; ++i) plot.add(0.04 + i * kPlotSampleDt, 0.1 + (i == kPlotSamples - 1));
  EXPECT_FLOAT_EQ(plot.largest(), 1.1f) << "the 4 m sample has left the 10 s window";
  EXPECT_FLOAT_EQ(plot.last(), 1.1f);
  EXPECT_FLOAT_EQ(plot.at(0), 0.1f);
  EXPECT_NEAR(plot.time_at(0), 0.04, 1e-9) << "the oldest held sample's time, once the ring has wrapped";
  EXPECT_NEAR(plot.time_at(kPlotSamples - 1), 0.04 + (kPlotSamples - 1) * kPlotSampleDt, 1e-9);
  EXPECT_EQ(plot.count, kPlotSamples);
}

TEST(LivePlot, ValueTicksSplitTheAxisInOneTwoFiveStepsWithUnits) {
  EXPECT_EQ(labels(value_ticks(1.0, "m")), "0.0 m | 0.2 m | 0.4 m | 0.6 m | 0.8 m | 1.0 m");
  EXPECT_EQ(labels(value_ticks(2.0, "m")), "0.0 m | 0.5 m | 1.0 m | 1.5 m | 2.0 m");
  EXPECT_EQ(labels(value_ticks(3.0, "m")), "0 m | 1 m | 2 m | 3 m") << "the clearance axis' floor is no 1-2-5 value";
  EXPECT_EQ(labels(value_ticks(50.0, "m")), "0 m | 10 m | 20 m | 30 m | 40 m | 50 m");
  EXPECT_EQ(labels(value_ticks(0.05, "m")), "0.00 m | 0.01 m | 0.02 m | 0.03 m | 0.04 m | 0.05 m");
  const AxisTicks two = value_ticks(2.0, "m");
  EXPECT_DOUBLE_EQ(two.items[0].fraction, 0.0);
  EXPECT_DOUBLE_EQ(two.items[1].fraction, 0.25);
  EXPECT_DOUBLE_EQ(two.items[4].fraction, 1.0) << "the top tick sits at the plot's top edge";
  EXPECT_EQ(value_ticks(0.0, "m").count, 0);
}

TEST(LivePlot, TheTimeAxisShowsTheLastTenSecondsInWholeSecondsOfSimulatedTime) {
  const TimeWindow young = time_window(3.2);
  EXPECT_DOUBLE_EQ(young.start, 0.0) << "a run younger than the window fills it from the left";
  EXPECT_DOUBLE_EQ(young.end, kPlotSpan);
  EXPECT_EQ(labels(time_ticks(young)), "0 s | 1 s | 2 s | 3 s | 4 s | 5 s | 6 s | 7 s | 8 s | 9 s | 10 s");
  const TimeWindow old = time_window(12.5);
  EXPECT_DOUBLE_EQ(old.start, 2.5);
  EXPECT_DOUBLE_EQ(old.end, 12.5) << "then it scrolls: now at the right edge";
  const AxisTicks ticks = time_ticks(old);
  EXPECT_EQ(labels(ticks), "3 s | 4 s | 5 s | 6 s | 7 s | 8 s | 9 s | 10 s | 11 s | 12 s");
  EXPECT_DOUBLE_EQ(ticks.items[0].fraction, 0.05);
  EXPECT_DOUBLE_EQ(window_fraction(12.5, old), 1.0);
  EXPECT_DOUBLE_EQ(window_fraction(7.5, old), 0.5);
  EXPECT_LT(window_fraction(2.0, old), 0.0) << "before the window";
}

engine::EventRecord event(const char* kind, double t, double t_end) {
  engine::EventRecord e;
  e.kind = kind;
  e.t = t;
  e.t_end = t_end;
  return e;
}

TEST(LivePlot, MarksAreThrowsPushesAndCollisionsInsideTheWindow) {
  const std::vector<engine::EventRecord> events = {
      event("throw", 1.0, 1.0),   // scrolled out of the window
      event("push", 4.0, 4.1),    // a held key: three chunks, one band
      event("push", 4.1, 4.2), event("push", 4.2, 4.3),
      event("throw", 5.0, 5.0),   // the script's
      event("push", 6.0, 7.5),    // another push, after a gap
      event("spin", 8.0, 8.0),
  };
  engine::CollisionRecord hit;
  hit.t = 5.6;
  const TimeWindow w = time_window(12.0);  // 2 … 12 s
  PlotMarks marks;
  collect_marks(events, {hit}, w, &marks);
  ASSERT_EQ(marks.count, 5);
  EXPECT_EQ(marks.items[0].kind, MarkKind::kCollision);
  EXPECT_DOUBLE_EQ(marks.items[0].t, 5.6);
  EXPECT_EQ(marks.items[1].kind, MarkKind::kOther);
  EXPECT_EQ(marks.items[2].kind, MarkKind::kPush);
  EXPECT_DOUBLE_EQ(marks.items[2].t, 6.0);
  EXPECT_DOUBLE_EQ(marks.items[2].t_end, 7.5);
  EXPECT_EQ(marks.items[3].kind, MarkKind::kThrow);
  EXPECT_DOUBLE_EQ(marks.items[3].t, 5.0);
  EXPECT_EQ(marks.items[4].kind, MarkKind::kPush);
  EXPECT_DOUBLE_EQ(marks.items[4].t, 4.0) << "back-to-back chunks joined";
  EXPECT_DOUBLE_EQ(marks.items[4].t_end, 4.3);
}

TEST(LivePlot, MarksKeepTheNewestWhenMoreHappenThanFit) {
  std::vector<engine::EventRecord> events;
  for (int i = 0; i < 3 * kMaxMarks; ++i) events.push_back(event("throw", 0.1 * i, 0.1 * i));
  PlotMarks marks;
  collect_marks(events, {}, time_window(events.back().t), &marks);
  ASSERT_EQ(marks.count, kMaxMarks);
  EXPECT_DOUBLE_EQ(marks.items[0].t, events.back().t);
}

TEST(LivePlot, LengthsReadInThreeSignificantDigitsAndMillimetresBelowAMetre) {
  EXPECT_STREQ(format_length(-0.00304334).c_str(), "-3.04 mm");
  EXPECT_STREQ(format_length(0.41234).c_str(), "412 mm");
  EXPECT_STREQ(format_length(0.0361).c_str(), "36.1 mm");
  EXPECT_STREQ(format_length(1.76543).c_str(), "1.77 m");
  EXPECT_STREQ(format_length(12.34).c_str(), "12.3 m");
  EXPECT_STREQ(format_length(0.99996).c_str(), "1.00 m") << "rounded before the unit is chosen";
  EXPECT_STREQ(format_length(0.0).c_str(), "0 mm");
  EXPECT_STREQ(format_length(std::numeric_limits<double>::infinity()).c_str(), "none");
}

// The window calls these every frame, for the whole session: they must not touch the heap.
TEST(LivePlot, AFramesAxesMarksAndNumbersAllocateNothing) {
  std::vector<engine::EventRecord> events;
  for (int i = 0; i < 200; ++i) events.push_back(event(i % 3 ? "push" : "throw", 0.1 * i, 0.1 * i + 0.1));
  std::vector<engine::CollisionRecord> collisions(3);
  RingPlot ring;
  PlotMarks marks;
  const rvs::testing::AllocationScope scope;
  std::size_t characters = 0;
  for (int frame = 0; frame < 100; ++frame) {
    ring.add(0.01 * frame, 0.5);
    const TimeWindow w = time_window(12.0 + 0.01 * frame);
    collect_marks(events, collisions, w, &marks);
    const AxisTicks values = value_ticks(axis_top(ring.largest(), 1.f), "m"), times = time_ticks(w);
    characters += std::char_traits<char>::length(values.items[1].label.c_str()) +
                  std::char_traits<char>::length(times.items[1].label.c_str()) +
                  std::char_traits<char>::length(format_length(ring.last()).c_str());
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(characters, 0u);
}

}  // namespace
}  // namespace rvs::view

// Rate PID in isolation: feed-forward, no derivative kick, anti-windup.
#include "engine/vehicle/rate_controller.hpp"

#include <gtest/gtest.h>

namespace rvs::engine {
namespace {

TEST(RateController, ZeroErrorAtRestDemandsNothing) {
  const QuadrotorParams params;
  RateController rc(params.rate, params.inertia);
  for (int n = 0; n < 10; ++n)
    EXPECT_EQ(rc.update(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1e-3), Eigen::Vector3d::Zero());
}

TEST(RateController, SteadySpinFeedsForwardTheGyroscopicTorque) {
  const QuadrotorParams params;
  RateController rc(params.rate, params.inertia);
  const Eigen::Vector3d w(1.0, 2.0, 3.0);
  Eigen::Vector3d tau;
  for (int n = 0; n < 10; ++n) tau = rc.update(w, w, 1e-3);
  EXPECT_LT((tau - w.cross(params.inertia * w)).norm(), 1e-12);
}

TEST(RateController, ProportionalActionAndNoDerivativeKickOnASetpointStep) {
  const QuadrotorParams params;
  RateController rc(params.rate, params.inertia);
  rc.update(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1e-3);
  const Eigen::Vector3d tau = rc.update(Eigen::Vector3d(2.0, 0.0, 0.0), Eigen::Vector3d::Zero(), 1e-3);
  const double expected = params.inertia(0, 0) * (params.rate.kp.x() * 2.0 + params.rate.ki.x() * 2.0 * 1e-3);
  EXPECT_NEAR(tau.x(), expected, 1e-12);
  EXPECT_EQ(rc.rate_derivative(), Eigen::Vector3d::Zero());
}

TEST(RateController, IntegratorIsBoundedAndStopsWhenSaturated) {
  const QuadrotorParams params;
  RateController rc(params.rate, params.inertia);
  for (int n = 0; n < 100000; ++n) rc.update(Eigen::Vector3d(5, -5, 5), Eigen::Vector3d::Zero(), 1e-3);
  EXPECT_NEAR(rc.integral_term().x(), params.rate.integral_limit.x(), 1e-12);
  EXPECT_NEAR(rc.integral_term().y(), -params.rate.integral_limit.y(), 1e-12);

  rc.reset();
  for (int n = 0; n < 100; ++n)
    rc.update(Eigen::Vector3d(1, 0, 1), Eigen::Vector3d::Zero(), 1e-3, {true, false, true});
  EXPECT_EQ(rc.integral_term().x(), 0.0);
  EXPECT_EQ(rc.integral_term().z(), 0.0);
  // It may still unwind while saturated.
  for (int n = 0; n < 100; ++n) rc.update(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero(), 1e-3);
  const double wound = rc.integral_term().x();
  rc.update(Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d::Zero(), 1e-3, {true, true, true});
  EXPECT_LT(rc.integral_term().x(), wound);
}

}  // namespace
}  // namespace rvs::engine

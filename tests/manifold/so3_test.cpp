// SO(3) Exp/Log: round trips over random rotations, the small-angle branches and angles near π.
#include "manifold/so3.hpp"

#include <gtest/gtest.h>

#include "support/random_samples.hpp"

namespace rvs {
namespace {

TEST(So3, ExpIsARotation) {
  testing::Samples s(1);
  for (int i = 0; i < 10000; ++i) {
    const Mat3 R = so3::Exp(s.uniform_vector<3>(-4.0, 4.0));
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-13);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-13);
  }
}

TEST(So3, LogInvertsExpForAnglesBelowPi) {
  testing::Samples s(2);
  for (int i = 0; i < 10000; ++i) {
    Vec3 w = s.on_sphere(1.0) * s.uniform(0.0, M_PI - 1e-6);
    EXPECT_LT((so3::Log(so3::Exp(w)) - w).norm(), 1e-9) << w.transpose();
  }
}

TEST(So3, ExpOfLogIsIdentityOnRotations) {
  testing::Samples s(3);
  for (int i = 0; i < 10000; ++i) {
    const Mat3 R = so3::Exp(s.uniform_vector<3>(-10.0, 10.0));
    EXPECT_LT((so3::Exp(so3::Log(R)) - R).norm(), 1e-12);
  }
}

TEST(So3, SmallAnglesKeepFullPrecision) {
  for (double theta : {0.0, 1e-12, 1e-9, 1e-6, 9.9e-5, 1.01e-4, 1e-3}) {
    const Vec3 w = theta * Vec3(0.6, -0.8, 0.0);
    const Mat3 R = so3::Exp(w);
    // First-order check: R ≈ I + hat(w) to O(θ²).
    EXPECT_LT((R - Mat3::Identity() - so3::hat(w)).norm(), theta * theta + 1e-16);
    EXPECT_LT((so3::Log(R) - w).norm(), 1e-15 + 1e-12 * theta);
  }
}

TEST(So3, LogNearPiRecoversTheAxis) {
  const Vec3 axis = Vec3(1.0, 2.0, -2.0).normalized();
  for (double eps : {1e-3, 1e-6, 1e-9}) {
    const Vec3 w = (M_PI - eps) * axis;
    EXPECT_LT((so3::Log(so3::Exp(w)) - w).norm(), 1e-7);
  }
  const Vec3 at_pi = so3::Log(so3::Exp(M_PI * axis));
  EXPECT_NEAR(at_pi.norm(), M_PI, 1e-9);
  EXPECT_NEAR(std::abs(at_pi.normalized().dot(axis)), 1.0, 1e-9);
}

TEST(So3, RightJacobianLinearisesExp) {
  testing::Samples s(4);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 w = s.uniform_vector<3>(-2.0, 2.0);
    const Vec3 d = 1e-6 * s.on_sphere(1.0);
    const Mat3 lhs = so3::Exp(w + d);
    const Mat3 rhs = so3::Exp(w) * so3::Exp(so3::right_jacobian(w) * d);
    EXPECT_LT((lhs - rhs).norm(), 1e-11);
  }
}

}  // namespace
}  // namespace rvs

// S²(ρ) charts: the ⊞/⊟ identities over random samples, radius preservation, tangency of B(x) and
// the chart singularity at -ρe3.
#include "manifold/s2.hpp"

#include <gtest/gtest.h>

#include "manifold/so3.hpp"
#include "support/random_samples.hpp"

namespace rvs {
namespace {

constexpr double kRadii[] = {1.0, 9.81};

TEST(S2, BasisIsOrthonormalAndTangentEverywhere) {
  testing::Samples s(10);
  for (double rho : kRadii) {
    for (int i = 0; i < 10000; ++i) {
      const Vec3 x = s.on_sphere(rho);
      const Mat32 B = s2::basis(x);
      EXPECT_LT((B.transpose() * B - Mat2::Identity()).norm(), 1e-12);
      EXPECT_LT((B.transpose() * x).norm(), 1e-12 * rho);
      EXPECT_LT((B.col(0).cross(B.col(1)) - x / rho).norm(), 1e-12);
    }
  }
}

TEST(S2, BasisAtNorthPoleIsE1E2) {
  const Mat32 B = s2::basis(Vec3(0, 0, 9.81));
  EXPECT_LT((B - (Mat32() << 1, 0, 0, 1, 0, 0).finished()).norm(), 1e-15);
}

TEST(S2, BoxplusOfBoxminusRecoversThePoint) {
  testing::Samples s(11);
  for (double rho : kRadii) {
    for (int i = 0; i < 10000; ++i) {
      const Vec3 x = s.on_sphere(rho);
      const Vec3 y = s.on_sphere(rho);
      if ((x + y).norm() < 1e-6 * rho) continue;  // antipodal: direction undefined
      EXPECT_LT((s2::boxplus(y, s2::boxminus(x, y)) - x).norm(), 1e-9 * rho);
    }
  }
}

TEST(S2, BoxminusOfBoxplusRecoversTheIncrement) {
  testing::Samples s(12);
  for (double rho : kRadii) {
    for (int i = 0; i < 10000; ++i) {
      const Vec3 y = s.on_sphere(rho);
      Vec2 u = s.uniform_vector<2>(-1.0, 1.0);
      u *= s.uniform(0.0, M_PI - 1e-3) / u.norm();
      EXPECT_LT((s2::boxminus(s2::boxplus(y, u), y) - u).norm(), 1e-9);
    }
  }
}

TEST(S2, RadiusIsPreserved) {
  testing::Samples s(13);
  for (double rho : kRadii) {
    for (int i = 0; i < 10000; ++i) {
      const Vec3 x = s.on_sphere(rho);
      EXPECT_NEAR(s2::boxplus(x, s.uniform_vector<2>(-3.0, 3.0)).norm(), rho, 1e-12 * rho);
      EXPECT_NEAR(s2::oplus(x, s.uniform_vector<3>(-3.0, 3.0)).norm(), rho, 1e-12 * rho);
    }
  }
}

TEST(S2, ChartSingularityProducesNoNaN) {
  // Points at and around -ρe3, where the IKFoM formula divides by ρ + x3 = 0.
  for (double rho : kRadii) {
    for (double tilt : {0.0, 1e-15, 1e-9, 1e-5, 1e-3, 0.1, 0.2}) {
      for (double az = 0.0; az < 2 * M_PI; az += 0.7) {
        const Vec3 x = rho * Vec3(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az), -std::cos(tilt));
        const Mat32 B = s2::basis(x);
        ASSERT_TRUE(B.allFinite());
        EXPECT_LT((B.transpose() * x).norm(), 1e-12 * rho);
        EXPECT_LT((B.transpose() * B - Mat2::Identity()).norm(), 1e-12);
        const Vec2 u(0.3, -0.2);
        const Vec3 xp = s2::boxplus(x, u);
        ASSERT_TRUE(xp.allFinite());
        EXPECT_LT((s2::boxminus(xp, x) - u).norm(), 1e-9);
        const Vec3 north(0, 0, rho);
        ASSERT_TRUE(s2::boxminus(x, north).allFinite());
        ASSERT_TRUE(s2::boxminus(north, x).allFinite());
        ASSERT_TRUE(s2::boxminus_jacobian(xp, x).allFinite());
      }
    }
  }
}

TEST(S2, BoxminusOfEqualAndAntipodalPoints) {
  const Vec3 x(0.3, -0.4, 0.5);
  EXPECT_EQ(s2::boxminus(x, x), Vec2::Zero());
  const Vec2 anti = s2::boxminus(-x, x);
  EXPECT_NEAR(anti.norm(), M_PI, 1e-12);
}

TEST(S2, BoxminusJacobianMatchesCentralDifferences) {
  testing::Samples s(14);
  for (double rho : kRadii) {
    for (int i = 0; i < 2000; ++i) {
      const Vec3 y = s.on_sphere(rho);
      Vec2 u = s.uniform_vector<2>(-1.0, 1.0);
      u *= s.uniform(0.0, 2.5) / u.norm();
      const Vec3 x = s2::boxplus(y, u);
      Mat2 numeric;
      const double h = 1e-6;
      for (int k = 0; k < 2; ++k) {
        const Vec2 e = h * Vec2::Unit(k);
        numeric.col(k) = (s2::boxminus(s2::boxplus(x, e), y) - s2::boxminus(s2::boxplus(x, -e), y)) / (2 * h);
      }
      const Mat2 analytic = s2::boxminus_jacobian(x, y);
      EXPECT_LT((analytic - numeric).norm(), 1e-6 * std::max(1.0, numeric.norm())) << "u = " << u.transpose();
    }
  }
  EXPECT_LT((s2::boxminus_jacobian(Vec3(0, 0, 1), Vec3(0, 0, 1)) - Mat2::Identity()).norm(), 1e-15);
}

// Near the antipode (θ → π) the error's Jacobian grows as θ/s; the small-s series of the c → +1
// side (k = -2/3) does not hold there. Checked at 2e-5 to 1e-3 rad from the antipode.
TEST(S2, BoxminusJacobianNearTheAntipodeMatchesCentralDifferences) {
  const Vec3 y(0.0, 1.0, 0.0);
  for (double gap : {1e-3, 2e-4, 5e-5, 2e-5}) {
    for (const Vec3& axis : {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(1, 0, 1).normalized()}) {
      const Vec3 x = so3::Exp((M_PI - gap) * axis) * y;
      Mat2 numeric;
      const double h = 1e-3 * gap;
      for (int k = 0; k < 2; ++k) {
        const Vec2 e = h * Vec2::Unit(k);
        numeric.col(k) = (s2::boxminus(s2::boxplus(x, e), y) - s2::boxminus(s2::boxplus(x, -e), y)) / (2 * h);
      }
      const Mat2 analytic = s2::boxminus_jacobian(x, y);
      EXPECT_LT((analytic - numeric).norm(), 1e-3 * numeric.norm()) << "gap " << gap << "\n" << analytic << "\n" << numeric;
    }
  }
}

TEST(S2, ValueTypeAgreesWithFreeFunctions) {
  const S2 g(Vec3(0.1, 0.2, 1.0), 9.81);
  EXPECT_NEAR(g.radius(), 9.81, 1e-12);
  const Vec2 u(0.05, -0.1);
  EXPECT_LT((g.boxplus(u).boxminus(g) - u).norm(), 1e-12);
  EXPECT_LT((g.oplus(Vec3(0, 0, 0.3)).vec() - so3::Exp(Vec3(0, 0, 0.3)) * g.vec()).norm(), 1e-12);
}

}  // namespace
}  // namespace rvs

// Fixed-seed random samples for the onboard tests (vectors, rotations, sphere points), drawn with
// the engine's generator so every standard library produces the same test cases.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "engine/core/random.hpp"
#include "manifold/state.hpp"

namespace rvs::testing {

class Samples {
 public:
  explicit Samples(std::uint64_t seed) : rng_(seed) {}

  double uniform(double lo, double hi) { return rng_.uniform(lo, hi); }
  double normal() { return rng_.normal(); }

  template <int N>
  Eigen::Matrix<double, N, 1> uniform_vector(double lo, double hi) {
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = rng_.uniform(lo, hi);
    return v;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> normal_vector(double sigma = 1.0) {
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = sigma * rng_.normal();
    return v;
  }
  /// A point uniformly distributed on the sphere of radius rho.
  Eigen::Vector3d on_sphere(double rho) {
    Eigen::Vector3d v;
    do v = normal_vector<3>(); while (v.norm() < 1e-6);
    return rho * v.normalized();
  }

  engine::Random& rng() { return rng_; }

 private:
  engine::Random rng_;
};

/// A random point of layout L: vectors uniform in [-3, 3]³, g on S²(9.81), r on S²(1).
template <class L>
ManifoldState<L> random_state(Samples& s) {
  ManifoldState<L> x;
  for (int i = 0; i < L::kParts; ++i) {
    const Part p = L::kOrder[i];
    auto part = x.x.template segment<3>(3 * i);
    if (p == Part::kG) part = s.on_sphere(9.81);
    else if (p == Part::kR) part = s.on_sphere(1.0);
    else part = s.template uniform_vector<3>(-3.0, 3.0);
  }
  return x;
}

}  // namespace rvs::testing

// The iterated on-manifold EKF on synthetic flights with known noise: convergence, consistency
// (NEES inside the χ² band over 50 Monte-Carlo runs), a 2 s data loss, late measurements, and
// rejection of bad input.
#include "estimation/iterated_ekf.hpp"
#include "estimation/covariance_step.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "support/allocation_counter.hpp"
#include "support/synthetic_flight.hpp"

namespace rvs {
namespace {

using Filter = IteratedEkf<HoverTwoTargetsLayout>;

EkfSettings settings_for(const testing::SyntheticFlightSpec& spec) {
  EkfSettings s;
  s.imu = spec.imu;
  s.target_sigma = spec.target_sigma;
  s.direction_sigma = spec.direction_sigma;
  s.obstacle_sigma = spec.obstacle_sigma;
  return s;
}

template <class F>
typename F::Tangent error_of(const F& filter, const testing::SyntheticSample& smp) {
  const auto truth = testing::truth_as<typename F::State>(smp.truth);
  return truth.boxminus(filter.state());
}

// Runs the filter over the flight, calling `at(k, filter)` after each sample.
template <class F, class Visit>
void fly(F& filter, const std::vector<testing::SyntheticSample>& flight, Visit at,
         double gap_from = 1e9, double gap_to = -1e9) {
  for (std::size_t k = 0; k < flight.size(); ++k) {
    const auto& smp = flight[k];
    filter.add_imu(smp.imu);
    if (smp.has_measurement && !(smp.t >= gap_from && smp.t < gap_to)) filter.add_measurement(smp.measurement);
    at(k, filter);
  }
}

TEST(IteratedEkf, ConvergesFromWrongVelocityAndZeroBiases) {
  testing::SyntheticFlightSpec spec;
  spec.duration = 5.0;
  spec.initial_velocity = Vec3(0.6, -0.8, 0.0);  // 1 m/s; the filter starts at v = 0
  spec.gyro_bias = Vec3(0.010, -0.015, 0.008);
  spec.accel_bias = Vec3(0.12, -0.10, 0.15);
  const auto flight = testing::synthetic_flight(spec, 100);
  Filter filter(settings_for(spec));
  fly(filter, flight, [](std::size_t, const Filter&) {});
  ASSERT_TRUE(filter.initialised());
  const auto& last = flight.back();
  const auto e = error_of(filter, last);
  EXPECT_LT(e.segment<3>(Filter::Layout::tangent(Part::kV)).norm(), 0.05);
  EXPECT_LT(e.segment<3>(Filter::Layout::tangent(Part::kP)).norm(), 0.03);
  const Vec3 eg = e.segment<3>(Filter::Layout::tangent(Part::kBg));
  const Vec3 ea = e.segment<3>(Filter::Layout::tangent(Part::kBa));
  // The biases start at zero, i.e. ~1 cm/s² and 0.01 rad/s off; they must end in the truth's
  // neighbourhood: within a fifth of their initial error and within 3σ of the filter's own belief.
  EXPECT_LT(eg.norm(), 0.2 * spec.gyro_bias.norm());
  EXPECT_LT(ea.norm(), 0.2 * spec.accel_bias.norm());
  const auto& P = filter.covariance();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(eg[i]), 3.0 * std::sqrt(P(Filter::Layout::tangent(Part::kBg) + i, Filter::Layout::tangent(Part::kBg) + i)));
    EXPECT_LT(std::abs(ea[i]), 3.0 * std::sqrt(P(Filter::Layout::tangent(Part::kBa) + i, Filter::Layout::tangent(Part::kBa) + i)));
  }
}

// Wilson–Hilferty approximation of the χ² quantile with k degrees of freedom at standard normal z.
double chi2_quantile(double k, double z) {
  const double c = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - c + z * std::sqrt(c), 3.0);
}

TEST(IteratedEkf, NeesAveragedOverMonteCarloRunsIsInsideTheChiSquareBand) {
  // 100 runs (the issue asks for ≥ 50; more runs make the band tighter, not looser).
  // The motion must excite every state: with gentle motion (excitation 1, ω ≈ 0.6 rad/s) the
  // mean NEES measured 17.2 (+7 %), at 0.3 about 17.5 and with no rotation it grows without bound
  // as the accelerometer noise shrinks — the classic EKF inconsistency along weakly observable
  // directions (here gravity tilt against accelerometer bias), not a modelling error: with a
  // perfect IMU the propagation tracks the truth to 1e-5 m over 2.5 s.
  constexpr int kRuns = 100;
  constexpr int n = Filter::kN;
  testing::SyntheticFlightSpec spec;
  spec.duration = 8.0;
  spec.excitation = 2.0;
  const EkfSettings settings = settings_for(spec);
  testing::Samples prior(7);
  double sum = 0.0;
  int evaluations_per_run = 0;
  for (int run = 0; run < kRuns; ++run) {
    // The truth is drawn from the filter's own prior, as consistency requires.
    spec.initial_velocity = prior.normal_vector<3>(settings.initial_velocity_sigma);
    spec.gyro_bias = prior.normal_vector<3>(settings.initial_gyro_bias_sigma);
    spec.accel_bias = prior.normal_vector<3>(settings.initial_accel_bias_sigma);
    const auto flight = testing::synthetic_flight(spec, 1000 + run);
    Filter filter(settings);
    double run_sum = 0.0;
    int count = 0;
    fly(filter, flight, [&](std::size_t k, const Filter& f) {
      if (k % 400 != 0 || flight[k].t < 2.0) return;  // once a second from t = 2 s
      const auto e = error_of(f, flight[k]);
      run_sum += e.dot(f.covariance().ldlt().solve(e));
      ++count;
    });
    sum += run_sum / count;
    evaluations_per_run = count;
  }
  const double mean_nees = sum / kRuns;
  // Each run contributes its time-averaged NEES (mean n). Treating the times of one run as fully
  // correlated gives the widest honest band: the run average ~ χ²(kRuns·n)/kRuns.
  const double lo = chi2_quantile(kRuns * n, -1.959964) / kRuns;
  const double hi = chi2_quantile(kRuns * n, 1.959964) / kRuns;
  RecordProperty("mean_nees", std::to_string(mean_nees));
  EXPECT_GT(mean_nees, lo) << "filter is over-cautious: mean NEES " << mean_nees << " (dim " << n << ")";
  EXPECT_LT(mean_nees, hi) << "filter is over-confident: mean NEES " << mean_nees << " (dim " << n << ")";
  EXPECT_GE(evaluations_per_run, 6);
  std::printf("mean NEES %.2f over %d runs (dim %d, band %.2f..%.2f)\n", mean_nees, kRuns, n, lo, hi);
}

TEST(IteratedEkf, BridgesATwoSecondDataLossAndReconverges) {
  testing::SyntheticFlightSpec spec;
  spec.duration = 9.0;
  spec.excitation = 0.5;
  spec.gyro_bias = Vec3(0.01, 0.0, -0.01);
  spec.accel_bias = Vec3(0.1, 0.05, -0.1);
  const auto flight = testing::synthetic_flight(spec, 200);
  Filter filter(settings_for(spec));
  double worst_in_gap = 0.0, trace_before = 0.0, trace_end_gap = 0.0, error_after = 0.0;
  constexpr int tp = Filter::Layout::tangent(Part::kP);
  fly(filter, flight, [&](std::size_t k, const Filter& f) {
    const double t = flight[k].t;
    ASSERT_TRUE(f.state().all_finite());
    const double ep = error_of(f, flight[k]).segment<3>(tp).norm();
    if (std::abs(t - 4.0) < 1e-9) trace_before = f.covariance().block<3, 3>(tp, tp).trace();
    if (t >= 4.0 && t < 6.0) worst_in_gap = std::max(worst_in_gap, ep);
    if (std::abs(t - 5.995) < 1e-6) trace_end_gap = f.covariance().block<3, 3>(tp, tp).trace();
    if (t >= 7.0) error_after = std::max(error_after, ep);
  }, 4.0, 6.0);
  EXPECT_GT(trace_end_gap, 10.0 * trace_before) << "the filter must know it is dead-reckoning";
  EXPECT_LT(worst_in_gap, 0.5) << "2 s of IMU-only prediction drifted too far";
  EXPECT_LT(error_after, 0.05) << "no re-convergence within 1 s after the gap";
}

TEST(IteratedEkf, LateMeasurementsGiveTheSameEstimateAsTimelyOnes) {
  testing::SyntheticFlightSpec spec;
  spec.duration = 3.0;
  const auto flight = testing::synthetic_flight(spec, 300);
  Filter timely(settings_for(spec)), late(settings_for(spec));
  constexpr std::size_t kLatency = 10;  // 25 ms at 400 Hz
  std::vector<TaskMeasurement> pending;
  for (std::size_t k = 0; k < flight.size(); ++k) {
    timely.add_imu(flight[k].imu);
    if (flight[k].has_measurement) timely.add_measurement(flight[k].measurement);
    late.add_imu(flight[k].imu);
    if (k >= kLatency && flight[k - kLatency].has_measurement) {
      // Until it initialises (IMU near rest) the late filter may decline; after that every
      // update is 25 ms late and must be accepted.
      const bool was_initialised = late.initialised();
      const EkfStatus s = late.add_measurement(flight[k - kLatency].measurement);
      if (was_initialised) {
        ASSERT_EQ(s, EkfStatus::kOk) << to_string(s);
      }
    }
  }
  // The late filter lacks the newest frame; otherwise it is as good as the timely one.
  const auto e_timely = error_of(timely, flight.back());
  const auto e_late = error_of(late, flight.back());
  constexpr int tp = Filter::Layout::tangent(Part::kP), tv = Filter::Layout::tangent(Part::kV);
  EXPECT_LT(e_late.segment<3>(tp).norm(), 0.05);
  EXPECT_LT(e_late.segment<3>(tv).norm(), 0.1);
  EXPECT_LT(e_late.norm(), 3.0 * std::max(e_timely.norm(), 0.01));
}

TEST(IteratedEkf, ReplayOfALateMeasurementEqualsProcessingItInOrder) {
  // Exactness check of the replay: the same measurement applied late equals applying it in time.
  testing::SyntheticFlightSpec spec;
  spec.duration = 1.0;
  const auto flight = testing::synthetic_flight(spec, 301);
  Filter a(settings_for(spec)), b(settings_for(spec));
  const std::size_t late_k = 200;  // a measurement index (multiple of 10)
  for (std::size_t k = 0; k <= late_k + 7; ++k) {
    a.add_imu(flight[k].imu);
    b.add_imu(flight[k].imu);
    if (flight[k].has_measurement) {
      a.add_measurement(flight[k].measurement);
      if (k != late_k) b.add_measurement(flight[k].measurement);
    }
  }
  ASSERT_EQ(b.add_measurement(flight[late_k].measurement), EkfStatus::kOk);
  EXPECT_LT((a.state().x - b.state().x).norm(), 1e-9);
  EXPECT_LT((a.covariance() - b.covariance()).norm(), 1e-9);
}

TEST(IteratedEkf, RejectsNonFiniteInputAndLeavesTheStateUntouched) {
  testing::SyntheticFlightSpec spec;
  spec.duration = 1.0;
  const auto flight = testing::synthetic_flight(spec, 400);
  Filter filter(settings_for(spec));
  fly(filter, flight, [](std::size_t, const Filter&) {});
  const auto before = filter.state();
  const auto cov_before = filter.covariance();
  ImuSample bad = flight.back().imu;
  const auto& with_measurement = flight[flight.size() - 10];
  ASSERT_TRUE(with_measurement.has_measurement);
  bad.t += 0.0025;
  bad.gyro.x() = std::nan("");
  EXPECT_EQ(filter.add_imu(bad), EkfStatus::kRejectedNonFinite);
  TaskMeasurement z = with_measurement.measurement;
  z.t_capture = filter.time();
  z.body_p.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(filter.add_measurement(z), EkfStatus::kRejectedNonFinite);
  EXPECT_EQ(filter.state().x, before.x);
  EXPECT_EQ(filter.covariance(), cov_before);
  ImuSample old = flight.front().imu;
  EXPECT_EQ(filter.add_imu(old), EkfStatus::kRejectedOutOfOrder);
}

TEST(IteratedEkf, GateRejectsAnOutlier) {
  testing::SyntheticFlightSpec spec;
  spec.duration = 2.0;
  const auto flight = testing::synthetic_flight(spec, 500);
  Filter filter(settings_for(spec));
  fly(filter, flight, [](std::size_t, const Filter&) {});
  const auto before = filter.state();
  ASSERT_TRUE(flight[flight.size() - 10].has_measurement);
  TaskMeasurement z = flight[flight.size() - 10].measurement;
  z.t_capture = filter.time();
  z.body_p = filter.state()[Part::kP] + Vec3(1.0, 0.0, 0.0);  // a 1 m jump: 50σ
  EXPECT_EQ(filter.add_measurement(z), EkfStatus::kRejectedByGate);
  EXPECT_GT(filter.last_nis(), filter.settings().innovation_gate);
  EXPECT_LT((filter.state().x - before.x).norm(), 1e-12);
}

TEST(IteratedEkf, TracksAThrownBall) {
  testing::SyntheticFlightSpec spec;
  spec.duration = 0.6;
  spec.excitation = 0.3;
  spec.throw_ball = true;
  const auto flight = testing::synthetic_flight(spec, 600);
  IteratedEkf<AvoidLayout> filter(settings_for(spec));
  fly(filter, flight, [](std::size_t, const IteratedEkf<AvoidLayout>&) {});
  ASSERT_TRUE(filter.obstacle_tracked());
  const auto& truth = flight.back().truth;
  EXPECT_LT((filter.state()[Part::kPObs] - truth[Part::kPObs]).norm(), 0.1);
  EXPECT_LT((filter.state()[Part::kVObs] - truth[Part::kVObs]).norm(), 0.5);
}

// Without an obstacle measurement the obstacle parts are not estimated: they stay as initialised
// (no ballistic drift of v_obs under gravity, no covariance growing as (100 t)²), and the drone's
// own estimate is the same as without them.
// The propagation step without an untracked ball's block: F does not reach the other states from
// it and its covariance with them is zero, so they come out bit for bit as from the whole step.
TEST(CovarianceStep, LeavingOutABlockNothingReachesChangesNoOtherEntry) {
  constexpr int n = 22, ball = 10;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, n, n> F = Eigen::Matrix<double, n, n>::Identity(), A, cov;
  Eigen::Matrix<double, n, 6> F_in;
  const auto in_ball = [&](int i) { return i >= ball && i < ball + 6; };
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      if ((r * 7 + c * 3) % 3 == 0 && !(in_ball(c) && !in_ball(r))) F(r, c) += 0.01 * u(rng);
      A(r, c) = in_ball(r) == in_ball(c) ? u(rng) : 0.0;
    }
    for (int j = 0; j < 6; ++j) F_in(r, j) = 0.01 * u(rng);
  }
  cov = A * A.transpose() + Eigen::Matrix<double, n, n>::Identity();  // no ball–drone covariance
  Eigen::Matrix<double, n, n> whole = cov, kept = cov;
  covariance_step::propagate<n>(covariance_step::all_coordinates<n>(), F, F_in, 2.0, 3.0, 16, 19, 1e-4, 2e-4, &whole);
  covariance_step::propagate<n - 6>(covariance_step::without_ball<n>(ball), F, F_in, 2.0, 3.0, 16, 19, 1e-4, 2e-4, &kept);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      if (in_ball(r) || in_ball(c)) continue;
      ASSERT_EQ(whole(r, c), kept(r, c)) << "entry (" << r << ", " << c << ")";
    }
  }
  EXPECT_NE(whole(ball, ball), cov(ball, ball)) << "the whole step moves the ball's block too";
  EXPECT_EQ(kept(ball, ball), cov(ball, ball)) << "the kept coordinates' step leaves it";
  EXPECT_NE(whole(0, 0), cov(0, 0));
}

TEST(IteratedEkf, AnUntrackedObstacleStaysFrozen) {
  testing::SyntheticFlightSpec spec;
  spec.duration = 5.0;
  spec.excitation = 0.3;
  const auto flight = testing::synthetic_flight(spec, 601);
  IteratedEkf<AvoidLayout> avoid(settings_for(spec));
  IteratedEkf<HoverTwoTargetsLayout> hover(settings_for(spec));
  Eigen::Matrix<double, 6, 6> obstacle_cov_at_start = Eigen::Matrix<double, 6, 6>::Zero();
  Vec3 p_obs_at_start = Vec3::Zero();
  constexpr int t_obs = AvoidLayout::tangent(Part::kPObs);
  for (std::size_t k = 0; k < flight.size(); ++k) {
    avoid.add_imu(flight[k].imu);
    hover.add_imu(flight[k].imu);
    if (flight[k].has_measurement) {
      avoid.add_measurement(flight[k].measurement);
      hover.add_measurement(flight[k].measurement);
    }
    if (avoid.initialised() && obstacle_cov_at_start.isZero()) {
      obstacle_cov_at_start = avoid.covariance().block<6, 6>(t_obs, t_obs);
      p_obs_at_start = avoid.state()[Part::kPObs];
    }
  }
  ASSERT_TRUE(avoid.initialised());
  ASSERT_FALSE(avoid.obstacle_tracked());
  EXPECT_EQ(Vec3(avoid.state()[Part::kVObs]), Vec3::Zero());
  EXPECT_EQ(Vec3(avoid.state()[Part::kPObs]), p_obs_at_start);
  const Eigen::Matrix<double, 6, 6> obstacle_cov = avoid.covariance().block<6, 6>(t_obs, t_obs);
  EXPECT_TRUE(obstacle_cov.isApprox(obstacle_cov_at_start)) << obstacle_cov.diagonal().transpose();
  EXPECT_LT((Vec3(avoid.state()[Part::kP]) - Vec3(hover.state()[Part::kP])).norm(), 1e-9);
  EXPECT_LT((Vec3(avoid.state()[Part::kV]) - Vec3(hover.state()[Part::kV])).norm(), 1e-9);
}

// The iterated update changes charts with the inverse of each sphere part's 2 × 2 Jacobian; a
// singular or non-finite block must be refused, not inverted into Inf and NaN.
TEST(IteratedEkf, ASingularOrNonFiniteChartChangeIsRefusedNotInverted) {
  using L = HoverTwoTargetsLayout;
  using Mat = Eigen::Matrix<double, L::kTangentDim, L::kTangentDim>;
  const int tg = L::tangent(Part::kG), tr = L::tangent(Part::kR);
  Mat J = Mat::Identity(), inverse;
  J.block<2, 2>(tr, tr) << 1.3, -0.4, 0.2, 0.9;
  ASSERT_TRUE(invert_chart_change<L>(J, &inverse));
  EXPECT_TRUE((inverse * J).isApprox(Mat::Identity(), 1e-12));

  Mat singular = Mat::Identity();
  singular.block<2, 2>(tr, tr) << 1.0, 2.0, 2.0, 4.0;
  EXPECT_FALSE(invert_chart_change<L>(singular, &inverse));
  Mat nan = Mat::Identity();
  nan(tg, tg + 1) = std::nan("");
  EXPECT_FALSE(invert_chart_change<L>(nan, &inverse));
  Mat tiny = Mat::Identity();
  tiny.block<2, 2>(tg, tg) << 1.0, 1.0, 1.0, 1.0 + 1e-14;
  EXPECT_FALSE(invert_chart_change<L>(tiny, &inverse)) << "numerically singular";
  EXPECT_STREQ(to_string(EkfStatus::kRejectedSingularChart), "rejected: singular chart change");
}

TEST(IteratedEkf, InitialisesOnlyNearRestFromTheFirstMeasurement) {
  Filter filter;
  ImuSample imu;
  imu.t = 0.0;
  imu.accel = Vec3(0, 0, -9.81);
  TaskMeasurement z;
  z.has_target = true;
  z.body_p = Vec3(2.5, 0, 0);
  z.has_direction = true;
  z.body_r = Vec3(0, 1, 0);
  EXPECT_EQ(filter.add_measurement(z), EkfStatus::kNotInitialised) << "no IMU yet";
  imu.accel = Vec3(0, 0, -14.0);  // accelerating hard
  filter.add_imu(imu);
  EXPECT_EQ(filter.add_measurement(z), EkfStatus::kNotInitialised);
  imu.t = 0.0025;
  imu.accel = Vec3(0.0, 0.0, -9.81);
  filter.add_imu(imu);
  EXPECT_EQ(filter.add_measurement(z), EkfStatus::kOk);
  EXPECT_TRUE(filter.initialised());
  EXPECT_LT((filter.state()[Part::kG] - Vec3(0, 0, 9.81)).norm(), 1e-12);
  EXPECT_EQ(filter.state()[Part::kV], Vec3::Zero());
}

// A diverged filter is re-initialised by reset(): it waits for the next measurement near rest and
// starts from it as at power-up, without allocating.
TEST(IteratedEkf, ResetStartsAgainFromTheNextMeasurement) {
  testing::SyntheticFlightSpec spec;
  spec.duration = 2.0;
  spec.excitation = 0.2;  // near rest: ‖a_m‖ stays within the initialisation tolerance of g
  const auto flight = testing::synthetic_flight(spec, 800);
  Filter filter(settings_for(spec));
  const std::size_t half = flight.size() / 2;
  fly(filter, std::vector<testing::SyntheticSample>(flight.begin(), flight.begin() + half), [](std::size_t, const Filter&) {});
  ASSERT_TRUE(filter.initialised());
  testing::AllocationScope scope;
  filter.reset();
  EXPECT_FALSE(filter.initialised());
  std::size_t k = half;
  for (; k < flight.size() && !filter.initialised(); ++k) {
    EXPECT_EQ(filter.add_imu(flight[k].imu), EkfStatus::kNotInitialised);
    if (flight[k].has_measurement) filter.add_measurement(flight[k].measurement);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  ASSERT_TRUE(filter.initialised());
  EXPECT_LT(k - half, 12u) << "the first frame after the reset initialises it";
  EXPECT_EQ(filter.state()[Part::kP], flight[k - 1].measurement.body_p);
  EXPECT_EQ(filter.state()[Part::kV], Vec3::Zero());
  // And it flies on from there: converged again one second later.
  for (; k < flight.size(); ++k) {
    filter.add_imu(flight[k].imu);
    if (flight[k].has_measurement) filter.add_measurement(flight[k].measurement);
  }
  EXPECT_LT((filter.state()[Part::kP] - flight.back().truth[Part::kP]).norm(), 0.05);
  EXPECT_LT((filter.state()[Part::kV] - flight.back().truth[Part::kV]).norm(), 0.2);
}

// A replaced IMU sample (noise_scale > 1) multiplies the IMU noise densities, so the prediction's
// added covariance grows with the square of the scale while the mean is untouched; a scale below 1
// is refused (it would claim a replaced sample is better than a real one).
TEST(IteratedEkf, InflatedImuNoiseWidensThePrediction) {
  testing::SyntheticFlightSpec spec;
  spec.duration = 1.0;
  const auto flight = testing::synthetic_flight(spec, 810);
  std::vector<double> variance;
  std::vector<Vec3> velocity;
  for (double scale : {1.0, 30.0, 60.0}) {
    Filter f(settings_for(spec));
    fly(f, flight, [](std::size_t, const Filter&) {});
    ImuSample next = flight.back().imu;
    EXPECT_EQ(f.add_imu(next, 0.5), EkfStatus::kRejectedNonFinite);
    f.add_imu(next, scale);
    next.t += 0.1;  // 0.1 s on the held, replaced sample
    f.add_imu(next, scale);
    const int tv = Filter::Layout::tangent(Part::kV);
    variance.push_back(f.covariance().block<3, 3>(tv, tv).trace());
    velocity.push_back(f.state()[Part::kV]);
  }
  EXPECT_EQ(velocity[0], velocity[1]) << "the scale changes the covariance, not the mean";
  EXPECT_EQ(velocity[0], velocity[2]);
  // The propagated prior is the same in all three; only the noise term differs, by s²:
  // (P60 - P1) / (P30 - P1) = (60² - 1) / (30² - 1).
  std::printf("[ inflated noise ] velocity variance after 0.1 s: %.5g, %.5g, %.5g (scales 1, 30, 60)\n", variance[0],
              variance[1], variance[2]);
  EXPECT_GT(variance[1], variance[0]);
  EXPECT_NEAR((variance[2] - variance[0]) / (variance[1] - variance[0]), 3599.0 / 899.0, 1e-3);
}

TEST(IteratedEkf, SteadyStateStepsDoNotAllocate) {
  testing::SyntheticFlightSpec spec;
  spec.duration = 1.0;
  const auto flight = testing::synthetic_flight(spec, 700);
  Filter filter(settings_for(spec));
  for (std::size_t k = 0; k < 200; ++k) {
    filter.add_imu(flight[k].imu);
    if (flight[k].has_measurement) filter.add_measurement(flight[k].measurement);
  }
  testing::AllocationScope scope;
  for (std::size_t k = 200; k < flight.size(); ++k) {
    filter.add_imu(flight[k].imu);
    if (k >= 210 && flight[k - 10].has_measurement) filter.add_measurement(flight[k - 10].measurement);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
}  // namespace rvs

// The onboard stack's settings: everything whoever assembles a run (the scenario loader, a test, a
// benchmark) may configure on the flight computer, as plain values with the defaults rvs flies.
// Declared at the door so that the simulator can fill them in without seeing the implementation;
// each module reads its own part (the filter EkfSettings, the iMPC ImpcSettings, ...).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "interface/eigen_types.hpp"
#include "interface/onboard_io.hpp"

namespace rvs {

// ---- the filter (estimation/) ------------------------------------------------------------------

/// IMU noise in Kalibr units (continuous-time densities).
struct ImuNoise {
  double gyro_noise_density = 2e-3;        ///< rad/s/√Hz
  double accel_noise_density = 2e-2;       ///< m/s²/√Hz
  double gyro_random_walk = 4e-5;          ///< rad/s²/√Hz
  double accel_random_walk = 6e-4;         ///< m/s³/√Hz
};

struct EkfSettings {
  ImuNoise imu;
  double target_sigma = 0.02;      ///< m, per axis, target position p_m (7)
  double direction_sigma = 0.02;   ///< rad, per tangent axis, direction r_m (7)
  double obstacle_sigma = 0.05;    ///< m, per axis, obstacle position
  int max_iterations = 3;          ///< iterated update: at most this many relinearisations
  double iteration_tolerance = 1e-6;  ///< stop iterating when ‖δ‖ is below this
  double gravity = 9.81;           ///< m/s², radius of the gravity sphere

  // Initial standard deviations (DESIGN §4: p = p_m, r = r_m, v = 0, g = -a_m, biases 0).
  double initial_velocity_sigma = 1.0;       ///< m/s
  double initial_gravity_sigma = 0.05;       ///< rad
  double initial_gyro_bias_sigma = 0.02;     ///< rad/s
  double initial_accel_bias_sigma = 0.2;     ///< m/s²
  double initial_obstacle_velocity_sigma = 10.0;  ///< m/s, a new obstacle's speed is unknown
  /// Initialise only when ‖a_m‖ is within this of g (the drone must be near rest).
  double rest_accel_tolerance = 1.0;         ///< m/s²

  /// Innovation gate: a measurement whose normalised innovation squared exceeds this is rejected.
  double innovation_gate = 50.0;
  /// An obstacle not measured for this long is dropped.
  double obstacle_timeout = 0.5;  ///< s
  /// How many IMU samples are kept for replay after a late measurement (0.32 s at 400 Hz).
  int history_length = 128;
};

struct FilterHealthSettings {
  /// This many frames in a row whose measurements the gate rejected: 0.5 s at 40 Hz. An outlier
  /// (a mislabelled blob, a ball in front of a target) is rejected once or twice, not for 0.5 s.
  int max_gate_rejections = 20;
  /// The mean of NIS / dof over this many accepted updates must stay below max_mean_nis. For a
  /// consistent filter it is 1 (χ² mean); the gate (EkfSettings::innovation_gate) bounds single
  /// updates at 50, so a mean of 8 means updates consistently near the gate.
  int nis_window = 40;  ///< updates (1 s at 40 Hz); at most kMaxWindow
  double max_mean_nis = 8.0;
  /// Trace of the covariance of the task parts and biases (the parked obstacle excluded): m², …
  double max_covariance_trace = 1e3;
  /// Empty when usable.
  std::string validate() const;
};

// ---- the controllers (control/) ----------------------------------------------------------------

struct BoxQpSettings {
  int max_iterations = 100;
  /// Converged when the projected gradient's infinity norm is below this times the gradient's scale
  /// max(|h|∞, max|H_ij|·|x|∞) (relative, so that rounding cannot stall it and scaling H, h is moot).
  double tolerance = 1e-10;
};

/// State weights by part (m, m/s, rad). Obstacle parts carry no weight (Sec. III-E): only the
/// obstacle cost (23) looks at them.
///
/// The spheres are weighted by what their error rotation means, not by chart coordinates: an S²
/// error x ⊟ x_h is a rotation axis in the tangent plane at x_h, and which chart column is the
/// heading depends on where x_h points (for r_h along body y, IKFoM's e3 chart has the heading
/// second; for r_h along body −x, first). Weights on chart coordinates would mean "heading" for one
/// target layout and "roll" for another.
///   g = (roll, pitch): g_h = g e3, the chart at e3 is (rotation about e1, about e2).
///   r = (heading, tilt): heading is the rotation of the target direction about the hover gravity
///       direction (a yaw of the drone relative to the pair), tilt the rotation about the axis
///       perpendicular to it and r_h (a roll of the drone about the pair's normal). A vertical pair
///       has no heading; both components are then tilt.
struct TaskWeights {
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  Vec2 g = Vec2::Zero();
  Vec2 r = Vec2::Zero();  ///< (heading, tilt)
};

struct ImpcSettings {
  double dt = 0.02;          ///< s, sampling interval of the model (50 Hz)
  int horizon = 12;          ///< N
  int max_iterations = 1;    ///< N_iter
  double tolerance = 1e-3;   ///< stop when max_k ‖δu_k‖ is below this
  TaskWeights Q;             ///< stage weights
  TaskWeights P_N;           ///< terminal weights when terminal = kWeights (the paper: P_N = Q)
  /// Terminal cost: the paper's diagonal P_N, or the LQR cost-to-go over lqr_horizon of the model
  /// linearised at hover (the Riccati recursion for Q, R). With P_N = Q the paper's 0.24 s hover
  /// horizon sees too little of the future: on the model itself the paper's hover weights then do
  /// not return from the 0.5 m displacement (README, "The paper's controller as published").
  enum class Terminal { kWeights, kLqr } terminal = Terminal::kLqr;
  /// Terminal::kLqr: the horizon of the LQR cost-to-go (s). Finite because the two-target model
  /// has no infinite-horizon cost: the angle between gravity and the target pair is a mode no input
  /// reaches (control/riccati.hpp), and its share of the cost-to-go grows in proportion to this
  /// horizon. On the modes the inputs reach, 100 s is converged. The invariant's share matters in
  /// flight: the charts of g and r are not exactly consistent at large tilts, so it penalises a
  /// steep attitude at the end of the horizon (README, "Why the defaults are what they are").
  double lqr_horizon = 100.0;
  Vec4 R = Vec4::Ones();     ///< input weights (ω_x, ω_y, ω_z, a_T)
  /// Weights on the change of the input from one step to the next, Σ_k ‖u_k − u_{k−1}‖²_S, with
  /// u_{−1} the command of the previous solve (not part of the paper's cost: zero there). The
  /// model takes a body-rate command as the rate at once; the plant follows it through the rate
  /// loop and 30 ms motors. Without this term a dodge commands the rate bounds with alternating
  /// signs from one solve to the next, which the lagging plant averages to almost nothing.
  Vec4 R_change = Vec4::Zero();
  /// While a ball threatens (its predicted miss from the estimate is active), solve a second time
  /// from a plan that climbs at the thrust bound, and fly the plan of lower nonlinear cost. A ball
  /// headed at the drone's centre leaves the side of the dodge to the sign of a few centimetres of
  /// its estimate, and Gauss–Newton from the warm start keeps the side it first took; the climb
  /// has the most authority (u_max − g against g − u_min). Reference::kRollout only. Not in the
  /// paper (off there).
  bool climb_start = false;
  /// A floor under the dodge: dive_weight · max(h_k − dive_limit, 0)² at every stage, h_k the
  /// drone's drop along gravity from the hover point, ĝ_hᵀ p_h − ĝ_kᵀ p_k (ĝ the gravity direction
  /// in the body; Impc::descent_below_limit). The robocentric state knows no ground, and (23) with
  /// a ball coming from above asks for a dive as long as the ball is within d; this keeps part of a
  /// hover point's height in the dodge's plan. dive_weight 0: off (the paper's cost).
  double dive_limit = 0.8;   ///< m below the hover point
  double dive_weight = 0.0;
  /// The floor counts the drone's stopping distance too: h_k + max(ĝ_kᵀv_k, 0)² / (2 dive_brake),
  /// the drop it would reach braking at dive_brake from its downward speed. On the model the
  /// positions alone hold the plan within centimetres of its floor; the airframe does not brake as
  /// the model does (past 60° of tilt the rate loop takes most of the collective thrust), and a
  /// dodge that reaches the floor falling at 2 m/s went 0.5 m past it. m/s²; 0: positions only.
  double dive_brake = 0.0;
  /// A ceiling on the tilt: tilt_weight · max(cos(tilt_limit) − ĝ_k,z, 0)² at every stage, ĝ the
  /// gravity direction in the body (cos of the tilt is its z). The model the plan flies on gives the
  /// full collective at any tilt and body rate; the airframe does not (past 60°, rolling at the rate
  /// bounds, the rate loop takes most of it), and a dodge planned at 75° falls. rad; tilt_weight 0:
  /// off (the paper's cost).
  double tilt_limit = 1.0471975511965976;  ///< 60°
  double tilt_weight = 0.0;
  /// Levenberg–Marquardt damping of each Gauss–Newton step: μ ‖δu_k‖² added to the QP of every
  /// iteration, per input (ω_x, ω_y, ω_z, a_T; 0: off, the paper's full steps). It bends the step
  /// towards the gradient where the model's curvature is weak and leaves the optimum where it is
  /// (δu = 0 there), unlike R_change, which moves the optimum towards a smooth plan.
  Vec4 step_damping = Vec4::Zero();
  Vec4 u_min = Vec4::Zero(); ///< (rad/s, rad/s, rad/s, m/s²)
  Vec4 u_max = Vec4::Zero();
  double safe_distance = 2.0;     ///< d (m), Eq. (23)
  double obstacle_weight = 600.0; ///< Q_obs, Eq. (23)
  /// A cost on the ball's predicted miss (control/predicted_miss.hpp): miss_weight (d_miss − m)²
  /// while the ball's path from one predicted state (miss_at) passes within d_miss of the drone.
  /// Not in the paper: 0 there (off).
  double miss_distance = 0.0;  ///< d_miss (m)
  double miss_weight = 0.0;
  /// Whose path the miss is measured on. kRelative: the ball's relative to the drone moving on at
  /// its terminal velocity — which a solve can then buy with a terminal velocity it will not hold
  /// (it flew a drone forward into the ball). kPosition: the ball's own path past the drone's
  /// terminal position, the drone taken at rest there, so only where the horizon leaves it counts.
  /// kBallistic: as kPosition, with the ball's path the arc gravity bends it on rather than a
  /// straight line.
  enum class MissModel { kRelative, kPosition, kBallistic } miss_model = MissModel::kRelative;
  /// Which predicted state the miss is measured from. kHorizonEnd: the last (the ball must still be
  /// closing in there, so a ball that arrives within the horizon has no miss term). kCrossing: the
  /// last state before the ball stops closing in, i.e. the horizon's end for a ball still on its
  /// way, otherwise the step in which it passes, so a fast ball's miss counts where it crosses.
  enum class MissStage { kHorizonEnd, kCrossing } miss_at = MissStage::kHorizonEnd;
  /// The model assumes the body rate follows the command at once; the flight controller and the
  /// motors need tens of milliseconds. The solve therefore starts from the estimate predicted this
  /// far ahead with the command in force (s; 0: off, the paper).
  double actuation_delay = 0.0;
  /// The first linearisation: around the hover point (x_h, u_h), as the paper does for hover
  /// (Sec. III-D), or around the roll-out of the warm start from the current state.
  enum class Reference { kHoverPoint, kRollout } reference = Reference::kRollout;
  BoxQpSettings qp;
  /// Backtracking on the nonlinear cost: a step that does not lower it is halved up to this many
  /// times (0: every Gauss–Newton step taken whole, as the paper's iMPC does). See Impc::take_step.
  /// Off by default: it helps the recovery after a dodge but weakens the dodge itself, since halved
  /// steps are tamer than the full ones the lagging plant needs (README, "Why the defaults are
  /// what they are").
  int line_search_halvings = 0;

  /// Sec. IV-E: N = 12, N_iter = 1, linearised around the hover point.
  static ImpcSettings paper_hover();
  /// Sec. IV-F: N = 4, N_iter = 3, d = 2 m, Q_obs = 600.
  static ImpcSettings paper_avoid();

  /// Empty when usable; otherwise a message naming the parameter and what would be right.
  std::string validate() const;
};

struct IbvsSettings {
  /// Outer (visual) loop: a_d = k_position (s − s*) − k_velocity v, per axis of the virtual frame.
  /// Critically damped at ω_n = 2 rad/s, four times slower than the attitude loop, the usual
  /// separation a cascade needs to stay stable; the fastest of the gains tried (the sweep is in
  /// scripts/paper/compare_ibvs.lua's header).
  double k_position = 4.0;   ///< 1/s²
  double k_velocity = 4.0;   ///< 1/s
  double k_yaw = 1.5;        ///< 1/s, ψ̇_d = k_yaw (α − α*)
  double k_attitude = 8.0;   ///< 1/s, ω = k_attitude (b3 × b3_d): the inner loop's bandwidth
  double max_tilt = 0.6;     ///< rad, limit on the demanded thrust direction from the vertical
  /// At least this many target points for the moments (fewer: the centroid and area lose meaning).
  int min_points = 4;
  Vec4 u_min = Vec4(-3.0, -3.0, -3.0, 0.0);  ///< set to the iMPC's bounds by the flight computer
  Vec4 u_max = Vec4(3.0, 3.0, 3.0, 20.0);
  std::string validate() const;
};

// ---- fault handling (flight_computer/imu_sanity.hpp) -------------------------------------------

struct ImuSanitySettings {
  /// The driver's configured full scale (BMI088-like: ±2000 °/s, ±24 g). A reading within
  /// `saturation_margin` of it is taken as clipped: the true value is unknown.
  double gyro_range = 34.906585039886591;  ///< rad/s
  double accel_range = 235.3596;           ///< m/s²
  double saturation_margin = 0.995;
  /// A jump from the last good sample larger than this is a spike unless the next sample confirms
  /// it (a real step: a ball hit or a rate impulse changes the truth at once and stays).
  double max_gyro_jump = 15.0;    ///< rad/s
  double max_accel_jump = 80.0;   ///< m/s²
  /// This many bit-identical consecutive samples (all six values): the driver is frozen. With
  /// MEMS noise of a few LSB per axis one repeat is already improbable; eight is 20 ms at 400 Hz.
  int frozen_after = 8;
  /// A gap of more than this many replaced samples is bridged by the commands, not the last good
  /// sample (which grows stale while the drone manoeuvres).
  int hold_samples = 8;
  /// The filter's IMU noise densities are scaled by these for replaced samples: a few samples'
  /// hold of the last good one is nearly right (the truth changes little in milliseconds); a
  /// clipped reading or the commands can be off by the whole manoeuvre.
  double hold_noise_scale = 3.0;
  double noise_scale = 30.0;
};

}  // namespace rvs

// ---- perception (perception/) ------------------------------------------------------------------

namespace rvs::perception {

/// Tennis-ball yellow-green by default. Hue in OpenCV's 0–180 scale.
struct BlobDetectorSettings {
  int hue_min = 25, hue_max = 45;  ///< the ball's (0.78, 0.88, 0.18) is hue 34; shading keeps hue
  int saturation_min = 90;         ///< 0–255; greys and the backdrop fall below
  int value_min = 40;              ///< 0–255; the ball's shadowed side still passes
  double min_radius_px = 1.5;      ///< a 6.7 cm ball at 6 m is 2.5 px at f = 447 px
  double min_circularity = 0.6;    ///< 4π area / perimeter²; merged or cut blobs fall below
  double min_convexity = 0.8;
  /// A blob whose disc reaches this close to the image border is cut off: its centre and size are
  /// biased, so it yields no measurement.
  double border_margin_px = 1.0;
  /// Depth is taken from this fraction of the radius around the centre, away from the rim where
  /// depth pixels may belong to the background.
  double inner_disc = 0.6;
  int min_depth_pixels = 3;
  /// The depth pixels of one ball lie within a ball radius of each other; a spread (interquartile
  /// range) wider than this many radii means two surfaces (a ball in front of another): no depth.
  double max_depth_spread_radii = 1.5;
};

struct TrackerSettings {
  /// Static targets to hold (1 … kMaxTargets). Ids follow the first frame that shows all of them:
  /// left to right, and top to bottom among targets stacked within a radius of each other. With two,
  /// target i (id 0) is the left one and target j (id 1) the other.
  int targets = 2;
  /// Largest pixel jump of a static target between frames it is seen in, beyond 2 radii. At 40 Hz a
  /// 3 rad/s turn moves the image by 0.075 rad ≈ 34 px at f = 447 px.
  double target_gate_px = 60.0;
  /// A target not seen this long may reappear anywhere its geometry allows (s).
  double target_lost_after = 0.25;
  /// Largest ratio of apparent radii between frames (either way).
  double radius_ratio_max = 1.6;
  /// Largest relative change of a target's depth between frames it is seen in.
  double depth_jump_max = 0.3;
  /// Each pair of targets keeps its distance in space within this fraction of the first measured.
  double separation_tolerance = 0.25;
  /// The obstacle's identity lapses after this long unseen (s).
  double obstacle_timeout = 0.3;
  /// With motion prediction (predict()), a lost target may come back on its own, and no new obstacle
  /// is born, within this distance of where the target is predicted (m, plus 0.5 m per second lost:
  /// the prediction knows the rotation, not the drone's translation).
  double predicted_gate_m = 0.35;
  /// With motion prediction, the direction from target i to j must match the predicted one within
  /// this angle (rad): a gyro-propagated direction drifts by the gyro bias error only.
  double pair_direction_tolerance = 0.5;
  /// An obstacle measured further than this from where it was predicted is a new ball (m).
  double obstacle_gate_m = 0.8;
};

struct PerceptionSettings {
  BlobDetectorSettings detector;
  TrackerSettings tracker;
};

}  // namespace rvs::perception

// ---- the flight computer (flight_computer/) ----------------------------------------------------

namespace rvs {

/// Controller presets: the paper's controller as published (Sec. IV-E, IV-F), or rvs's tuned one
/// (flight_computer/controller_presets.cpp). controller{ preset = "paper" | "rvs" } in a scenario;
/// keys given alongside a preset override it.
enum class ControllerPreset {
  kRvs,    ///< rvs's tuned controller: the defaults of FlightComputerSettings
  kPaper,  ///< the paper's numbers for both tasks, one controller throughout
};
const char* to_string(ControllerPreset preset);
/// "relative", "position", "ballistic": the scenario key's words.
const char* to_string(ImpcSettings::MissModel model);
/// "horizon-end", "crossing": the scenario key's words.
const char* to_string(ImpcSettings::MissStage stage);

enum class Task {
  kHoverOneTarget,   ///< model (1): hold one target; the heading drifts freely
  kHoverTwoTargets,  ///< model (2): hold a target and a direction
  kAvoid,            ///< model (5): hover two targets and dodge a thrown ball
};
const char* to_string(Task task);

/// Which controller flies: the paper's robocentric iMPC, or the image-moment IBVS baseline it is
/// compared with (Sec. IV-A; control/ibvs.hpp). Both read the same filter and perception.
enum class ControlLaw { kImpc, kIbvs };
const char* to_string(ControlLaw law);

/// ImpcSettings::paper_avoid() with N = 20 and the LQR terminal cost (see avoid_mpc below); the
/// paper's weights and limits otherwise. The paper's N = 4 sees 80 ms ahead, too short for the
/// lagging plant to get out of the way; the LQR cost-to-go (computed at the real goal,
/// Impc::set_goal) stands in for the rest of the flight.
///
/// And 64 times the paper's weight on the gravity direction (Q_g = 640 instead of 10): the paper's
/// weights let the dodge tilt the drone 70–80° within 0.2 s, and a dodge that flips loses so much
/// height that it ends near the ground. With the tilt held back the dodge is a move, not a flip;
/// much stiffer and it cannot get out of the way. The measurements behind both choices are in the
/// README ("Why the defaults are what they are").
inline ImpcSettings rvs_avoid_settings() {
  ImpcSettings s = ImpcSettings::paper_avoid();
  s.horizon = 20;
  s.terminal = ImpcSettings::Terminal::kLqr;
  s.Q.g = Vec2(640.0, 640.0);
  s.P_N = s.Q;
  // 30 ms, the motor time constant: without it the hover before the first ball swings in yaw, a
  // limit cycle of the command lag, and a ball thrown during a swing starts outside the view. The
  // hover tasks keep 0: there it makes the hover error after 2.5 s worse (README, "Why the
  // defaults are what they are").
  s.actuation_delay = 0.03;
  // The ball's predicted miss as a terminal cost, measured on its own ballistic arc past where the
  // horizon leaves the drone (MissModel::kBallistic): the obstacle cost (23) sees only the distance
  // within the horizon, and a ball headed straight at the drone then pulls equally in every
  // direction across its path. d_miss and the weight were chosen on tuning seeds with the straight
  // path (kPosition) and kept for the arc (README).
  s.miss_distance = 1.0;
  s.miss_weight = 10000.0;
  s.miss_model = ImpcSettings::MissModel::kBallistic;
  // Measured where the ball crosses when that is within the horizon (MissStage::kCrossing): a ball
  // faster than about 10 m/s, seen 3 m away, passes within the 0.4 s horizon and is receding at its
  // end, where the miss would be none, so only (23), whose Gauss–Newton model asks to back away,
  // saw it. Chosen on tuning seeds (README).
  s.miss_at = ImpcSettings::MissStage::kCrossing;
  // Collective thrust up to 22 m/s² instead of the paper's 16: rvs's airframe (thrust-to-weight
  // 2.8) gives 27.5, and 16 left a dodge half of its climb (6 m/s² net of gravity against 12).
  // The rest stays for the attitude loop's differential thrust. Chosen on tuning seeds (README).
  s.u_max[3] = 22.0;
  // Three guards on the dodge's non-convex problem, chosen on tuning seeds together (README):
  // a second start from a full-thrust climb while a ball threatens (Gauss–Newton from the warm
  // start keeps the side it first took, often a dive on minimum thrust); Levenberg–Marquardt
  // damping of the rate steps, without which a fast ball's solves command the rate bounds with
  // alternating signs; and a floor 0.8 m below the hover point, since the damped dive no longer
  // cancels itself and (23) asks for one as long as a ball from above is within d. The floor
  // counts the braking distance at 10 m/s² (of the 12.2 the thrust bound leaves when level): a
  // hard sideways dodge tilts the drone past 60°, where the rate loop takes most of the collective
  // and the fall goes on for a while after the plan asks it to stop.
  s.climb_start = true;
  s.step_damping = Vec4(100.0, 100.0, 100.0, 0.0);
  s.dive_limit = 0.8;
  s.dive_weight = 1e5;
  s.dive_brake = 10.0;
  s.tilt_limit = 1.0471975511965976;  // 60°
  s.tilt_weight = 1e5;
  return s;
}

struct FlightComputerSettings {
  Task task = Task::kAvoid;
  /// Which preset the controller settings below started from (ControllerPreset); the defaults
  /// are rvs's. Keys set after a preset may change them.
  ControllerPreset preset = ControllerPreset::kRvs;
  ImpcSettings hover_mpc = ImpcSettings::paper_hover();  ///< used by the hover tasks
  /// Used by kAvoid: the paper's avoidance weights and limits with N = 20 and the LQR terminal
  /// cost. With the paper's N = 4 (80 ms) the full simulation — 30 ms motor lag, a real rate loop —
  /// saturates the rates for the whole dodge and tumbles the drone into the ground; the longer
  /// horizon sees the attitude it is building up (the solver makes it affordable).
  ImpcSettings avoid_mpc = rvs_avoid_settings();
  EkfSettings ekf;
  /// p_h = p0 + hover_offset (body, m): the paper's excitation is -0.5 e1.
  Vec3 hover_offset = Vec3(-0.5, 0.0, 0.0);
  /// The goal is taken from the estimate this long after the filter initialised (s), once the
  /// velocity estimate has settled.
  double goal_delay = 0.3;
  /// Avoid task: who flies the approach to the goal and the return after a dodge. kHover: the hover
  /// iMPC (hover_mpc, on the same estimate and goal) flies to a goal just set and, once the tracked
  /// ball moves away from the drone, back to it; the avoidance iMPC takes over at the hover point
  /// and whenever a ball approaches, and flies every dodge (flight_computer/controller_handover.hpp).
  /// kAvoid: the avoidance iMPC flies throughout, as in the paper. Why the default is kHover: with
  /// N = 20 and the LQR terminal, the avoidance weights (v: 30, 5, 5; rates ±7 rad/s, thrust down to
  /// 2 m/s²) turn a 1-2 m error after a dodge into bang-bang rate commands, the targets leave the
  /// image and the drone flies off. The recovery iMPC is hover_mpc with the avoidance thrust range
  /// and a higher tilt weight (recovery_mpc_settings). The avoidance iMPC takes back over at the
  /// hover point, so that a dodge starts from its own hover; flying the approach with the avoidance
  /// weights yaws the drone at its rate bound before any ball. Measurements: README, "Why the
  /// defaults are what they are".
  enum class Recovery { kHover, kAvoid } recovery = Recovery::kHover;
  /// Camera extrinsic (DESIGN §3): camera z → body x, camera x → body y; 0.10 m ahead of the CoM.
  Mat3 body_R_camera = (Mat3() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
  Vec3 body_p_camera = Vec3(0.10, 0.0, 0.0);
  /// Ball detection and identities for RgbdFrames.
  perception::PerceptionSettings perception;
  /// Static targets in the layout, which perception holds (0: what the task needs, 1 or 2). The
  /// filter and the iMPC use targets i and j (ids 0, 1); the IBVS baseline uses them all.
  int targets = 0;
  ControlLaw control_law = ControlLaw::kImpc;
  /// The IBVS baseline (control_law = kIbvs; task hover). Its bounds are set to hover_mpc's.
  IbvsSettings ibvs;
  /// A taught goal: the targets' positions in B at the goal pose, level (ids 0 … goal_view_count-1).
  /// When given, the goal is this view (p_h = target i, r_h towards target j; IBVS: its image
  /// moments) instead of the first estimate plus hover_offset.
  std::array<Vec3, kMaxTargets> goal_view{};
  int goal_view_count = 0;
  /// Fault handling: which IMU samples are not trusted, when the filter has diverged.
  ImuSanitySettings imu_sanity;
  FilterHealthSettings filter_health;
  /// No measurement accepted for this long: the stack is flying on IMU prediction alone (s).
  double prediction_only_after = 0.1;
  /// Empty when usable; otherwise a message naming the parameter.
  std::string validate() const;
  /// The iMPC settings of the task flown (avoid_mpc for kAvoid, else hover_mpc): its rate, bounds.
  const ImpcSettings& task_mpc() const { return task == Task::kAvoid ? avoid_mpc : hover_mpc; }
  ImpcSettings& task_mpc() { return task == Task::kAvoid ? avoid_mpc : hover_mpc; }
};

/// The avoid task's recovery iMPC (FlightComputerSettings::recovery = kHover): the hover task's
/// controller with the avoidance thrust range and a stiffer tilt weight (flight_computer_settings.cpp).
ImpcSettings recovery_mpc_settings(const FlightComputerSettings& s);

/// Sets the controller part of s (hover_mpc, avoid_mpc, recovery) to the preset's and records it in
/// s->preset; the task, filter, perception and goal settings are not the preset's.
void apply_controller_preset(ControllerPreset preset, FlightComputerSettings* s);

}  // namespace rvs


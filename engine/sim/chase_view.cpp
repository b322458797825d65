// The third-person view, its following camera and the balls' trails (see chase_view.hpp).
#include "engine/sim/chase_view.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace rvs::engine {
namespace {

RendererSettings chase_settings(int width, int height, double hfov_deg) {
  RendererSettings s;
  s.intrinsics = CameraIntrinsics::from_hfov(width, height, hfov_deg);
  s.min_range = 0.05;
  s.max_range = 30.0;  // inside the ground's 50 m extent
  return s;
}

constexpr double kMinDepth = 0.05;  // m: nearer than this a point is not drawn

// The horizontal part of the drone's forward axis (NED), or north when it points straight up/down.
Eigen::Vector3d horizontal_heading(const Eigen::Isometry3d& world_T_body) {
  Eigen::Vector3d f = world_T_body.linear().col(0);
  f.z() = 0.0;
  return f.norm() > 1e-3 ? f.normalized() : Eigen::Vector3d::UnitX();
}

// 1 − e^(−dt/τ): the first-order low-pass step that does not depend on how often it is called.
double smoothing(double dt, double tau) { return dt > 0.0 ? 1.0 - std::exp(-dt / tau) : 0.0; }

// A line blended over the image at `alpha`, only in the line's bounding box (a trail is short).
void blend_line(cv::Mat bgr, cv::Point2d a, cv::Point2d b, const cv::Scalar& colour, double alpha, int thickness) {
  const int pad = thickness + 2;
  cv::Rect box(cv::Point(static_cast<int>(std::floor(std::min(a.x, b.x))) - pad,
                         static_cast<int>(std::floor(std::min(a.y, b.y))) - pad),
               cv::Point(static_cast<int>(std::ceil(std::max(a.x, b.x))) + pad + 1,
                         static_cast<int>(std::ceil(std::max(a.y, b.y))) + pad + 1));
  box &= cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (box.empty()) return;
  cv::Mat roi = bgr(box);
  cv::Mat line = roi.clone();
  const cv::Point2d origin(box.x, box.y);
  constexpr int kShift = 4;  // sub-pixel end points (1/16 px)
  auto fixed = [&](cv::Point2d p) { return cv::Point(cvRound((p.x - origin.x) * 16), cvRound((p.y - origin.y) * 16)); };
  cv::line(line, fixed(a), fixed(b), colour, thickness, cv::LINE_AA, kShift);
  cv::addWeighted(line, alpha, roi, 1.0 - alpha, 0.0, roi);
}

}  // namespace

Eigen::Isometry3d look_at(const Eigen::Vector3d& from, const Eigen::Vector3d& at) {
  const Eigen::Vector3d z = (at - from).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();  // world down × forward
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = from;
  return T;
}

bool project(const CameraIntrinsics& k, const Eigen::Isometry3d& world_T_camera, const Eigen::Vector3d& p,
             Eigen::Vector2d* pixel) {
  const Eigen::Vector3d c = world_T_camera.inverse() * p;
  if (c.z() < kMinDepth) return false;
  *pixel = Eigen::Vector2d(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
  return true;
}

// ---- ChaseView ------------------------------------------------------------------------------

ChaseView::ChaseView(int width, int height, double hfov_deg, const Model& drone, const Model& ball)
    : renderer_(chase_settings(width, height, hfov_deg)), ball_(ball) {
  drone_model_ = renderer_.add_model(drone);
}

int ChaseView::ball_model(double radius) {
  for (const auto& [r, handle] : ball_models_)
    if (r == radius) return handle;
  ball_models_.emplace_back(radius, renderer_.add_model(ball_.scaled_to_radius(radius)));
  return ball_models_.back().second;
}

void ChaseView::render(const VideoState& s, const Eigen::Isometry3d& world_T_camera, cv::Mat* bgr) {
  scene_.items.clear();
  scene_.world_T_camera = world_T_camera;
  SceneItem drone;
  drone.model = drone_model_;
  drone.world_T_item = s.world_T_body;
  scene_.items.push_back(drone);
  for (const auto& [p, r] : s.targets) {
    SceneItem item;
    item.model = ball_model(r);
    item.world_T_item.translation() = p;
    scene_.items.push_back(item);
  }
  for (const VideoBall& b : s.balls) {
    SceneItem item;
    item.model = ball_model(b.radius);
    item.world_T_item = b.world_T_ball;
    scene_.items.push_back(item);
  }
  renderer_.render(scene_, bgr, nullptr);
}

// ---- ChaseCamera ----------------------------------------------------------------------------

ChaseCamera::ChaseCamera(const CameraIntrinsics& k, const ChaseCameraSettings& settings) : settings_(settings) {
  // 70 % of the narrower half field of view: the drone stays well inside the frame.
  const double half_fov = std::min(std::atan(0.5 * k.width / k.fx), std::atan(0.5 * k.height / k.fy));
  max_turn_rad_ = 0.7 * half_fov;
}

Eigen::Vector3d ChaseCamera::desired_position(const VideoState& s) const {
  const Eigen::Vector3d forward = horizontal_heading(s.world_T_body);
  const Eigen::Vector3d right = Eigen::Vector3d::UnitZ().cross(forward);  // down × forward (NED)
  const Eigen::Vector3d up = -Eigen::Vector3d::UnitZ();
  const double a = settings_.azimuth_deg * M_PI / 180.0, e = settings_.elevation_deg * M_PI / 180.0;
  const Eigen::Vector3d direction = std::cos(e) * (-std::cos(a) * forward + std::sin(a) * right) + std::sin(e) * up;
  return s.world_T_body.translation() + settings_.distance * direction;
}

// The ball nearest the drone among those within ball_range that are still beyond it as the camera
// sees it (one that has passed flies toward the camera and would swing the view around).
const VideoBall* ChaseCamera::incoming_ball(const VideoState& s, const Eigen::Vector3d& camera) const {
  const Eigen::Vector3d drone = s.world_T_body.translation();
  const VideoBall* best = nullptr;
  double best_distance = settings_.ball_range;
  for (const VideoBall& b : s.balls) {
    const Eigen::Vector3d p = b.world_T_ball.translation();
    const double distance = (p - drone).norm();
    if (distance < best_distance && (p - drone).dot(drone - camera) > 0.0) {
      best = &b;
      best_distance = distance;
    }
  }
  return best;
}

Eigen::Vector3d ChaseCamera::desired_aim(const VideoState& s, const Eigen::Vector3d& camera) const {
  const Eigen::Vector3d drone = s.world_T_body.translation();
  const VideoBall* ball = incoming_ball(s, camera);
  if (!ball) return drone;
  const Eigen::Vector3d to_drone = (drone - camera).normalized();
  const Eigen::Vector3d to_ball = (ball->world_T_ball.translation() - camera).normalized();
  const Eigen::Vector3d axis = to_drone.cross(to_ball);
  if (axis.norm() < 1e-6) return drone;
  const double angle = std::atan2(axis.norm(), to_drone.dot(to_ball));
  const double turn = std::min(settings_.ball_share * angle, max_turn_rad_);
  return camera + (drone - camera).norm() * (Eigen::AngleAxisd(turn, axis.normalized()) * to_drone);
}

const Eigen::Isometry3d& ChaseCamera::update(const VideoState& s) {
  const Eigen::Vector3d position = desired_position(s);
  if (!started_) {
    position_ = position;
    aim_ = desired_aim(s, position_);
    started_ = true;
  } else {
    // The position follows slowly (the drone's motion shows against the scene), the aim faster
    // (the drone stays in the frame while it dodges at a metre per second or so).
    const double dt = s.t - t_;
    position_ += smoothing(dt, settings_.time_constant) * (position - position_);
    aim_ += smoothing(dt, 0.5 * settings_.time_constant) * (desired_aim(s, position_) - aim_);
  }
  t_ = s.t;
  world_T_camera_ = look_at(position_, aim_);
  return world_T_camera_;
}

// ---- BallTrail ------------------------------------------------------------------------------

const cv::Scalar BallTrail::kColour(255, 60, 240);

void BallTrail::add(const VideoState& s) {
  t_ = s.t;
  std::vector<Trail> kept;
  for (const VideoBall& b : s.balls) {
    auto it = std::find_if(trails_.begin(), trails_.end(), [&](const Trail& tr) { return tr.id == b.id; });
    Trail trail = it != trails_.end() ? std::move(*it) : Trail{b.id, b.radius, {}};
    if (!trail.samples.empty() && trail.samples.back().t >= s.t) trail.samples.pop_back();  // a repeated instant
    trail.samples.push_back({s.t, b.world_T_ball.translation()});
    while (trail.samples.front().t < s.t - kWindow - 1e-9) trail.samples.pop_front();
    kept.push_back(std::move(trail));
  }
  trails_ = std::move(kept);  // a ball no longer in flight takes its trail with it
}

void BallTrail::draw(cv::Mat bgr, const CameraIntrinsics& k, const Eigen::Isometry3d& world_T_camera) const {
  const Eigen::Isometry3d camera_T_world = world_T_camera.inverse();
  for (const Trail& trail : trails_) {
    for (std::size_t i = 1; i < trail.samples.size(); ++i) {
      const Eigen::Vector3d c0 = camera_T_world * trail.samples[i - 1].p, c1 = camera_T_world * trail.samples[i].p;
      if (c0.z() < kMinDepth || c1.z() < kMinDepth) continue;
      cv::Point2d a(k.fx * c0.x() / c0.z() + k.cx, k.fy * c0.y() / c0.z() + k.cy);
      cv::Point2d b(k.fx * c1.x() / c1.z() + k.cx, k.fy * c1.y() / c1.z() + k.cy);
      if (i + 1 == trail.samples.size()) {
        // The newest segment stops at the ball's rim: the line must not cover the ball itself.
        const double rim = k.fx * trail.radius / c1.z(), length = cv::norm(b - a);
        if (length <= rim) continue;
        b = b + (a - b) * (rim / length);
      }
      const double age = t_ - trail.samples[i].t;
      const double alpha = std::clamp(0.9 * (1.0 - age / kWindow), 0.15, 0.9);
      blend_line(bgr, a, b, kColour, alpha, 3);
    }
  }
}

}  // namespace rvs::engine

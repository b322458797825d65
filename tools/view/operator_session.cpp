// The operator's actions, recorded and written back as a scenario (see operator_session.hpp).
#include "operator_session.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "engine/sim/ballistics.hpp"

namespace rvs::view {
namespace {

constexpr double kTick = 1e-3;  // s: the simulation's step, where events fire
constexpr const char* kThrowName = "operator throw";
constexpr const char* kPushName = "operator push";

// The ball every operator throw uses: ThrowSpec's default, so that the saved throw{} (which names
// no ball keys) flies the same ball.
engine::BallFlight default_flight() { return engine::flight_of(engine::ThrowSpec{}.ball); }

// The shortest of %.15g … %.17g that reads back as the very same double (Lua's tonumber is
// strtod): the replay gets exactly the recorded value, and 0.1 stays 0.1 in the file.
std::string number(double x) {
  char text[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, x);
    if (std::strtod(text, nullptr) == x) break;
  }
  return text;
}

std::string vec3(const Eigen::Vector3d& v) { return "{" + number(v.x()) + ", " + number(v.y()) + ", " + number(v.z()) + "}"; }

// at(t) fires on tick llround(t / 1 ms): three decimals name the tick exactly.
std::string at_time(std::int64_t tick) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", static_cast<double>(tick) * kTick);
  return text;
}

}  // namespace

OperatorScript::OperatorScript(engine::ScenarioScript* script) : script_(script) {
  // A session's worth of actions without growing in the loop.
  pending_.reserve(16);
  recorded_.reserve(1024);
}

void OperatorScript::request_throw(const Eigen::Vector3d& world_from, double speed) {
  OperatorAction a;
  a.kind = OperatorAction::Kind::kThrow;
  a.world_from = world_from;
  a.world_velocity = Eigen::Vector3d(speed, 0.0, 0.0);  // the speed, aimed when it takes effect
  pending_.push_back(a);
}

void OperatorScript::request_push(const Eigen::Vector3d& world_force, double duration) {
  OperatorAction a;
  a.kind = OperatorAction::Kind::kPush;
  a.world_force = world_force;
  a.duration = duration;
  pending_.push_back(a);
}

void OperatorScript::on_tick(double t, engine::SimulationControl& sim) {
  for (OperatorAction a : pending_) {
    a.tick = std::llround(t / kTick);
    try {
      if (a.kind == OperatorAction::Kind::kThrow) {
        // Aimed now, at the drone where it is at this tick; the explicit velocity is what replays.
        a.world_velocity = engine::aim_throw(a.world_from, sim.drone_position(), a.world_velocity.x(), default_flight());
        engine::ThrowSpec th;
        th.world_from = a.world_from;
        th.at_drone = false;
        th.world_velocity = a.world_velocity;
        sim.throw_ball(th, kThrowName);
      } else {
        engine::ForceDisturbance f;
        f.force = a.world_force;
        f.frame = engine::Frame::kWorld;
        f.duration = a.duration;
        sim.push(f, kPushName);
      }
      recorded_.push_back(a);
      rejection_.clear();
    } catch (const std::invalid_argument& e) {
      // The operator asked for something impossible (a throw too slow to reach): nothing happened,
      // so nothing is recorded, and the run goes on.
      rejection_ = e.what();
    }
  }
  pending_.clear();
  if (script_) script_->on_tick(t, sim);
}

std::vector<std::pair<std::string, double>> OperatorScript::parameters() const {
  return script_ ? script_->parameters() : std::vector<std::pair<std::string, double>>{};
}

std::string session_scenario(const std::string& original_text, const std::string& original_path,
                             const std::vector<OperatorAction>& actions) {
  std::ostringstream out;
  out << "-- A session of `rvs view` on " << original_path << ": the operator's " << actions.size()
      << " action" << (actions.size() == 1 ? "" : "s")
      << " at the 1 ms ticks where they took effect,\n"
         "-- with explicit velocities and world forces, then the original scenario unchanged. They come first\n"
         "-- because they fired first within their tick; `rvs run` on this file replays the session.\n";
  for (const OperatorAction& a : actions) {
    out << "at(" << at_time(a.tick) << ", function() ";
    if (a.kind == OperatorAction::Kind::kThrow) {
      out << "throw{ from = " << vec3(a.world_from) << ", velocity = " << vec3(a.world_velocity) << ", name = \""
          << kThrowName << "\" }";
    } else {
      out << "push{ force = " << vec3(a.world_force) << ", frame = \"world\", duration = " << number(a.duration) << ", name = \""
          << kPushName << "\" }";
    }
    out << " end)\n";
  }
  out << "-- ---- " << original_path << " ----\n" << original_text;
  if (!original_text.empty() && original_text.back() != '\n') out << "\n";
  return out.str();
}

Eigen::Vector3d throw_origin(const Eigen::Vector3d& world_eye, const Eigen::Vector3d& world_ray,
                             const Eigen::Vector3d& world_drone, double radius) {
  const Eigen::Vector3d d = world_ray.normalized();
  const Eigen::Vector3d m = world_eye - world_drone;
  // |m + s d|² = r²: s² + 2 b s + c = 0.
  const double b = m.dot(d), c = m.squaredNorm() - radius * radius;
  const double disc = b * b - c;
  Eigen::Vector3d p;
  if (disc >= 0.0) {
    const double s_out = -b + std::sqrt(disc);  // where the ray leaves the sphere
    p = s_out > 0.0 ? Eigen::Vector3d(world_eye + s_out * d) : Eigen::Vector3d(world_drone + radius * (-d));
  } else {
    const Eigen::Vector3d nearest = world_eye + std::max(0.0, -b) * d;  // on the ray, nearest the drone
    p = world_drone + radius * (nearest - world_drone).normalized();
  }
  p.z() = std::min(p.z(), -0.1);  // NED: z < 0 is above the ground
  return p;
}

Eigen::Vector3d horizontal_push(const Eigen::Isometry3d& world_T_body, int body_x, int body_y, double force) {
  const Eigen::Vector3d forward = world_T_body.linear().col(0);
  const double yaw = std::atan2(forward.y(), forward.x());
  const Eigen::Vector3d x(std::cos(yaw), std::sin(yaw), 0.0), y(-std::sin(yaw), std::cos(yaw), 0.0);
  const Eigen::Vector3d dir = body_x * x + body_y * y;
  return dir.norm() > 0.0 ? Eigen::Vector3d(force * dir.normalized()) : Eigen::Vector3d::Zero();
}

}  // namespace rvs::view

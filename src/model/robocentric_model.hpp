// The robocentric models of the paper: hover with one target (1), with two targets (2), and
// avoidance (5), in continuous form, as the discrete step (8)/(10), and the analytic Jacobians of
// the error system (19). One implementation serves every layout: each Part has its own dynamics.
#pragma once

#include <Eigen/Core>

#include "manifold/so3.hpp"
#include "manifold/state.hpp"

namespace rvs {

/// The kinematic input of the models: body rate (rad/s, B) and specific force (m/s², B). The IMU
/// measures both (after bias removal); the MPC commands ω and a = -a_T e3.
struct BodyInput {
  Vec3 body_rate = Vec3::Zero();
  Vec3 specific_force = Vec3::Zero();
};

/// MPC input u = (ω_x, ω_y, ω_z, a_T) as a model input (a = -a_T e3, thrust along -z_B).
inline BodyInput body_input_from_command(const Vec4& u) {
  return {u.head<3>(), Vec3(0.0, 0.0, -u[3])};
}

template <class L>
struct RobocentricModel {
  static_assert(L::has(Part::kV) && L::has(Part::kG), "every robocentric model carries v and g");
  static_assert(L::has(Part::kPObs) == L::has(Part::kVObs), "an obstacle has position and velocity");
  using State = ManifoldState<L>;
  static constexpr int kN = L::kTangentDim;
  using Ambient = typename State::Ambient;
  using MatX = Eigen::Matrix<double, kN, kN>;
  /// Jacobian with respect to the body input: columns 0–2 body rate, 3–5 specific force.
  using MatIn = Eigen::Matrix<double, kN, 6>;
  using MatU = Eigen::Matrix<double, kN, 4>;

  /// ẋ in ambient coordinates, Eqs. (1), (2), (5); biases are constant (their noise is the filter's).
  static Ambient derivative(const State& s, const BodyInput& in) {
    const Vec3 w = in.body_rate;
    const Vec3 v = s[Part::kV];
    const Vec3 g = s[Part::kG];
    Ambient dx = Ambient::Zero();
    for (Part p : L::kOrder) {
      const Vec3 xp = s[p];
      auto out = dx.template segment<3>(L::ambient(p));
      switch (p) {
        case Part::kP: out = -w.cross(xp) - v; break;
        case Part::kV: out = -w.cross(xp) + in.specific_force + g; break;
        case Part::kPObs: out = -w.cross(xp) - (v - part<Part::kVObs>(s)); break;
        case Part::kVObs: out = -w.cross(xp) + g; break;
        case Part::kG:
        case Part::kR: out = -w.cross(xp); break;
        case Part::kBg:
        case Part::kBa: break;
      }
    }
    return dx;
  }

  /// x_{k+1} = x_k ⊕ (Δt f(x_k, u_k)), Eqs. (8), (10): Euler on vectors, exact rotation on spheres.
  static State step(const State& s, const BodyInput& in, double dt) {
    const Mat3 R = so3::Exp(-dt * in.body_rate);
    const Ambient dx = derivative(s, in);
    State out;
    for (Part p : L::kOrder) {
      const int a = L::ambient(p);
      if (geometry_of(p) == Geometry::kSphere) {
        out.x.template segment<3>(a) = R * s.x.template segment<3>(a);
      } else {
        out.x.template segment<3>(a) = s.x.template segment<3>(a) + dt * dx.template segment<3>(a);
      }
    }
    return out;
  }

  /// Jacobians of δx_{k+1} = (x ⊕ Δt f(x, u)) ⊟ (x̄ ⊕ Δt f(x̄, ū)) at δx = 0, δu = 0 (Eq. (19)),
  /// with x = x̄ ⊞ δx. F_in is with respect to (body rate, specific force).
  static void step_jacobians(const State& s, const BodyInput& in, double dt, MatX* F_x, MatIn* F_in) {
    const Vec3 w = in.body_rate;
    const Mat3 I = Mat3::Identity();
    const Mat3 rot_part = I - dt * so3::hat(w);  // d(x + Δt(-ω × x))/dx
    const Mat3 R = so3::Exp(-dt * w);
    const Mat3 Jr = so3::right_jacobian(-dt * w);
    const int tg = L::tangent(Part::kG);
    const Vec3 g = s[Part::kG];
    const Mat32 dg_dtangent = s2::boxplus_jacobian(g);  // d(ḡ ⊞ δg)/dδg = -[ḡ]× B(ḡ)

    F_x->setZero();
    F_in->setZero();
    for (Part p : L::kOrder) {
      const int t = L::tangent(p);
      const Vec3 xp = s[p];
      if (geometry_of(p) == Geometry::kSphere) {
        sphere_jacobians(xp, R, Jr, dt, t, F_x, F_in);
        continue;
      }
      // Vector parts: x₊ = x + Δt(-ω × x + …); d(-ω × x)/dω = hat(x).
      auto row = [&](Part q) { return F_x->template block<3, 3>(t, L::tangent(q)); };
      switch (p) {
        case Part::kP:
          row(Part::kP) = rot_part;
          row(Part::kV) = -dt * I;
          F_in->template block<3, 3>(t, 0) = dt * so3::hat(xp);
          break;
        case Part::kV:
          row(Part::kV) = rot_part;
          F_x->template block<3, 2>(t, tg) = dt * dg_dtangent;
          F_in->template block<3, 3>(t, 0) = dt * so3::hat(xp);
          F_in->template block<3, 3>(t, 3) = dt * I;
          break;
        case Part::kPObs:
          row(Part::kPObs) = rot_part;
          row(Part::kV) = -dt * I;
          if constexpr (L::has(Part::kVObs)) row(Part::kVObs) = dt * I;
          F_in->template block<3, 3>(t, 0) = dt * so3::hat(xp);
          break;
        case Part::kVObs:
          row(Part::kVObs) = rot_part;
          F_x->template block<3, 2>(t, tg) = dt * dg_dtangent;
          F_in->template block<3, 3>(t, 0) = dt * so3::hat(xp);
          break;
        case Part::kBg:
        case Part::kBa:
          row(p) = I;
          break;
        case Part::kG:
        case Part::kR:
          break;  // spheres handled above
      }
    }
  }

  /// A second-order step for the filter's 400 Hz propagation. For ω and f held over the step the
  /// body-frame solution is x₊ = Exp(-Δt ω) y, with y the motion in the frame of t_k, where g is
  /// fixed and f turns with the body: ∫ Exp(ωτ) f dτ = Δt J_l(Δt ω) f ≈ Δt (f + ½Δt ω × f).
  /// Euler (8) drops ½Δt²(ω × f + 2 ω × g) per step, which at 400 Hz over seconds exceeds a good
  /// accelerometer's noise and made the filter overconfident (see tests/estimation). The MPC keeps
  /// the paper's Euler model at 50 Hz.
  static State step_second_order(const State& s, const BodyInput& in, double dt) {
    const Mat3 R = so3::Exp(-dt * in.body_rate);
    State out;
    for (Part p : L::kOrder) {
      const int a = L::ambient(p);
      if (geometry_of(p) == Geometry::kSphere) {
        out.x.template segment<3>(a) = R * s.x.template segment<3>(a);
      } else if (p == Part::kBg || p == Part::kBa) {
        out.x.template segment<3>(a) = s.x.template segment<3>(a);
      } else {
        out.x.template segment<3>(a) = R * pre_rotation(s, in, dt, p);
      }
    }
    return out;
  }

  /// Jacobians of step_second_order, as step_jacobians does for (8).
  static void step_second_order_jacobians(const State& s, const BodyInput& in, double dt, MatX* F_x,
                                          MatIn* F_in) {
    const Mat3 I = Mat3::Identity();
    const Mat3 R = so3::Exp(-dt * in.body_rate);
    const Mat3 Jr = so3::right_jacobian(-dt * in.body_rate);
    const int tg = L::tangent(Part::kG);
    const Mat32 dg = s2::boxplus_jacobian(s[Part::kG]);
    const double h2 = 0.5 * dt * dt;
    F_x->setZero();
    F_in->setZero();
    for (Part p : L::kOrder) {
      const int t = L::tangent(p);
      const Vec3 xp = s[p];
      if (geometry_of(p) == Geometry::kSphere) {
        sphere_jacobians(xp, R, Jr, dt, t, F_x, F_in);
        continue;
      }
      if (p == Part::kBg || p == Part::kBa) {
        F_x->template block<3, 3>(t, t) = I;
        continue;
      }
      // x₊ = R y: ∂/∂(state) = R ∂y/∂(state); ∂/∂ω = Δt R [y]× J_r(-Δt ω) + R ∂y/∂ω; ∂/∂f = R ∂y/∂f.
      const Vec3 y = pre_rotation(s, in, dt, p);
      const Mat3 W = so3::hat(in.body_rate), Fh = so3::hat(in.specific_force);
      const double h3 = dt * dt * dt / 6.0;
      auto col = [&](Part q) { return F_x->template block<3, 3>(t, L::tangent(q)); };
      F_in->template block<3, 3>(t, 0) = dt * R * so3::hat(y) * Jr;
      col(p) = R;
      switch (p) {
        case Part::kP:
        case Part::kPObs:
          // y ∋ -½Δt² f - (Δt³/6) ω × f
          col(Part::kV) = -dt * R;
          if (p == Part::kP) F_x->template block<3, 2>(t, tg) = -h2 * R * dg;
          else if constexpr (L::has(Part::kVObs)) col(Part::kVObs) = dt * R;
          F_in->template block<3, 3>(t, 0) += h3 * R * Fh;
          F_in->template block<3, 3>(t, 3) = -R * (h2 * I + h3 * W);
          break;
        case Part::kV:
          // y ∋ Δt f + ½Δt² ω × f
          F_x->template block<3, 2>(t, tg) = dt * R * dg;
          F_in->template block<3, 3>(t, 0) -= h2 * R * Fh;
          F_in->template block<3, 3>(t, 3) = R * (dt * I + h2 * W);
          break;
        case Part::kVObs:
          F_x->template block<3, 2>(t, tg) = dt * R * dg;
          break;
        default:
          break;
      }
    }
  }

  /// Jacobian with respect to the MPC input u = (ω, a_T): a = -a_T e3.
  static MatU command_jacobian(const MatIn& F_in) {
    MatU F_u;
    F_u.template leftCols<3>() = F_in.template leftCols<3>();
    F_u.col(3) = -F_in.col(5);
    return F_u;
  }

 private:
  // Sphere parts rotate exactly in both schemes: with R = Exp(-Δt ω̄),
  // δx₊ = B(x̄₊)ᵀ R B(x̄) δx - Δt B(x̄₊)ᵀ R J_r(-Δt ω̄) δω (x̄₊ = R x̄).
  static void sphere_jacobians(const Vec3& xp, const Mat3& R, const Mat3& Jr, double dt, int t, MatX* F_x,
                               MatIn* F_in) {
    const Eigen::Matrix<double, 2, 3> BnR = s2::basis(R * xp).transpose() * R;
    F_x->template block<2, 2>(t, t) = BnR * s2::basis(xp);
    F_in->template block<2, 3>(t, 0) = -dt * BnR * Jr;
  }

  // A part other parts' dynamics refer to, or zero where the layout lacks it (those branches are
  // never taken; this keeps them well-formed for every layout).
  template <Part Q>
  static Vec3 part(const State& s) {
    if constexpr (L::has(Q)) return s[Q];
    else return Vec3::Zero();
  }

  // y of step_second_order, the motion over the step in the body frame of t_k: the drone
  // accelerates with g (fixed there) plus f (turning with the body), the ball with g alone, so a
  // static target moves by -(drone motion) and the ball relative to the drone by -(f part).
  static Vec3 pre_rotation(const State& s, const BodyInput& in, double dt, Part p) {
    const Vec3 f = in.specific_force;
    const Vec3 wf = in.body_rate.cross(f);
    const Vec3 g = s[Part::kG];
    const double h2 = 0.5 * dt * dt, h3 = dt * dt * dt / 6.0;
    switch (p) {
      case Part::kP: return s[p] - dt * s[Part::kV] - h2 * (f + g) - h3 * wf;
      case Part::kV: return s[p] + dt * (f + g) + h2 * wf;
      case Part::kPObs: return s[p] + dt * (part<Part::kVObs>(s) - s[Part::kV]) - h2 * f - h3 * wf;
      case Part::kVObs: return s[p] + dt * g;
      default: return s[p];
    }
  }
};

}  // namespace rvs

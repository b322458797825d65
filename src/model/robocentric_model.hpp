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
        case Part::kPObs: out = -w.cross(xp) - (v - s[Part::kVObs]); break;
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
        // δx₊ = B(x̄₊)ᵀ R B(x̄) δx - Δt B(x̄₊)ᵀ R J_r(-Δt ω̄) δω (derivation in s2.hpp's chart terms).
        const Mat32 B = s2::basis(xp);
        const Eigen::Matrix<double, 2, 3> BnR = s2::basis(R * xp).transpose() * R;
        F_x->template block<2, 2>(t, t) = BnR * B;
        F_in->template block<2, 3>(t, 0) = -dt * BnR * Jr;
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
          row(Part::kVObs) = dt * I;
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

  /// Jacobian with respect to the MPC input u = (ω, a_T): a = -a_T e3.
  static MatU command_jacobian(const MatIn& F_in) {
    MatU F_u;
    F_u.template leftCols<3>() = F_in.template leftCols<3>();
    F_u.col(3) = -F_in.col(5);
    return F_u;
  }
};

}  // namespace rvs

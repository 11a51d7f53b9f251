// The 2-DoF prediction model of the paper (eq. (3)-(6)) for one direction (x sagittal or y
// lateral: the same code, different parameters and trajectories).
//
// Planar, in the T frame of the direction: horizontal axis x (along the T frame's heading for
// the sagittal direction, to its left for the lateral one), vertical axis zeta, origin on the
// ground. Three point masses j in {body, foot 0, foot 1} follow known trajectories
// r_j = (x_j, zeta_j) in the T frame (the plan plus the modifications). The model's DoFs are
//   q = [z, phi]: the T frame's vertical translation [m] and its inclination [rad],
// positive phi moving points above the origin towards +x (so a body that falls forward has
// phi > 0). A point r = (x, zeta) of the T frame is at (eq. (4))
//   p = (x cos(phi) + zeta sin(phi),  z - x sin(phi) + zeta cos(phi))
// in the inertial frame. Each foot has one point contact at its point (eq. (3)), or with
// contact_half_span > 0 two, at x_i +- span (a finite foot: its heel and toe):
//   dz_i = z - x_i sin(phi) + zeta_i cos(phi),
//   lambda_i = max(0, -k_c (dz_i - z_0) - d_c d/dt dz_i)          (vertical, unilateral)
// and the local stabilization acts as a torque on phi (eq. (5)'s T_s):
//   T_s = sat(-K_p phi - K_d phidot)  saturated at +-(sum_i lambda_i) d_edge,
// the finite foot's largest torque (vertical force times the distance from the sole centre
// to its edge). With the mass matrix and the nonlinear terms of the three masses (Lagrange,
// upper body inertia Theta about its point) the equations of motion are
//   M(q, t) qddot + h(q, qdot, t) = lambda_p + [0, T_s + tau_ext]            (5), (6)
// with lambda_p = sum_i (d dz_i / dq)^T lambda_i and tau_ext an external torque on phi (the
// observer's disturbance state). Horizontal translation is not a DoF (the paper's choice).
//
// acceleration() also returns the exact partial derivatives of qddot with respect to the
// state [z, phi, zdot, phidot], each mass's (x, xdot, xddot) and tau_ext, for the branch in
// force (active contacts, saturated or not): the MPC's discrete adjoint and the observer's
// EKF use them. No allocation.
#pragma once

#include <Eigen/Core>
#include <array>

#include "lola/config/config.hpp"

namespace lola::mpc_stabilizer {

/// The model's physical parameters for one direction (DESIGN.md section 6: derived from the
/// robot model and identified against the simulator; config/mpc_stabilizer.yaml).
struct ModelParameters {
  double body_mass = 54.0;             // m_b = M - 2 m_f [kg]
  double foot_mass = 3.0;              // m_f, each foot [kg]
  double body_inertia = 6.0;           // Theta of the upper body about its point [kg m^2]
  double contact_stiffness = 1.0e5;    // k_c per foot contact [N/m]
  double contact_damping = 3.0e3;      // d_c per foot contact [N s/m]
  double contact_rest_length = 0.0;    // z_0: a contact engages below it [m]
  // 0: one contact at the foot's point (the paper); > 0: two, at +-this along the direction
  // (heel and toe, or the sole's edges), each with k_c, d_c: a finite foot [m].
  double contact_half_span = 0.0;
  double stabilization_kp = 800.0;     // K_p of T_s [N m/rad]
  double stabilization_kd = 150.0;     // K_d of T_s [N m s/rad]
  double stabilization_lever = 0.08;   // d_edge: |T_s| <= d_edge * sum(lambda) [m]
  double gravity = 9.81;               // [m/s^2]
  template <class V>
  void visit(V& v) {
    v.field("body_mass", body_mass, "m_b [kg]", config::Range{1.0, 1000.0});
    v.field("foot_mass", foot_mass, "m_f per foot [kg]", config::Range{0.0, 100.0});
    v.field("body_inertia", body_inertia, "Theta [kg m^2]", config::Range{0.0, 1000.0});
    v.field("contact_stiffness", contact_stiffness, "k_c [N/m]", config::Range{1.0, 1e8});
    v.field("contact_damping", contact_damping, "d_c [N s/m]", config::Range{0.0, 1e6});
    v.field("contact_rest_length", contact_rest_length, "z_0 [m]", config::Range{-0.1, 0.1});
    v.field("contact_half_span", contact_half_span, "contacts at +-this per foot, 0: one [m]",
            config::Range{0.0, 0.5});
    v.field("stabilization_kp", stabilization_kp, "K_p [N m/rad]", config::Range{0.0, 1e6});
    v.field("stabilization_kd", stabilization_kd, "K_d [N m s/rad]", config::Range{0.0, 1e5});
    v.field("stabilization_lever", stabilization_lever, "d_edge [m]", config::Range{0.0, 1.0});
    v.field("gravity", gravity, "[m/s^2]", config::Range{0.0, 100.0});
  }
};

/// A point mass's known motion in the T frame at one instant.
struct MassMotion {
  double x = 0.0, xd = 0.0, xdd = 0.0;           // horizontal [m], [m/s], [m/s^2]
  double zeta = 0.0, zetad = 0.0, zetadd = 0.0;  // vertical [m], [m/s], [m/s^2]
};

/// Everything time-varying the model needs at one instant.
struct ModelInputs {
  MassMotion body;
  std::array<MassMotion, 2> feet;
  double external_torque = 0.0;  // tau_ext on phi [N m]
};

/// Index of a mass in ModelPartials::mass.
inline constexpr int kBodyMass = 0;
inline constexpr int kFootMass0 = 1;  // foot i is mass 1 + i

/// d qddot / d(...) at one instant, for the branch in force.
struct ModelPartials {
  Eigen::Matrix<double, 2, 4> state;            // w.r.t. [z, phi, zdot, phidot]
  std::array<Eigen::Matrix<double, 2, 3>, 3> mass;  // w.r.t. mass j's (x, xdot, xddot)
  Eigen::Vector2d torque;                        // w.r.t. tau_ext
};

/// Which branch the model was in (contacts, saturation) and its forces.
struct ContactState {
  std::array<bool, 2> active{false, false};  // any contact of the foot
  std::array<double, 2> force{0.0, 0.0};     // lambda of the foot (sum of its contacts) [N]
  uint8_t points = 0;                        // bit 2 i + j: contact j of foot i active
  double stabilization_torque = 0.0;      // T_s [N m]
  bool saturated = false;
  double total_force() const { return force[0] + force[1]; }
};

class PredictionModel {
 public:
  explicit PredictionModel(const ModelParameters& parameters) : p_(parameters) {}
  const ModelParameters& parameters() const { return p_; }
  double total_mass() const { return p_.body_mass + 2.0 * p_.foot_mass; }

  /// qddot = [zddot, phiddot] at state s = [z, phi, zdot, phidot].
  Eigen::Vector2d acceleration(const Eigen::Vector4d& s, const ModelInputs& in,
                               ContactState* contacts = nullptr) const;
  /// The same, with the partial derivatives (module comment).
  Eigen::Vector2d acceleration(const Eigen::Vector4d& s, const ModelInputs& in,
                               ModelPartials& d, ContactState* contacts = nullptr) const;

  /// The inertial horizontal position of the whole model's centre of mass minus the one it
  /// has upright (phi = 0), and its rate: the predicted CoM error the heuristic (21) uses.
  Eigen::Vector2d com_error(const Eigen::Vector4d& s, const ModelInputs& in) const;

  /// acceleration() with (kPartials, d != nullptr) or without the partials; defined inline in
  /// src/prediction_model_equations.hpp for the solver's Euler loop (elsewhere: acceleration()).
  template <bool kPartials>
  Eigen::Vector2d evaluate(const Eigen::Vector4d& s, const ModelInputs& in, ModelPartials* d,
                           ContactState* contacts) const;

 private:
  ModelParameters p_;
};

}  // namespace lola::mpc_stabilizer

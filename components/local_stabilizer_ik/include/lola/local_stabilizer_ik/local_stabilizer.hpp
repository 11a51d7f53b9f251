// Local stabilization by hybrid force/position control (paper section III-B; LOLA's ref. [4],
// Buschmann, Lohmeier, Ulbrich: "Biped walking control based on hybrid position/force
// control", IROS 2009): from the measured inclination and the foot force/torque sensors it
// modifies the stance feet's orientation and, in double support, their height difference.
// Its output is added to the IK's foot targets.
//
// Per tick:
// 1. Ideal contact: total normal force F = M (g + cddot_z), ideal ZMP from the planned CoM
//    motion, p_zmp = c_xy - (c_z - z_ground) / (g + cddot_z) cddot_xy (z_ground: mean height
//    of the planned stance soles).
// 2. Inclination control: a PD law on the inclination error, the restoring torque on the
//    robot about the ideal ZMP (W x, y axes; torques below are those the ground exerts on
//    the robot, the sensors' sign):
//      dT = -sat(K_p (phi_m - phi_d) + K_d (phidot_m - phidot_d), T_max)    [N m]
//    phi_d, phidot_d: the inclination of the planned upper-body orientation. dT moves the
//    desired centre of pressure to p_d = p_zmp + (-dT_y, dT_x) / F: leaning forward (phi_y > 0)
//    gives dT_y < 0 and a CoP in front of the ideal ZMP, which pushes the upper body back.
// 3. Distribution over the stance feet. Single support: all on the stance foot. Double
//    support: p_d is projected onto the segment between the sole centres, p_s = p_r +
//    alpha (p_l - p_r), alpha in [0, 1]; the desired normal forces are F_l = alpha N, F_r =
//    (1 - alpha) N, with N the measured total normal force (the distribution is the
//    controlled quantity, its total follows the robot's real load); the residual offset
//    p_d - p_s is given to both feet's CoPs. Each foot's desired torque about its sole centre,
//    in sole axes, is tau_d = (y f_m, -x f_m) for its desired CoP (x, y) kept within the sole
//    rectangle less a margin, at the foot's measured normal force f_m: the torque loop (4)
//    tracks the CoP at the load the foot has, the height loop (5) the load itself.
// 4. Foot torque control (admittance), per stance foot i and sole axis a (x roll, y pitch):
//      ddelta_a/dt = sat((tau_m,a - tau_d,a) / D_a - delta_a / T_rot, ratemax_a),
//      |delta_a| <= delta_max,a
//    delta: rotation of the sole about its own x, y axes (through the sole centre). Rotating
//    the sole by +delta_y (toes down) moves the CoP forward, i.e. lowers tau_y; hence the
//    torque excess drives delta. D_a [N m s/rad] sets the admittance; the leak 1 / T_rot
//    returns delta to zero without a torque error and bounds the drift a sensor bias causes.
//    A foot not in contact (planned and measured, sensor valid and finite) only leaks.
// 5. Force distribution control in double support (both feet in contact as in 4), on the
//    height difference h = dz_l - dz_r (left sole up relative to the right):
//      dh/dt = sat((dF_m - dF_d) / D_z - h / T_z, hratemax), |h| <= h_max,
//    dF = F_l - F_r (normal forces): an overloaded left foot is raised. The feet are moved by
//    +h/2 and -h/2 along W z. Outside double support h only leaks.
// 5b. Swing foot placement feedback: the IK's world is the plan's, but the real robot is
//    tilted against it (sole compliance, the foot rotations of step 4) and its drives
//    deflect under load, so the swing foot would land centimetres away from where the IK
//    puts it, early or late - enough to miss the whole double support. The real swing sole
//    relative to the stance sole follows from the measured joint angles and the measured
//    inclination (the IMU's tilt, the plan's heading):
//      r_real = p_swing(q_m, R_m) - p_stance(q_m, R_m)
//    and the swing target carries a correction c that drives the real foot to the target:
//      dc/dt = (p_target - p_stance_target - r_real) / T_p,   |c| <= c_max,
//    while a foot swings over the other; once both are planned down c fades out with the
//    time constant placement_fade_time (slowly: the foot carries load by then).
// 6. Fade: the output is s (delta, h) with s rising or falling smoothly (C1 smoothstep) over
//    the fade time when local stabilization is switched on or off; the integrators keep
//    running, so switching is continuous.
// No allocation in step().
#pragma once

#include <Eigen/Core>
#include <array>

#include "lola/config/config.hpp"
#include "lola/local_stabilizer_ik/task_targets.hpp"
#include "lola/model/kinematics.hpp"
#include "lola/model/robot_description.hpp"

namespace lola::local_stabilizer_ik {

/// A parameter per horizontal axis: {x: about x (roll, lateral), y: about y (pitch,
/// sagittal)}, as lola_msgs' inclination order.
struct AxisPair {
  double x = 0.0;
  double y = 0.0;
  Eigen::Vector2d vector() const { return {x, y}; }
  template <class V>
  void visit(V& v) {
    v.field("x", x, "about x (roll)", config::Range{0.0, 1e7});
    v.field("y", y, "about y (pitch)", config::Range{0.0, 1e7});
  }
};

// The defaults are the shipped tuning, config/local_stabilizer_ik.yaml's `stabilizer` section
// (test LocalStabilizerIk.TheStabilizerDefaultsAreTheShippedTuning keeps them equal).
struct LocalStabilizerConfig {
  // Inclination PD law (step 2). The gravitational toppling stiffness of the 60 kg robot
  // with its CoM 0.93 m up is M g h = 550 N m/rad: K_p is 1.5 times that.
  AxisPair inclination_stiffness{825.0, 825.0};  // K_p [N m/rad]
  AxisPair inclination_damping{250.0, 250.0};    // K_d [N m s/rad]
  // The support bounds the restoring torque (step 3's CoP clamp); T_max only caps the PD.
  // 50 N m is M g x 9 cm (half the stance width), 80 N m above a 10 cm half sole's 58 N m
  // (README: 25 / 50 left a lateral tilt unrighted in double support).
  AxisPair max_torque_modification{50.0, 80.0};  // T_max [N m]
  double cop_margin = 0.01;  // desired CoPs stay this far inside the sole edges [m]
  // Foot torque admittance (step 4): D over the sole's rotational stiffness is the
  // closed-loop time constant (README "Defaults": about 30 ms).
  AxisPair foot_torque_damping{25.0, 75.0};   // D [N m s/rad]
  double foot_rotation_time_constant = 0.5;   // T_rot [s]
  AxisPair max_foot_rotation{0.1, 0.1};       // delta_max [rad]
  AxisPair max_foot_rotation_rate{0.5, 0.5};  // [rad/s]
  // Force distribution admittance (step 5): the soles' normal stiffness in series (each
  // 3e5 N/m, dF changes by k h) over D_z gives about 40 ms.
  double force_difference_damping = 1.2e4;  // D_z [N s/m]
  double height_time_constant = 0.5;        // T_z [s]
  double max_height_difference = 0.03;      // h_max [m]
  double max_height_rate = 0.1;             // [m/s]
  double fade_time = 0.1;                   // switching on/off [s]
  // Swing foot placement feedback (step 5b).
  bool placement_feedback = true;
  double placement_time_constant = 0.03;  // T_p [s]
  double max_placement_correction = 0.05;  // c_max, per axis [m]
  double placement_fade_time = 0.5;        // fade-out once both feet are planned down [s]
  template <class V>
  void visit(V& v) {
    v.section("inclination_stiffness", inclination_stiffness, "K_p [N m/rad]");
    v.section("inclination_damping", inclination_damping, "K_d [N m s/rad]");
    v.section("max_torque_modification", max_torque_modification, "T_max [N m]");
    v.field("cop_margin", cop_margin, "[m]", config::Range{0.0, 0.05});
    v.section("foot_torque_damping", foot_torque_damping, "D [N m s/rad]");
    v.field("foot_rotation_time_constant", foot_rotation_time_constant, "T_rot [s]",
            config::Range{0.01, 100.0});
    v.section("max_foot_rotation", max_foot_rotation, "[rad]");
    v.section("max_foot_rotation_rate", max_foot_rotation_rate, "[rad/s]");
    v.field("force_difference_damping", force_difference_damping, "D_z [N s/m]",
            config::Range{1.0, 1e7});
    v.field("height_time_constant", height_time_constant, "T_z [s]", config::Range{0.01, 100.0});
    v.field("max_height_difference", max_height_difference, "h_max [m]", config::Range{0.0, 0.1});
    v.field("max_height_rate", max_height_rate, "[m/s]", config::Range{0.0, 1.0});
    v.field("fade_time", fade_time, "[s]", config::Range{0.0, 10.0});
    v.field("placement_feedback", placement_feedback, "swing foot placement feedback on");
    v.field("placement_time_constant", placement_time_constant, "T_p [s]",
            config::Range{0.002, 10.0});
    v.field("max_placement_correction", max_placement_correction, "[m]", config::Range{0.0, 0.2});
    v.field("placement_fade_time", placement_fade_time, "[s]", config::Range{0.001, 2.0});
  }
};

/// The modification of one foot's target.
struct FootModification {
  Eigen::Vector2d rotation = Eigen::Vector2d::Zero();       // s delta, about sole x, y [rad]
  Eigen::Vector2d rotation_rate = Eigen::Vector2d::Zero();  // d/dt [rad/s]
  double height = 0.0;       // along W z [m] (+h/2 left, -h/2 right, faded)
  Eigen::Vector3d placement = Eigen::Vector3d::Zero();       // s c (step 5b), W [m]
  Eigen::Vector3d placement_rate = Eigen::Vector3d::Zero();  // [m/s]
  double height_rate = 0.0;  // [m/s]
};

/// Everything one step() computed, for the node's log and the tests.
struct LocalStabilizerState {
  std::array<FootModification, 2> feet;                           // the output, [kLeft, kRight]
  Eigen::Vector2d torque_modification = Eigen::Vector2d::Zero();  // dT, W [x, y] [N m]
  Eigen::Vector2d ideal_zmp = Eigen::Vector2d::Zero();            // p_zmp, W [m]
  Eigen::Vector2d desired_cop = Eigen::Vector2d::Zero();          // p_d, W [m]
  std::array<double, 2> desired_normal_force{0.0, 0.0};           // [N]
  std::array<Eigen::Vector2d, 2> desired_torque{Eigen::Vector2d::Zero(),
                                                Eigen::Vector2d::Zero()};  // sole axes [N m]
  std::array<bool, 2> torque_controlled{false, false};  // the foot's admittance was driven
  bool force_distribution_controlled = false;           // dh/dt was driven (double support)
  // Step 5b: the real swing sole relative to the stance sole, W axes [m] (zero if none).
  Eigen::Vector3d swing_relative = Eigen::Vector3d::Zero();
  double fade = 0.0;                                    // s in [0, 1]
};

class LocalStabilizer {
 public:
  /// `robot`: total mass, sole size. `tick_s`: period of step() [s].
  LocalStabilizer(const model::Robot& robot, const LocalStabilizerConfig& config, double tick_s);

  /// Zero modification, fade 0 (a fade-in follows when enabled).
  void reset();

  /// One tick: `targets` is the pattern the IK is to follow (w_mod), `enabled` switches the
  /// output on or off (with the fade). Returns the modification. No allocation.
  const LocalStabilizerState& step(const TaskTargets& targets, const SensorInput& sensors,
                                   bool enabled);

  /// Adds the last step()'s modification to the foot targets (the sole rotates about its own
  /// x, y axes through its centre; angular velocity to first order in delta).
  void apply(TaskTargets& targets) const;

  const LocalStabilizerState& state() const { return state_; }
  const LocalStabilizerConfig& config() const { return config_; }

 private:
  void distribute(const TaskTargets& targets, const SensorInput& sensors);

  LocalStabilizerConfig config_;
  double tick_s_;
  double total_mass_;                 // [kg]
  Eigen::Vector2d sole_half_extent_;  // half length (x) and half width (y) less the margin [m]
  std::array<Eigen::Vector2d, 2> rotation_{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::array<Eigen::Vector2d, 2> rotation_rate_{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  model::Data data_;  // step 5b's kinematics of the measured posture
  const model::Robot& robot_;
  std::array<Eigen::Vector3d, 2> placement_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> placement_rate_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double height_ = 0.0;       // h [m]
  double height_rate_ = 0.0;  // [m/s]
  double fade_ramp_ = 0.0;    // linear ramp in [0, 1]; s = smoothstep(ramp)
  LocalStabilizerState state_;
};

}  // namespace lola::local_stabilizer_ik

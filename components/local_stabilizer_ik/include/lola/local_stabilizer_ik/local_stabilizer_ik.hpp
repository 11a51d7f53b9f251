// The algorithm of the local_stabilizer_ik process, without DDS: what the node calls each
// 1 kHz tick. It chains
//
//   targets (w_mod from the node) --(resync blend)--> LocalStabilizer (hybrid force/position
//   control: stance foot orientation and height difference) --> WholeBodyIk --> q_d, qdot_d
//
// Resynchronization (start-up, restart, or after the node stopped commanding): the IK's
// state is set to the measured posture, with the base pose that puts its stance feet best
// onto their targets; the difference between that posture's task values and the targets is
// an offset that fades out over `resync_blend_time` (quintic, zero velocity and
// acceleration at both ends). So the first set point is the measured posture, and the
// robot blends to w_mod with no jump; the IK's null-space motion ramps in with the same
// blend (the redundant joints start from rest), and the local stabilization restarts from
// zero and fades in.
//
// Per tick (step()):
//   executed = targets (+) (1 - b(t)) offset     b: 0 -> 1 over the blend, then 1
//   stabilizer.step(executed, sensors); stabilizer.apply(executed)
//   ik.step(executed, null-space weight b(t)) -> JointSetpoint
// No allocation in step() or resynchronize().
#pragma once

#include "lola/config/config.hpp"
#include "lola/local_stabilizer_ik/local_stabilizer.hpp"
#include "lola/local_stabilizer_ik/task_targets.hpp"
#include "lola/local_stabilizer_ik/whole_body_ik.hpp"
#include "lola/model/robot_description.hpp"

namespace lola::local_stabilizer_ik {

/// config/local_stabilizer_ik.yaml.
struct LocalStabilizerIkConfig {
  double tick_s = 0.001;            // control period, the device tick [s]
  double resync_blend_time = 1.0;   // measured posture -> targets after a resync [s]
  bool local_stabilization = true;  // hybrid force/position control on at start
  WholeBodyIkConfig ik;
  LocalStabilizerConfig stabilizer;
  template <class V>
  void visit(V& v) {
    v.field("tick_s", tick_s, "control period [s]", config::Range{1e-4, 0.1});
    v.field("resync_blend_time", resync_blend_time, "[s]", config::Range{0.0, 60.0});
    v.field("local_stabilization", local_stabilization, "hybrid force/position control on");
    v.section("ik", ik, "whole-body inverse kinematics");
    v.section("stabilizer", stabilizer, "local stabilization (hybrid force/position control)");
  }
};

class LocalStabilizerIk {
 public:
  /// Throws as WholeBodyIk's constructor. Keeps a reference to `robot`.
  LocalStabilizerIk(const model::Robot& robot, const LocalStabilizerIkConfig& config);

  /// (Re)starts from the measured posture sensors.joint_position (module comment). Must be
  /// called before the first step(). Throws std::invalid_argument, the state unchanged, for
  /// non-finite targets or posture (and as model::forward_kinematics for a wrong size).
  void resynchronize(const SensorInput& sensors, const TaskTargets& targets);

  /// One tick: `targets` = w_mod at the time of the set point, `sensors` the newest
  /// measurements. Returns q_d, qdot_d. Throws std::logic_error before the first
  /// resynchronize() and std::invalid_argument, the state unchanged, for a non-finite
  /// target (non-finite measurements count as invalid ones).
  const JointSetpoint& step(const TaskTargets& targets, const SensorInput& sensors);

  /// Switches the local stabilization on or off; the change fades over its fade_time.
  void set_local_stabilization(bool enabled) { stabilization_enabled_ = enabled; }

  /// The targets the IK was given by the last step(): w_mod with the resync blend and the
  /// local stabilizer's foot modification (what the robot is commanded to execute).
  const TaskTargets& executed_targets() const { return executed_; }
  /// Weight 1 - b of the resync offset still applied (1 right after resynchronize(), 0 once
  /// blended).
  double resync_weight() const { return resync_weight_; }
  bool synchronized() const { return synchronized_; }

  const WholeBodyIk& ik() const { return ik_; }
  const LocalStabilizer& stabilizer() const { return stabilizer_; }
  const LocalStabilizerIkConfig& config() const { return config_; }

 private:
  void blend(const TaskTargets& targets);

  LocalStabilizerIkConfig config_;
  WholeBodyIk ik_;
  LocalStabilizer stabilizer_;
  bool stabilization_enabled_;
  bool synchronized_ = false;
  TaskVector resync_offset_ = TaskVector::Zero();  // x(q_measured) (-) targets at resync
  double resync_elapsed_ = 0.0;                    // time since the resync [s]
  double resync_weight_ = 0.0;
  TaskTargets executed_;
};

}  // namespace lola::local_stabilizer_ik

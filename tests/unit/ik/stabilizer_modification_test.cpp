// StabilizerModification: the predictive stabilizer's Delta w on top of w_id (paper eq.
// (22)-(23)). The CoM double integrator (exact for constant u, C1 across commands), the swing
// foot quintics (target at touchdown at rest, C2 at a retarget, frozen near touchdown), the
// landed foot held or settling over a re-anchored plan revision (position and heading), its
// height and tilt released after the touchdown, the fade (in, out, stale, mode off),
// ignored step targets, limits, and the message translators.
#include "lola/local_stabilizer_ik/stabilizer_modification.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ik_test_support.hpp"
#include "lola/local_stabilizer_ik/pattern_targets.hpp"
#include "lola/local_stabilizer_ik/stabilizer_messages.hpp"
#include "stabilizer_test_plan.hpp"

namespace lola::local_stabilizer_ik {
namespace {

using testing::command;
using testing::kTick;
using testing::tick_at;
constexpr int kRight = 1;
constexpr int kLeft = 0;
constexpr double kRatio = 0.9;

Eigen::Vector2d rotated(double yaw, const Eigen::Vector2d& v) {
  return Eigen::Rotation2Dd(yaw) * v;
}

/// How far a foot target moved in one tick beyond what its velocity target explains
/// (|dp| <= dt max(|v_k-1|, |v_k|) up to O(dt^2 |a|)): a jump shows as millimetres.
struct JumpMeter {
  double max_excess = 0.0;
  bool started = false;
  Eigen::Vector3d p_prev = Eigen::Vector3d::Zero(), v_prev = Eigen::Vector3d::Zero();
  void add(const FootTarget& f) {
    if (started) {
      const double allowed = kTick * std::max(v_prev.norm(), f.linear_velocity.norm());
      max_excess = std::max(max_excess, (f.position - p_prev).norm() - allowed);
    }
    started = true;
    p_prev = f.position;
    v_prev = f.linear_velocity;
  }
};

/// The node's per-tick sequence around StabilizerModification.
struct Drive {
  explicit Drive(const StabilizerModificationConfig& config = {}) : mod(config, kRatio) {}
  void step(uint64_t k) {
    plan.evaluate(plan.time_of(k), sample);
    to_task_targets(sample, ideal);
    targets = ideal;
    mod.apply(k, plan, sample, targets);
  }
  StabilizerModification mod;
  pattern::WalkingPattern plan = testing::stepping_plan();
  pattern::PatternSample sample;
  TaskTargets ideal, targets;
};

/// Offers the 50 Hz command stream: at ticks first, first + 20, ... <= last, the command
/// `make(apply_tick)` for apply_tick = that tick + 4 (the MPC's delay L).
template <class Make>
void offer_stream(Drive& run, uint64_t k, uint64_t first, uint64_t last, Make&& make) {
  if (k >= first && k <= last && (k - first) % 20 == 0) {
    EXPECT_EQ(run.mod.offer(make(k + 4)), StabilizerModification::Offer::kAccepted)
        << run.mod.problem();
  }
}

TEST(StabilizerModification, ConstantAccelerationIntegratesExactly) {
  Drive run;
  const Eigen::Vector2d u(0.2, -0.1);
  const double yaw = 0.3;
  const uint64_t first = tick_at(0.1), last = tick_at(0.9), apply0 = first + 4;
  const Eigen::Vector2d u_world = rotated(yaw, u);
  for (uint64_t k = tick_at(0.0); k <= last; ++k) {
    offer_stream(run, k, first, last, [&](uint64_t at) {
      StabilizerCommand c = command(at, u);
      c.frame_yaw = yaw;
      return c;
    });
    run.step(k);
    const double t = k >= apply0 ? static_cast<double>(k - apply0) * kTick : 0.0;
    const Eigen::Vector2d expected = 0.5 * u_world * t * t;
    ASSERT_LE((run.mod.body_offset() - expected).norm(), 1e-14 + 1e-12 * expected.norm()) << k;
    ASSERT_LE((run.mod.body_velocity_offset() - u_world * t).norm(), 1e-13) << k;
    const Eigen::Vector2d executed =
        run.targets.com_position.head<2>() - run.ideal.com_position.head<2>();
    ASSERT_LE((executed - kRatio * run.mod.fade() * expected).norm(), 1e-13) << k;
    if (k >= apply0 + 100) {  // faded in: Delta x_com = (m_b / M) Delta x_b
      ASSERT_EQ(run.mod.fade(), 1.0);
      ASSERT_LE((executed - kRatio * expected).norm(), 1e-13);
      ASSERT_LE((run.targets.com_velocity.head<2>() - kRatio * u_world * t).norm(), 1e-13);
      ASSERT_LE((run.targets.com_acceleration.head<2>() - kRatio * u_world).norm(), 1e-13);
    }
  }
  EXPECT_GT(run.mod.body_offset().norm(), 0.05);
}

TEST(StabilizerModification, VelocityIsContinuousAcrossCommandChanges) {
  Drive run;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  const uint64_t first = tick_at(0.1), last = tick_at(1.1);
  double max_acceleration = 0.0, max_velocity_step = 0.0, max_body_velocity_step = 0.0;
  Eigen::Vector2d x_prev = Eigen::Vector2d::Zero(), v_prev = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_v_prev = Eigen::Vector2d::Zero();
  int changes = 0;
  for (uint64_t k = tick_at(0.0); k <= last + 300; ++k) {
    offer_stream(run, k, first, last, [&](uint64_t at) {
      ++changes;
      StabilizerCommand c = command(at, Eigen::Vector2d(u(rng), u(rng)));
      c.frame_yaw = u(rng);
      return c;
    });
    run.step(k);
    const Eigen::Vector2d x = run.mod.body_offset(), v = run.mod.body_velocity_offset();
    if (run.mod.fade() > 0.0 && x_prev.norm() > 0.0) {
      // Piecewise-constant u per tick: x_k - x_{k-1} = dt (v_{k-1} + v_k) / 2 exactly.
      ASSERT_LE((x - x_prev - 0.5 * kTick * (v + v_prev)).norm(), 1e-15) << k;
    }
    if (run.mod.fade() > 0.0) {  // (Delta x_b, Delta xdot_b are reset once faded out)
      max_body_velocity_step = std::max(max_body_velocity_step, (v - v_prev).norm());
    }
    const Eigen::Vector2d com_v = run.targets.com_velocity.head<2>();
    max_velocity_step = std::max(max_velocity_step, (com_v - com_v_prev).norm());
    max_acceleration = std::max(max_acceleration, run.targets.com_acceleration.head<2>().norm());
    x_prev = x;
    v_prev = v;
    com_v_prev = com_v;
  }
  EXPECT_GT(changes, 40);
  // No velocity jump: every step of Delta xdot_b is one tick of |u| <= 0.2 sqrt(2).
  EXPECT_LE(max_body_velocity_step, 0.2 * std::sqrt(2.0) * kTick + 1e-15);
  // The executed CoM velocity (fade included) changes by at most its acceleration per tick.
  EXPECT_LE(max_velocity_step, 1.2 * max_acceleration * kTick + 1e-12);
  EXPECT_LE(max_acceleration, 5.0);  // bounded (|u| <= 0.28, the fade's terms)
  EXPECT_EQ(run.mod.counters().com_offset_clamped, 0u);
  EXPECT_EQ(run.mod.fade(), 0.0);  // the stream ended: faded out, reset
  EXPECT_EQ(run.mod.body_offset().norm(), 0.0);
}

// Landed, the sole stays where it touched down horizontally and in heading; its height and
// tilt (Delta z, Delta c) go back to w_id over landed_release_s (0: held for the stance).
class SwingFootLanding : public ::testing::TestWithParam<double> {};

TEST_P(SwingFootLanding, ReachesTheTargetAtTouchdownAtRestThenReleasesHeightAndTilt) {
  StabilizerModificationConfig config;
  config.landed_release_s = GetParam();
  config.stance_settle_speed = config.stance_settle_yaw_rate = 0.0;  // held horizontally (below)
  const bool released = config.landed_release_s > 0.0;
  Drive run(config);
  const double yaw = 0.5;
  const Eigen::Vector2d step(0.05, 0.02), rotation(0.02, -0.03);
  const double height = 0.01;
  const auto make = [&](uint64_t at) {
    StabilizerCommand c = command(at, Eigen::Vector2d::Zero(), 10, step);
    c.frame_yaw = yaw;
    c.foot_rotation = rotation;
    c.foot_height = height;
    return c;
  };
  Eigen::Vector3d expected;
  expected << rotated(yaw, step), height;
  Eigen::Vector3d expected_rotation;
  expected_rotation << rotated(yaw, rotation), 0.0;
  const uint64_t touchdown = tick_at(0.8);
  Eigen::Vector3d landed = Eigen::Vector3d::Zero();
  Eigen::Quaterniond landed_orientation = Eigen::Quaterniond::Identity();
  const uint64_t release_end =
      touchdown + static_cast<uint64_t>(std::lround(config.landed_release_s / kTick));
  JumpMeter jumps;
  for (uint64_t k = tick_at(0.0); k <= tick_at(2.5); ++k) {
    offer_stream(run, k, tick_at(0.3), tick_at(1.5), make);
    run.step(k);
    const FootOffset& o = run.mod.foot_offset(kRight);
    const Eigen::Vector3d p = run.targets.feet[kRight].position;
    jumps.add(run.targets.feet[kRight]);
    if (k < tick_at(0.3) + 4) {
      ASSERT_EQ(o.position.norm(), 0.0);
    }
    if (k > touchdown - 100 && k < touchdown) {
      EXPECT_NE(run.mod.swing_foot_offset().norm(), 0.0);
    }
    if (k == touchdown - 1) {
      EXPECT_LE(o.velocity.norm(), 1e-4);
    }
    if (k == touchdown) {
      EXPECT_LE((o.position - expected).norm(), 1e-12);
      EXPECT_EQ(o.velocity.norm(), 0.0);
      EXPECT_LE((o.rotation - expected_rotation).norm(), 1e-12);
      const Eigen::Quaterniond r = Eigen::Quaterniond(Eigen::AngleAxisd(
                                       expected_rotation.norm(), expected_rotation.normalized())) *
                                   run.ideal.feet[kRight].orientation;
      EXPECT_LE(r.angularDistance(run.targets.feet[kRight].orientation), 1e-12);
      EXPECT_LE((p - run.ideal.feet[kRight].position - expected).norm(), 1e-12);
      landed = p;
      landed_orientation = run.targets.feet[kRight].orientation;
    }
    if (k > touchdown && k < tick_at(1.8)) {  // stance: the sole does not move on the ground
      ASSERT_EQ((p - landed).head<2>().norm(), 0.0) << k;
      ASSERT_EQ(run.targets.feet[kRight].linear_velocity.head<2>().norm(), 0.0);
      const Eigen::Quaterniond& q = run.targets.feet[kRight].orientation;
      const Eigen::AngleAxisd turned(
          q * landed_orientation.conjugate());  // about a horizontal axis only
      ASSERT_LE(std::abs(turned.angle() * turned.axis().z()), 1e-12) << k;
      if (!released) {
        ASSERT_EQ((p - landed).norm(), 0.0) << k;
        ASSERT_EQ(q.angularDistance(landed_orientation), 0.0) << k;
      } else if (k < release_end) {  // on its way down and flat, monotonically
        ASSERT_LT(p.z(), landed.z()) << k;
        ASSERT_GT(p.z(), run.ideal.feet[kRight].position.z()) << k;
        ASSERT_LE(run.targets.feet[kRight].linear_velocity.z(), 0.0) << k;
      } else {  // at the plan's height and tilt
        ASSERT_LE(std::abs(p.z() - run.ideal.feet[kRight].position.z()), 1e-12) << k;
        ASSERT_EQ(run.targets.feet[kRight].linear_velocity.norm(), 0.0) << k;
        const Eigen::Vector3d up = q * Eigen::Vector3d::UnitZ();
        const Eigen::Vector3d planned_up =
            run.ideal.feet[kRight].orientation * Eigen::Vector3d::UnitZ();
        ASSERT_LE((up - planned_up).norm(), 1e-9) << k;
      }
    }
  }
  // The next swing (1.8 -> 2.4 s) carries the held offset back to w_id.
  EXPECT_LE(run.mod.foot_offset(kRight).position.norm(), 1e-12);
  EXPECT_LE(run.mod.foot_offset(kRight).rotation.norm(), 1e-12);
  EXPECT_LE((run.targets.feet[kRight].position - run.ideal.feet[kRight].position).norm(), 1e-12);
  EXPECT_LE(jumps.max_excess, 1e-7);  // no jump
  EXPECT_EQ(run.mod.foot_offset(kLeft).position.norm(), 0.0);
  EXPECT_GT(run.mod.counters().step_targets_ignored, 0u);  // step 10 after its landing
}

INSTANTIATE_TEST_SUITE_P(StabilizerModification, SwingFootLanding, ::testing::Values(0.0, 0.2),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return info.param > 0.0 ? std::string("HeightAndTiltReleased")
                                                   : std::string("AllHeld");
                         });

TEST(StabilizerModification, RetargetingTheSwingFootIsC2) {
  Drive run;
  const uint64_t retarget = tick_at(0.5) + 4;
  const auto make = [&](uint64_t at) {
    const Eigen::Vector2d offset =
        at < retarget ? Eigen::Vector2d(0.04, 0.0) : Eigen::Vector2d(-0.03, 0.05);
    StabilizerCommand c = command(at, Eigen::Vector2d::Zero(), 10, offset);
    c.foot_height = at < retarget ? 0.0 : 0.01;
    return c;
  };
  // Per tick: the change of the offset's acceleration, and how well the previous tick's
  // state predicts this one (a C0 or C1 restart would break the prediction).
  FootOffset prev;
  double max_da_elsewhere = 0.0, da_at_retarget = 0.0, dv_err_at_retarget = 0.0,
         dp_err_at_retarget = 0.0;
  for (uint64_t k = tick_at(0.0); k < tick_at(0.8); ++k) {
    offer_stream(run, k, tick_at(0.25), tick_at(0.8), make);
    run.step(k);
    const FootOffset o = run.mod.foot_offset(kRight);
    if (k > tick_at(0.45)) {  // faded in (first command at 0.25 s)
      ASSERT_EQ(run.mod.fade(), 1.0) << k;
      const double da = (o.acceleration - prev.acceleration).norm();
      if (k == retarget) {
        da_at_retarget = da;
        dv_err_at_retarget = (o.velocity - prev.velocity - kTick * prev.acceleration).norm();
        dp_err_at_retarget = (o.position - prev.position - kTick * prev.velocity).norm();
      } else if (k < tick_at(0.75)) {
        max_da_elsewhere = std::max(max_da_elsewhere, da);
      }
    }
    prev = o;
  }
  EXPECT_GT(max_da_elsewhere, 0.0);
  // The acceleration changes at the retarget by no more than a jerk-limited tick elsewhere.
  EXPECT_LE(da_at_retarget, 2.0 * max_da_elsewhere);
  EXPECT_LE(dv_err_at_retarget, 2.0 * max_da_elsewhere * kTick);
  EXPECT_LE(dp_err_at_retarget, 1e-6);
  // It lands on the second target.
  run.step(tick_at(0.8));
  EXPECT_LE((run.mod.foot_offset(kRight).position - Eigen::Vector3d(-0.03, 0.05, 0.01)).norm(),
            1e-12);
}

// When the planner's re-anchored revision moves a landed foot (to where leg odometry saw it):
// held (stance_settle_speed 0), its sole target stays put; settling, it moves onto the plan's
// position at no more than that speed. Neither jumps.
class LandedFoot : public ::testing::TestWithParam<double> {};

TEST_P(LandedFoot, DoesNotJumpWhenTheReanchoredPlanMovesIt) {
  StabilizerModificationConfig config;
  config.stance_settle_speed = GetParam();
  config.stance_settle_yaw_rate = GetParam() > 0.0 ? 0.1 : 0.0;
  const double speed = config.stance_settle_speed;
  Drive run(config);
  const Eigen::Vector2d offset(0.03, -0.02);
  const Eigen::Vector2d odometry_error(0.004, -0.001);  // the actual landing per leg odometry
  const double yaw_error = 0.02;                        // [rad], likewise
  const double yaw_rate = config.stance_settle_yaw_rate;
  const auto make = [&](uint64_t at) { return command(at, Eigen::Vector2d::Zero(), 10, offset); };
  const auto heading = [](const Eigen::Quaterniond& q) {
    return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                      1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
  };
  Eigen::Vector3d landed = Eigen::Vector3d::Zero(), previous = Eigen::Vector3d::Zero();
  double landed_heading = 0.0, previous_heading = 0.0;
  JumpMeter jumps;
  for (uint64_t k = tick_at(0.0); k <= tick_at(2.5); ++k) {
    offer_stream(run, k, tick_at(0.3), tick_at(0.8), make);
    if (k == tick_at(1.05))  // the planner's re-anchored revision takes over after touchdown
      run.plan = testing::stepping_plan(2, offset + odometry_error, yaw_error);
    run.step(k);
    const Eigen::Vector3d p = run.targets.feet[kRight].position;
    const double yaw = heading(run.targets.feet[kRight].orientation);
    jumps.add(run.targets.feet[kRight]);
    if (k == tick_at(0.8)) {
      landed = p;
      landed_heading = yaw;
    }
    if (k > tick_at(0.8) && k < tick_at(1.8)) {
      if (speed == 0.0) {
        ASSERT_EQ((p - landed).norm(), 0.0) << k;
        ASSERT_EQ(yaw, landed_heading) << k;
      } else {
        ASSERT_LE((p - previous).norm(), speed * kTick + 1e-12) << k;
        ASSERT_LE((p - previous - kTick * run.targets.feet[kRight].linear_velocity).norm(), 1e-12)
            << k;
        ASSERT_LE(std::abs(yaw - previous_heading), yaw_rate * kTick + 1e-12) << k;
        ASSERT_NEAR(yaw - previous_heading, kTick * run.targets.feet[kRight].angular_velocity.z(),
                    1e-12)
            << k;
      }
    }
    previous = p;
    previous_heading = yaw;
    const Eigen::Vector2d held = run.mod.foot_offset(kRight).position.head<2>();
    if (k == tick_at(1.0)) {  // faded out by now (stale), the stance offset stays or settles
      EXPECT_EQ(run.mod.fade(), 0.0);
      // settling towards the touchdown's plan before its answer: 0.2 s at `speed`
      EXPECT_NEAR((held - offset).norm(), speed * 0.2, speed * kTick + 1e-12);
    }
    if (k == tick_at(1.5)) {  // the plan moved by offset + error: the offset is -error, or settled
      if (speed == 0.0) {
        EXPECT_LE((held + odometry_error).norm(), 1e-12);
        EXPECT_NEAR(run.mod.foot_offset(kRight).rotation.z(), -yaw_error, 1e-12);
      } else {
        EXPECT_LE(held.norm(), 1e-12);
        EXPECT_NEAR(yaw, yaw_error, 1e-12);  // on the plan's heading (0.2 s at 0.1 rad/s)
      }
    }
  }
  EXPECT_LE((landed.head<2>() - Eigen::Vector2d(0.1, -0.09) - offset).norm(), 1e-12);
  EXPECT_LE(jumps.max_excess, 1e-7);  // no jump, at the switch or at the next liftoff
  // Blended back onto the plan over the next swing.
  EXPECT_LE((run.targets.feet[kRight].position - run.ideal.feet[kRight].position).norm(), 1e-12);
  EXPECT_EQ(run.mod.counters().stale_fades, 1u);
}

INSTANTIATE_TEST_SUITE_P(StabilizerModification, LandedFoot, ::testing::Values(0.0, 0.02),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return info.param > 0.0 ? std::string("Settling") : std::string("Held");
                         });

TEST(StabilizerModification, ARevisionThatAbsorbsTheComOffsetKeepsTheExecutedComContinuous) {
  // The planner's answer to a touchdown starts its CoM with the executed modification a
  // (and its rate): at that revision's start tick Delta x_b loses a / r, the executed CoM
  // w_id + Delta x_com does not move, and u goes on integrating from there.
  Drive run;
  const Eigen::Vector2d u(0.2, -0.1);
  const uint64_t first = tick_at(0.1), last = tick_at(1.4), switch_tick = tick_at(0.9);
  Eigen::Vector2d absorbed = Eigen::Vector2d::Zero(), absorbed_rate = Eigen::Vector2d::Zero();
  Eigen::Vector2d before = Eigen::Vector2d::Zero(), exec_prev = Eigen::Vector2d::Zero();
  Eigen::Vector2d vel_prev = Eigen::Vector2d::Zero();
  double max_excess = 0.0;
  for (uint64_t k = tick_at(0.0); k <= last; ++k) {
    offer_stream(run, k, first, last, [&](uint64_t at) { return command(at, u); });
    if (k == switch_tick) {
      // Revision 2: the same motion, its CoM moved by what is executed now, from this tick.
      absorbed = run.mod.com_offset() + kTick * run.mod.com_velocity_offset();
      absorbed_rate = run.mod.com_velocity_offset();
      pattern::WalkingPattern next = testing::stepping_plan(2);
      const double t_s = static_cast<double>(switch_tick - next.start_tick) * kTick;
      std::array<std::vector<pattern::Segment>, pattern::kChannelCount> ch;
      for (pattern::Segment s : next.segments()) {
        s.t_begin_s -= t_s;
        ch[pattern::channel_index(s.channel)].push_back(s);
      }
      for (const int axis : {0, 1}) {  // the test plan's CoM stays at 0: a line from here on
        pattern::Segment line;
        line.t_begin_s = -1.0 - t_s;
        line.duration_s = 10.0;
        line.coefficients[0] = absorbed[axis] + absorbed_rate[axis] * (-1.0 - t_s);
        line.coefficients[1] = absorbed_rate[axis];
        ch[pattern::channel_index(axis == 0 ? pattern::Channel::kComX : pattern::Channel::kComY)] = {line};
      }
      next.set_segments(ch);
      for (pattern::Footstep& f : next.footsteps) {
        f.t_liftoff_s -= t_s;
        f.t_touchdown_s -= t_s;
      }
      next.start_tick = switch_tick;
      next.absorbed_com_offset = absorbed;
      next.absorbed_com_velocity_offset = absorbed_rate;
      before = run.mod.body_offset() + kTick * run.mod.body_velocity_offset();
      run.plan = next;
    }
    run.step(k);
    const Eigen::Vector2d exec = run.targets.com_position.head<2>();
    const Eigen::Vector2d vel = run.targets.com_velocity.head<2>();
    if (k > tick_at(0.0)) {  // moved beyond what the velocities explain: a jump shows as mm
      const double allowed = kTick * std::max(vel_prev.norm(), vel.norm());
      max_excess = std::max(max_excess, (exec - exec_prev).norm() - allowed);
    }
    exec_prev = exec;
    vel_prev = vel;
    if (k == switch_tick) {
      EXPECT_EQ(run.mod.fade(), 1.0);
      EXPECT_LE((run.mod.body_offset() - (before - absorbed / kRatio)).norm(), 1e-6);
      EXPECT_EQ(run.mod.counters().com_offsets_absorbed, 1u);
    }
  }
  EXPECT_GT(absorbed.norm(), 0.02);  // a sizeable offset was taken over
  EXPECT_LE(max_excess, 1e-6);
  EXPECT_EQ(run.mod.counters().com_offsets_absorbed, 1u);
}

TEST(StabilizerModification, ARevisionFirstSeenLateAbsorbsNothing) {
  // A plan that started long before this process saw it (a restart) took over nothing here.
  Drive run;
  const uint64_t first = tick_at(0.1), last = tick_at(0.6);
  for (uint64_t k = tick_at(0.0); k <= last; ++k) {
    offer_stream(run, k, first, last, [&](uint64_t at) { return command(at, Eigen::Vector2d(0.2, 0.0)); });
    if (k == tick_at(0.5)) {
      run.plan = testing::stepping_plan(2);
      run.plan.absorbed_com_offset = {0.01, 0.0};
    }
    run.step(k);
  }
  EXPECT_EQ(run.mod.counters().com_offsets_absorbed, 0u);
}

TEST(StabilizerModification, FadesInAndOutWithoutAJumpAndDetectsStaleness) {
  StabilizerModificationConfig config;
  Drive run(config);
  const Eigen::Vector2d u(0.3, 0.2);
  const uint64_t first = tick_at(0.1), last = tick_at(0.5), apply0 = first + 4,
                 apply_last = last + 4;
  const uint64_t stale_ticks = static_cast<uint64_t>(std::llround(config.stale_after_s / kTick));
  const uint64_t fade_ticks = static_cast<uint64_t>(std::llround(config.fade_time_s / kTick));
  double w_prev = 0.0, max_dw = 0.0, max_dx = 0.0, max_v = 0.0;
  Eigen::Vector2d com_prev = Eigen::Vector2d::Zero();
  for (uint64_t k = tick_at(0.0); k <= tick_at(1.0); ++k) {
    offer_stream(run, k, first, last, [&](uint64_t at) { return command(at, u); });
    run.step(k);
    const double w = run.mod.fade();
    max_dw = std::max(max_dw, std::abs(w - w_prev));
    const Eigen::Vector2d com =
        run.targets.com_position.head<2>() - run.ideal.com_position.head<2>();
    max_dx = std::max(max_dx, (com - com_prev).norm());
    max_v = std::max(max_v, run.mod.com_velocity_offset().norm());
    if (k < apply0) {
      ASSERT_EQ(w, 0.0);
    }
    if (k == apply0 + fade_ticks / 2 - 1) {
      EXPECT_NEAR(w, 0.5, 1e-12);
    }
    if (k >= apply0 + fade_ticks - 1 && k <= apply_last + stale_ticks) {
      ASSERT_EQ(w, 1.0) << k;
    }
    if (k == apply_last + stale_ticks + 1) {
      EXPECT_LT(w, 1.0);  // stale: fading out
    }
    if (k == apply_last + stale_ticks + fade_ticks / 2) {
      EXPECT_NEAR(w, 0.5, 1e-12);
    }
    if (k >= apply_last + stale_ticks + fade_ticks) {
      ASSERT_EQ(w, 0.0) << k;
      ASSERT_EQ(run.mod.body_offset().norm(), 0.0);  // reset once faded out
      ASSERT_EQ(com.norm(), 0.0);
    }
    w_prev = w;
    com_prev = com;
  }
  EXPECT_LE(max_dw, 1.875 * kTick / config.fade_time_s + 1e-12);  // the smootherstep's slope
  EXPECT_LE(max_dx, 1.01 * max_v * kTick + 1e-12);                // no position jump
  EXPECT_EQ(run.mod.counters().stale_fades, 1u);

  // Mode OFF fades out too (not counted as stale), and fresh commands fade in again from 0.
  const uint64_t again = tick_at(1.2);
  for (uint64_t k = tick_at(1.0) + 1; k <= tick_at(2.0); ++k) {
    offer_stream(run, k, again, tick_at(1.6), [&](uint64_t at) {
      StabilizerCommand c = command(at, u);
      if (at > tick_at(1.51)) c.mode = StabilizerMode::kOff;
      return c;
    });
    run.step(k);
    if (k == again + 4 + fade_ticks) {
      EXPECT_EQ(run.mod.fade(), 1.0);
    }
    if (k == tick_at(1.52) + 4 + fade_ticks / 2 - 1) {
      EXPECT_NEAR(run.mod.fade(), 0.5, 1e-12);
    }
  }
  EXPECT_EQ(run.mod.fade(), 0.0);
  EXPECT_EQ(run.mod.counters().stale_fades, 1u);
}

TEST(StabilizerModification, FreezesTheStepTargetNearTouchdown) {
  Drive run;
  const auto make = [&](uint64_t at) {
    // From 0.72 s on (within 0.1 s of the touchdown at 0.8 s) the MPC asks for another target.
    const Eigen::Vector2d offset =
        at < tick_at(0.72) ? Eigen::Vector2d(0.04, 0.01) : Eigen::Vector2d(0.1, -0.05);
    return command(at, Eigen::Vector2d::Zero(), 10, offset);
  };
  for (uint64_t k = tick_at(0.0); k <= tick_at(0.8); ++k) {
    offer_stream(run, k, tick_at(0.3), tick_at(0.78), make);
    run.step(k);
  }
  EXPECT_LE((run.mod.foot_offset(kRight).position - Eigen::Vector3d(0.04, 0.01, 0.0)).norm(),
            1e-12);
  EXPECT_GE(run.mod.counters().step_targets_frozen, 3u);
}

TEST(StabilizerModification, UnknownRevisionOrStepUsesUButNotTheStepTarget) {
  for (int variant = 0; variant < 2; ++variant) {
    Drive run;
    const auto make = [&](uint64_t at) {
      StabilizerCommand c = command(at, Eigen::Vector2d(0.2, 0.0), 10, Eigen::Vector2d(0.05, 0.0));
      if (variant == 0) c.plan_revision = 99;  // never seen active
      if (variant == 1) c.step_index = 77;     // not in the plan
      return c;
    };
    for (uint64_t k = tick_at(0.0); k <= tick_at(0.71); ++k) {
      offer_stream(run, k, tick_at(0.3), tick_at(0.7), make);
      run.step(k);
    }
    EXPECT_GT(run.mod.body_offset().x(), 0.0);
    EXPECT_EQ(run.mod.foot_offset(kRight).position.norm(), 0.0);
    EXPECT_EQ(run.mod.counters().step_targets_ignored, run.mod.counters().commands_accepted);
  }
}

TEST(StabilizerModification, ACommandForAFootInStanceStartsAtItsLiftoff) {
  Drive run;
  // Step 11 (left, lifts off at 1.0 s) commanded from 0.85 s on, in double support.
  const auto make = [&](uint64_t at) {
    return command(at, Eigen::Vector2d::Zero(), 11, Eigen::Vector2d(0.03, 0.02));
  };
  for (uint64_t k = tick_at(0.0); k <= tick_at(1.6); ++k) {
    offer_stream(run, k, tick_at(0.85), tick_at(1.6), make);
    run.step(k);
    if (k < tick_at(1.0)) {
      ASSERT_EQ(run.mod.foot_offset(kLeft).position.norm(), 0.0);
    }
  }
  EXPECT_LE((run.mod.foot_offset(kLeft).position - Eigen::Vector3d(0.03, 0.02, 0.0)).norm(), 1e-12);
}

TEST(StabilizerModification, NothingChangesBeforeTheFirstCommandOrInModeOff) {
  Drive run;
  for (uint64_t k = tick_at(0.0); k <= tick_at(2.5); ++k) {
    offer_stream(run, k, tick_at(0.5), tick_at(2.0), [&](uint64_t at) {
      StabilizerCommand c = command(at, Eigen::Vector2d(1.0, 1.0), 10, Eigen::Vector2d(0.05, 0.0));
      c.mode = StabilizerMode::kOff;
      return c;
    });
    run.step(k);
    ASSERT_EQ(run.targets.com_position, run.ideal.com_position);
    for (int f = 0; f < 2; ++f) {
      ASSERT_EQ(run.targets.feet[f].position, run.ideal.feet[f].position);
      ASSERT_EQ(run.targets.feet[f].orientation.coeffs(), run.ideal.feet[f].orientation.coeffs());
    }
  }
  EXPECT_FALSE(run.mod.engaged());
  EXPECT_GT(run.mod.counters().commands_accepted, 0u);
}

TEST(StabilizerModification, ClampsToTheLimits) {
  StabilizerModificationConfig config;
  config.max_com_offset = 0.02;
  config.max_step_offset = 0.03;
  Drive run(config);
  for (uint64_t k = tick_at(0.0); k <= tick_at(0.8); ++k) {
    offer_stream(run, k, tick_at(0.3), tick_at(0.8), [&](uint64_t at) {
      return command(at, Eigen::Vector2d(3.0, 0.0), 10, Eigen::Vector2d(0.2, -0.2));
    });
    run.step(k);
    ASSERT_LE(run.mod.com_offset().norm(), 0.02 + 1e-15);
  }
  EXPECT_NEAR(run.mod.com_offset().norm(), 0.02, 1e-12);
  EXPECT_GT(run.mod.counters().com_offset_clamped, 0u);
  EXPECT_GT(run.mod.counters().commands_clamped, 0u);
  EXPECT_LE((run.mod.foot_offset(kRight).position - Eigen::Vector3d(0.03, -0.03, 0.0)).norm(),
            1e-12);
}

TEST(StabilizerModification, OfferRefusesBadOrStaleCommands) {
  StabilizerModification mod({}, kRatio);
  EXPECT_EQ(mod.offer(command(2000)), StabilizerModification::Offer::kAccepted);
  EXPECT_EQ(mod.offer(command(2000)), StabilizerModification::Offer::kRejected);  // redelivery
  EXPECT_EQ(mod.offer(command(1990)), StabilizerModification::Offer::kRejected);  // out of order
  StabilizerCommand bad = command(2100);
  bad.u_x[3] = std::nan("");
  EXPECT_EQ(mod.offer(bad), StabilizerModification::Offer::kRejected);
  EXPECT_STREQ(mod.problem(), "u_x is not finite");
  bad = command(2100);
  bad.u_step_s = 0.0;
  EXPECT_EQ(mod.offer(bad), StabilizerModification::Offer::kRejected);
  for (uint64_t at = 2020; at <= 2140; at += 20)
    EXPECT_EQ(mod.offer(command(at)), StabilizerModification::Offer::kAccepted);
  EXPECT_EQ(mod.offer(command(2160)), StabilizerModification::Offer::kRejected);  // 8 waiting
  EXPECT_EQ(mod.counters().commands_accepted, 8u);
  EXPECT_EQ(mod.counters().commands_rejected, 5u);
  // A burst of late deliveries (all due at the next tick): the older ones are superseded.
  const pattern::WalkingPattern plan = testing::stepping_plan();
  const pattern::PatternSample sample = plan.evaluate(plan.time_of(2200));
  TaskTargets targets;
  to_task_targets(sample, targets);
  mod.apply(2200, plan, sample, targets);  // all 8 due: the newest in force
  EXPECT_EQ(mod.counters().commands_superseded, 7u);
  StabilizerModification burst({}, kRatio);
  burst.apply(2200, plan, sample, targets);       // its tick: 2200
  for (uint64_t at = 2100; at <= 2200; at += 10)  // 11 commands, all due at 2201
    EXPECT_EQ(burst.offer(command(at)), StabilizerModification::Offer::kAccepted) << at;
  EXPECT_EQ(burst.counters().commands_superseded, 7u);  // when the 9th came
  EXPECT_EQ(burst.counters().commands_late, 11u);       // all after their apply_tick
  EXPECT_THROW(StabilizerModification({}, 0.0), std::invalid_argument);
  EXPECT_THROW(StabilizerModification({}, 1.5), std::invalid_argument);
}

TEST(StabilizerModification, BodyMassRatioOfTheRobot) {
  // Below each ankle: foot 1.4 kg and toe segment 0.2 kg of 60 kg.
  EXPECT_NEAR(body_mass_ratio(testing::lola_robot()), 1.0 - 2.0 * 1.6 / 60.0, 1e-9);
  StabilizerModification from_model({}, testing::lola_robot());
  EXPECT_NEAR(from_model.body_mass_ratio(), 1.0 - 2.0 * 1.6 / 60.0, 1e-9);
  StabilizerModificationConfig config;
  config.body_mass_ratio = 0.9;
  EXPECT_EQ(StabilizerModification(config, testing::lola_robot()).body_mass_ratio(), 0.9);
}

lola_msgs::msg::StabilizerOutput good_message() {
  lola_msgs::msg::StabilizerOutput m;
  m.tick(100);
  m.apply_tick(104);
  m.plan_revision(3);
  m.step_index(12);
  m.mode(lola_msgs::msg::StabilizerOutput_Constants::MODE_MPC);
  m.frame_yaw(0.25);
  m.step_offset({0.01, -0.02});
  m.foot_rotation({0.003, 0.004});
  m.foot_height(0.005);
  m.u_step_s(0.003);
  m.u_x(std::vector<double>(267, 0.5));
  m.u_y(std::vector<double>(266, -0.5));
  return m;
}

TEST(StabilizerMessages, TranslatesAStabilizerOutput) {
  StabilizerCommand c;
  ASSERT_EQ(from_message(good_message(), c), nullptr);
  EXPECT_EQ(c.tick, 100u);
  EXPECT_EQ(c.apply_tick, 104u);
  EXPECT_EQ(c.plan_revision, 3u);
  EXPECT_EQ(c.step_index, 12u);
  EXPECT_EQ(c.mode, StabilizerMode::kMpc);
  EXPECT_EQ(c.frame_yaw, 0.25);
  EXPECT_EQ(c.step_offset, Eigen::Vector2d(0.01, -0.02));
  EXPECT_EQ(c.foot_rotation, Eigen::Vector2d(0.003, 0.004));
  EXPECT_EQ(c.foot_height, 0.005);
  EXPECT_EQ(c.u_step_s, 0.003);
  EXPECT_EQ(c.u_x_count, 267);
  EXPECT_EQ(c.u_y_count, 266);
  EXPECT_EQ(c.u_x[266], 0.5);
  EXPECT_EQ(c.u_y[265], -0.5);
}

TEST(StabilizerMessages, RefusesNonFiniteValuesWrongSizesAndBadGridSteps) {
  StabilizerCommand c;
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  struct Case {
    void (*spoil)(lola_msgs::msg::StabilizerOutput&, double);
    double value;
    const char* reason;
  };
  const Case cases[] = {
      {[](auto& m, double v) { m.u_x()[10] = v; }, nan, "u_x is not finite"},
      {[](auto& m, double v) { m.u_y()[0] = v; }, inf, "u_y is not finite"},
      {[](auto& m, double v) { m.step_offset()[1] = v; }, nan, "step_offset is not finite"},
      {[](auto& m, double v) { m.foot_rotation()[0] = v; }, -inf, "foot_rotation is not finite"},
      {[](auto& m, double v) { m.foot_height(v); }, nan, "foot_height is not finite"},
      {[](auto& m, double v) { m.frame_yaw(v); }, nan, "frame_yaw is not finite"},
      {[](auto& m, double v) { m.u_step_s(v); }, 0.0, "u_step_s <= 0"},
      {[](auto& m, double v) { m.u_step_s(v); }, -0.003, "u_step_s <= 0"},
      {[](auto& m, double v) { m.u_step_s(v); }, nan, "u_step_s is not finite"},
      {[](auto& m, double) { m.u_x(std::vector<double>(513, 0.0)); }, 0.0,
       "u_x: more than 512 samples"},
      {[](auto& m, double) { m.u_y(std::vector<double>(600, 0.0)); }, 0.0,
       "u_y: more than 512 samples"},
      {[](auto& m, double) { m.mode(7); }, 0.0, "unknown mode"},
  };
  for (const Case& k : cases) {
    lola_msgs::msg::StabilizerOutput m = good_message();
    k.spoil(m, k.value);
    const char* reason = from_message(m, c);
    ASSERT_NE(reason, nullptr) << k.reason;
    EXPECT_STREQ(reason, k.reason);
  }
  lola_msgs::msg::StabilizerOutput empty = good_message();  // no u at all is fine (u = 0)
  empty.u_x({});
  empty.u_y({});
  EXPECT_EQ(from_message(empty, c), nullptr);
}

TEST(StabilizerMessages, EstimateInclinationAxesAndStaleness) {
  lola_msgs::msg::InclinationEstimate e;
  e.tick(500);
  e.valid(true);
  e.state_x()[1] = 0.02;  // sagittal phi: leaning forward
  e.state_x()[3] = -0.1;
  e.state_y()[1] = -0.03;  // lateral phi: leaning right, a positive angle about W x
  e.state_y()[3] = 0.2;
  Eigen::Vector2d phi(9.0, 9.0), rate(9.0, 9.0);
  ASSERT_TRUE(estimate_inclination(e, 503, 5, phi, rate));
  EXPECT_NEAR(phi.x(), 0.03, 1e-15);  // [about x, about y], as SensorInput
  EXPECT_NEAR(phi.y(), 0.02, 1e-15);
  EXPECT_NEAR(rate.x(), -0.2, 1e-15);
  EXPECT_NEAR(rate.y(), -0.1, 1e-15);
  // Heading 90 degrees: the frame's forward lean is a lean towards world +y (about x < 0).
  e.frame_yaw(M_PI / 2);
  ASSERT_TRUE(estimate_inclination(e, 503, 5, phi, rate));
  EXPECT_NEAR(phi.x(), -0.02, 1e-12);
  EXPECT_NEAR(phi.y(), 0.03, 1e-12);  // leaning right of a frame facing +y: towards +x
  e.frame_yaw(0.0);
  phi = rate = Eigen::Vector2d(9.0, 9.0);
  EXPECT_FALSE(estimate_inclination(e, 506, 5, phi, rate));  // stale
  EXPECT_FALSE(estimate_inclination(e, 499, 5, phi, rate));  // from the future (device reset)
  e.valid(false);
  EXPECT_FALSE(estimate_inclination(e, 500, 5, phi, rate));
  e.valid(true);
  e.state_x()[3] = std::nan("");
  EXPECT_FALSE(estimate_inclination(e, 500, 5, phi, rate));
  EXPECT_EQ(phi, Eigen::Vector2d(9.0, 9.0));  // untouched
}

}  // namespace
}  // namespace lola::local_stabilizer_ik

// PredictiveStabilizer, what lola_mpc_stabilizer runs every 20 ms, on a real plan: the
// planner's stepping in place for the robot model, with config/mpc_stabilizer.yaml. The
// solver's own guarantees are in mpc_solver_test.cpp; here what the stabilizer adds: the
// step it modifies and its bounds P (no leg crossing), the modes, the freeze before the
// touchdown, the reaction's direction, and no allocation per solve.
#include "lola/mpc_stabilizer/predictive_stabilizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "lola/config/config.hpp"
#include "lola/model/inclination.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/mpc_stabilizer/node_config.hpp"
#include "lola/planner/planner.hpp"
#include "lola/planner/robot_stance.hpp"
#include "lola/test/allocation_counter.hpp"

namespace lola::mpc_stabilizer {
namespace {

/// The device tick `fraction` of `step`'s swing after its liftoff (a plan from tick 0: plan
/// times, so ticks = ms).
uint64_t tick_in_swing(const pattern::Footstep& step, double fraction) {
  return static_cast<uint64_t>(std::lround(
      (step.t_liftoff_s + fraction * (step.t_touchdown_s - step.t_liftoff_s)) * 1000.0));
}

struct SteppingInPlace {
  model::Robot robot = model::load_robot(std::string(LOLA_ROBOT_DIR) + "/lola.urdf",
                                         std::string(LOLA_ROBOT_DIR) + "/lola.yaml");
  NodeConfig config = [] {
    NodeConfig c;
    config::load_file(std::string(LOLA_SOURCE_DIR) + "/config/mpc_stabilizer.yaml", c);
    return c;
  }();
  pattern::WalkingPattern plan = [this] {
    planner::Planner p(planner::PlannerConfig{}, planner::nominal_stance(robot));
    p.start(0);
    planner::Command c;
    c.mode = planner::Command::Mode::kStepInPlace;
    p.command(c, 0);
    return p.pattern();
  }();
  MassSplit masses = mass_split(robot, config.foot_mass_link);

  /// The first step of the plan (its times are plan times: start_tick 0, so ticks = ms).
  const pattern::Footstep& first_step() const { return plan.footsteps.at(0); }
  /// The device tick `fraction` of the first step's swing after its liftoff.
  uint64_t tick_in_swing(double fraction) const {
    return mpc_stabilizer::tick_in_swing(first_step(), fraction);
  }
  /// The config's algorithm in mode mpc with engage.mode `engage_mode` (always: every solve
  /// solves; on_lean: from a lean above engage's bounds on).
  PredictiveStabilizerConfig mpc_config(const std::string& engage_mode) const {
    PredictiveStabilizerConfig c = config.algorithm;
    c.mode = "mpc";
    c.engage.mode = engage_mode;
    return c;
  }
  PredictiveStabilizer make(const std::string& mode) const {
    PredictiveStabilizerConfig c = config.algorithm;
    c.mode = mode;
    return PredictiveStabilizer(c, masses);
  }
};

/// The planner's walk at 0.3 m/s for the robot model, from tick 0.
pattern::WalkingPattern walking_plan(const model::Robot& robot) {
  planner::Planner p(planner::PlannerConfig{}, planner::nominal_stance(robot));
  p.start(0);
  planner::Command c;
  c.mode = planner::Command::Mode::kWalk;
  c.velocity.vx = 0.3;
  p.command(c, 0);
  return p.pattern();
}

/// A state at `tick` leaning `forward` / `left` at the given rates [rad/s] (heading 0).
StabilizerInput leaning(uint64_t tick, double forward_rate, double left_rate) {
  StabilizerInput in;
  in.tick = tick;
  in.inclination_rate = model::inclination_of_lean(forward_rate, left_rate, 0.0);
  in.z = {std::nan(""), std::nan("")};  // the static compression
  return in;
}

/// True if every entry of u is exactly 0 (no CoM modification).
bool all_zero(const std::vector<double>& u) {
  return std::all_of(u.begin(), u.end(), [](double v) { return v == 0.0; });
}

int side_sign(pattern::Foot f) {
  return f == pattern::Foot::kLeft ? 1 : -1;
}

TEST(PredictiveStabilizer, ThePlanHasAStepToModify) {
  const SteppingInPlace s;
  ASSERT_FALSE(s.plan.footsteps.empty());
  EXPECT_GT(s.first_step().t_touchdown_s, s.first_step().t_liftoff_s);
}

// The model's masses and Theta are the robot's whatever the config's sections say (the
// issue: parameters derived from the robot model, not copied constants); the observer runs
// the same ones (lola/observer/robot_parameters.hpp).
TEST(PredictiveStabilizer, ItsModelsMassesAndInertiaAreTheRobots) {
  SteppingInPlace s;
  EXPECT_NEAR(s.masses.total, s.robot.model.total_mass(), 1e-12);
  EXPECT_NEAR(s.masses.foot, 1.6, 1e-9);  // l_foot 1.4 + l_toe_segment 0.2
  // Theta about y and x of everything but the feet at the nominal stance (README: 6.44 / 7.00).
  EXPECT_NEAR(s.masses.inertia[0], 6.44, 0.01);
  EXPECT_NEAR(s.masses.inertia[1], 7.00, 0.01);
  PredictiveStabilizerConfig c = s.config.algorithm;
  c.sagittal.body_inertia = c.lateral.body_inertia = 1.0;
  c.sagittal.body_mass = 5.0;
  const PredictiveStabilizer stabilizer(c, s.masses);
  EXPECT_EQ(stabilizer.config().sagittal.body_inertia, s.masses.inertia[0]);
  EXPECT_EQ(stabilizer.config().lateral.body_inertia, s.masses.inertia[1]);
  EXPECT_EQ(stabilizer.config().sagittal.body_mass, s.masses.body());
  EXPECT_EQ(stabilizer.config().lateral.foot_mass, s.masses.foot);
}

TEST(PredictiveStabilizer, OffModifiesNothing) {
  const SteppingInPlace s;
  PredictiveStabilizer stabilizer = s.make("off");
  const StabilizerResult& r = stabilizer.solve(leaning(s.tick_in_swing(0.1), 0.3, 0.3), s.plan);
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.mode, StabilizerMode::kOff);
  EXPECT_EQ(r.step_offset, Eigen::Vector2d::Zero());
  EXPECT_EQ(r.foot_rotation, Eigen::Vector2d::Zero());
  EXPECT_EQ(r.foot_height, 0.0);
  for (const auto& u : r.u)
    EXPECT_TRUE(all_zero(u));
}

TEST(PredictiveStabilizer, TheSwingingStepIsTheOneModifiedAndTheResultAppliesLater) {
  const SteppingInPlace s;
  PredictiveStabilizer stabilizer = s.make("mpc");
  const uint64_t tick = s.tick_in_swing(0.1);
  const StabilizerResult& r = stabilizer.solve(leaning(tick, 0.0, 0.0), s.plan);
  EXPECT_TRUE(r.has_step);
  EXPECT_EQ(r.step_index, s.first_step().index);
  EXPECT_EQ(r.tick, tick);
  EXPECT_EQ(r.apply_tick, tick + static_cast<uint64_t>(s.config.algorithm.apply_delay_ticks));
  EXPECT_EQ(r.plan_revision, s.plan.revision);
}

// A forward push (the upper body leaning forward faster) is answered by a longer step and a
// CoM acceleration forward at first; a backward one by the opposite; all within the bounds.
TEST(PredictiveStabilizer, ASagittalPushIsAnsweredInItsDirectionWithinTheBounds) {
  const SteppingInPlace s;
  const auto& a = s.config.algorithm;
  for (const double rate : {0.3, -0.3}) {
    PredictiveStabilizer stabilizer = s.make("mpc");
    const StabilizerResult& r = stabilizer.solve(leaning(s.tick_in_swing(0.1), rate, 0.0), s.plan);
    SCOPED_TRACE("forward lean rate " + std::to_string(rate));
    EXPECT_GT(r.step_offset.x() * rate, 0.005) << "step offset " << r.step_offset.x() << " m";
    EXPECT_LE(std::abs(r.step_offset.x()), a.max_step_offset + 1e-12);
    EXPECT_GT(r.u[0].front() * rate, 0.0) << "u_x(0) " << r.u[0].front();
    for (const auto& u : r.u)
      for (const double v : u)
        EXPECT_LE(std::abs(v), a.solver.u_max + 1e-12);
    EXPECT_LE(r.stats[0].final_cost, r.stats[0].initial_cost);
    EXPECT_LE(r.stats[1].final_cost, r.stats[1].initial_cost);
  }
}

// The sagittal step has a bound of its own (max_step_sagittal), the lateral one keeps
// max_step_offset; max_step_sagittal < 0 is max_step_offset.
TEST(PredictiveStabilizer, TheSagittalStepBoundIsItsOwn) {
  const SteppingInPlace s;
  PredictiveStabilizerConfig c = s.mpc_config("always");
  c.max_step_offset = 0.15;
  const int side = side_sign(s.first_step().side);
  // A forward and outward lean whose unbounded answer is above 4 mm in both directions.
  const auto lean = leaning(s.tick_in_swing(0.1), 0.3, side * 0.4);
  for (const double sagittal : {0.004, -1.0}) {
    c.max_step_sagittal = sagittal;
    PredictiveStabilizer stabilizer(c, s.masses);
    const StabilizerResult& r = stabilizer.solve(lean, s.plan);
    SCOPED_TRACE("max_step_sagittal " + std::to_string(sagittal));
    const double bound = sagittal >= 0.0 ? sagittal : c.max_step_offset;
    EXPECT_LE(std::abs(r.step_offset.x()), bound + 1e-12);
    EXPECT_GT(r.step_offset.x(), std::min(0.9 * bound, 0.005))
        << "step offset " << r.step_offset.x() << " m";
    EXPECT_GT(side * r.step_offset.y(), 0.004)
        << "outward " << side * r.step_offset.y() << " m: not bound by it";
    EXPECT_LE(side * r.step_offset.y(), c.max_step_offset + 1e-12);
  }
}

// With predict_disturbance the observer's d acts on the horizon as a world torque, seen
// along the horizon's own axes: a torque that leans the robot forward moves only the
// sagittal solve (and the step forward), one that leans it to the left only the lateral one.
TEST(PredictiveStabilizer, ThePredictedDisturbanceIsAWorldTorqueAlongTheHorizonsAxes) {
  const SteppingInPlace s;
  PredictiveStabilizerConfig c = s.mpc_config("always");
  c.predict_disturbance = true;
  const auto sagittal = static_cast<std::size_t>(direction_index(Direction::kSagittal));
  const auto lateral = static_cast<std::size_t>(direction_index(Direction::kLateral));
  auto solve = [&](double forward, double left) {
    PredictiveStabilizer stabilizer(c, s.masses);
    StabilizerInput in = leaning(s.tick_in_swing(0.1), 0.0, 0.0);
    in.disturbance = model::inclination_of_lean(forward, left, 0.0);  // [N m], heading 0
    return stabilizer.solve(in, s.plan);
  };
  const StabilizerResult none = solve(0.0, 0.0);
  const StabilizerResult ahead = solve(30.0, 0.0);
  const StabilizerResult aside = solve(0.0, 30.0);
  EXPECT_GT(ahead.stats[sagittal].initial_cost, none.stats[sagittal].initial_cost);
  EXPECT_GT(ahead.step_offset.x(), none.step_offset.x() + 1e-3) << "the step goes forward";
  EXPECT_EQ(ahead.stats[lateral].initial_cost, none.stats[lateral].initial_cost);
  EXPECT_EQ(ahead.step_offset.y(), none.step_offset.y());
  EXPECT_GT(aside.stats[lateral].initial_cost, none.stats[lateral].initial_cost);
  EXPECT_EQ(aside.stats[sagittal].initial_cost, none.stats[sagittal].initial_cost);
  EXPECT_EQ(aside.step_offset.x(), none.step_offset.x());
}

// Laterally the swing foot steps outward for a push to its own side, and for a push to the
// stance side moves at most max_step_inward towards the stance foot (the legs never cross).
TEST(PredictiveStabilizer, ALateralPushStepsOutwardOrAtMostTheInwardBound) {
  const SteppingInPlace s;
  const auto& a = s.config.algorithm;
  const int side = side_sign(s.first_step().side);  // +1: the left foot swings
  // 0.4 rad/s x 0.1 s is below engage's lateral bound
  PredictiveStabilizerConfig c = s.mpc_config("always");
  // With the lateral u (the paper's MPC) the step goes the lean's way. Without it (the
  // default lateral_u_max 0) a lean towards the stance foot is answered by a wider step: the
  // model rights itself on the wider double support (README "The CoM offset kept its rate");
  // the bounds hold either way.
  for (const double lateral_u_max : {-1.0, 0.0}) {
    c.lateral_u_max = lateral_u_max;
    for (const double towards_swing_side : {0.4, -0.4}) {
      PredictiveStabilizer stabilizer(c, s.masses);
      const StabilizerResult& r =
          stabilizer.solve(leaning(s.tick_in_swing(0.1), 0.0, side * towards_swing_side), s.plan);
      SCOPED_TRACE("lateral_u_max " + std::to_string(lateral_u_max) +
                   ", lean rate towards the swing side " + std::to_string(towards_swing_side));
      const double outward = side * r.step_offset.y();
      EXPECT_LE(outward, a.max_step_offset + 1e-12);
      EXPECT_GE(outward, -a.max_step_inward - 1e-12);
      if (towards_swing_side > 0.0) {
        EXPECT_GT(outward, 0.005) << "outward " << outward << " m";
      } else if (lateral_u_max < 0.0) {
        EXPECT_LT(outward, 0.0) << "outward " << outward << " m";
      }
      if (lateral_u_max == 0.0) {
        EXPECT_TRUE(all_zero(r.u[1])) << "no lateral u";
      }
    }
  }
}

TEST(PredictiveStabilizer, TheHeuristicStepsWithoutACoMModification) {
  const SteppingInPlace s;
  PredictiveStabilizer stabilizer = s.make("heuristic");
  const StabilizerResult& r = stabilizer.solve(leaning(s.tick_in_swing(0.1), 0.3, 0.0), s.plan);
  EXPECT_EQ(r.mode, StabilizerMode::kHeuristic);
  EXPECT_GT(r.step_offset.x(), 0.005);
  for (const auto& u : r.u)
    EXPECT_TRUE(all_zero(u));
  EXPECT_EQ(r.stats[0].iterations, 0);
}

// nominal_gait: the state seen at a phase of the step is learned as the undisturbed gait, and
// from then on only a deviation from it is answered. The same lean at the same phase again is
// left alone (no step modification, u = 0), where the paper's cost modifies it; a lean beyond
// it is answered.
TEST(PredictiveStabilizer, WithANominalGaitTheLearnedLeanIsLeftAlone) {
  const SteppingInPlace s;
  // the small lean must be answered without the nominal gait
  PredictiveStabilizerConfig c = s.mpc_config("always");
  c.nominal_gait.directions = "both";
  PredictiveStabilizer stabilizer(c, s.masses);
  const uint64_t tick = s.tick_in_swing(0.1);
  const StabilizerInput lean = leaning(tick, 0.1, 0.15);
  const StabilizerResult first = stabilizer.solve(lean, s.plan);  // learns the phase
  ASSERT_TRUE(first.has_step);
  EXPECT_GT(first.step_offset.norm(), 0.002) << "without a nominal gait the lean is answered";
  stabilizer.reset();  // no warm start: what the second solve sees is its own
  const StabilizerResult& again = stabilizer.solve(lean, s.plan);
  EXPECT_LT(again.step_offset.norm(), 1e-9);
  for (const auto& u : again.u)
    EXPECT_TRUE(std::all_of(u.begin(), u.end(), [](double v) { return std::abs(v) < 1e-9; }));
  EXPECT_LT(again.stats[0].initial_cost, 1e-12);

  stabilizer.reset();
  const StabilizerResult& pushed = stabilizer.solve(leaning(tick, 0.4, 0.15), s.plan);
  EXPECT_GT(pushed.step_offset.x(), 0.005) << "a forward push beyond the nominal lean";
}

TEST(NominalGait, LearnsPerSideAndPhaseAndNotAPush) {
  NominalGaitConfig c;
  c.learning_rate = 0.5;
  NominalGait table(c);
  NominalGait::Vector4d x;
  EXPECT_FALSE(table.lookup(0, 0.3, x)) << "nothing learned yet";
  NominalGait::Vector4d lean(-0.01, 0.014, 0.0, 0.02);
  EXPECT_TRUE(table.learn(0, 0.3, lean));
  ASSERT_TRUE(table.lookup(0, 0.305, x)) << "the same 20 ms bin";
  EXPECT_EQ(x, lean) << "a bin's first sample is taken as it is";
  EXPECT_FALSE(table.lookup(1, 0.3, x)) << "the other side is its own";
  EXPECT_FALSE(table.lookup(0, 0.34, x)) << "another phase";
  NominalGait::Vector4d next(-0.01, 0.018, 0.0, 0.02);
  EXPECT_TRUE(table.learn(0, 0.3, next));
  table.lookup(0, 0.3, x);
  EXPECT_NEAR(x[1], 0.016, 1e-12) << "averaged in with the learning rate";
  NominalGait::Vector4d push(-0.01, 0.016 + 0.03, 0.0, 0.2);  // 0.03 + 0.1 s * 0.18 > 2 deg
  EXPECT_FALSE(table.learn(0, 0.3, push));
  table.lookup(0, 0.3, x);
  EXPECT_NEAR(x[1], 0.016, 1e-12) << "a push is not learned as the gait";
  EXPECT_FALSE(table.learn(1, 0.3, NominalGait::Vector4d(0.0, 0.05, 0.0, 0.0)))
      << "nor as a first sample";
  EXPECT_FALSE(table.learn(0, c.max_phase_s + 0.1, lean)) << "beyond the phases kept";
  EXPECT_FALSE(table.learn(0, 0.3, NominalGait::Vector4d(0.0, std::nan(""), 0.0, 0.0)));
  table.clear();
  EXPECT_FALSE(table.lookup(0, 0.3, x));
}

// Within freeze_before_touchdown_s of the touchdown the step is not changed any more, however
// the state changes: the swing foot is about to land where the last solve put it.
TEST(PredictiveStabilizer, TheStepIsFrozenJustBeforeItsTouchdown) {
  const SteppingInPlace s;
  PredictiveStabilizer stabilizer = s.make("mpc");
  const auto& step = s.first_step();
  const auto before =
      static_cast<uint64_t>(std::lround(
          (step.t_touchdown_s - s.config.algorithm.freeze_before_touchdown_s) * 1000.0)) -
      20 - static_cast<uint64_t>(s.config.algorithm.apply_delay_ticks);
  const Eigen::Vector2d planned = stabilizer.solve(leaning(before, 0.3, 0.0), s.plan).step_offset;
  const StabilizerResult& frozen = stabilizer.solve(leaning(before + 20, -0.5, 0.5), s.plan);
  ASSERT_TRUE(frozen.has_step);
  EXPECT_EQ(frozen.step_index, step.index);
  EXPECT_EQ(frozen.step_offset, planned);
}

// The next solve of the same step starts from the last solution (eq. (20)), so the same
// state 20 ms later costs no more than it did after the first solve's iterations started cold.
TEST(PredictiveStabilizer, TheNextSolveOfTheSameStepStartsWarm) {
  const SteppingInPlace s;
  PredictiveStabilizer warm = s.make("mpc");
  const uint64_t tick = s.tick_in_swing(0.1);
  warm.solve(leaning(tick, 0.3, 0.2), s.plan);
  const StabilizerResult& second = warm.solve(leaning(tick + 20, 0.3, 0.2), s.plan);
  PredictiveStabilizer cold = s.make("mpc");
  const StabilizerResult& alone = cold.solve(leaning(tick + 20, 0.3, 0.2), s.plan);
  for (int d = 0; d < 2; ++d) {
    EXPECT_LE(second.stats[static_cast<std::size_t>(d)].initial_cost,
              alone.stats[static_cast<std::size_t>(d)].initial_cost)
        << "direction " << d;
  }
}

// While the plan walks, u's bound opens only with the measured lean (u_gate): undisturbed it
// stays 0, which ungated (mode never) it is not: the model's walking prediction alone drives
// u; a lean past lean_begin opens it within the bound. Stepping in place u is never gated.
TEST(PredictiveStabilizer, WhileThePlanWalksOnlyALeanOpensTheComModification) {
  SteppingInPlace s;
  s.plan = walking_plan(s.robot);
  // A step in the middle of the walk, its swing just begun.
  ASSERT_GE(s.plan.footsteps.size(), 6u);
  const pattern::Footstep& step = s.plan.footsteps.at(3);
  const auto tick = static_cast<uint64_t>(
      std::lround((step.t_liftoff_s + 0.1 * (step.t_touchdown_s - step.t_liftoff_s)) * 1000.0));
  auto any_u = [](const StabilizerResult& r) {
    for (const auto& u : r.u)
      for (const double v : u)
        if (v != 0.0) return true;
    return false;
  };
  PredictiveStabilizerConfig c = s.mpc_config("always");  // the u gate alone
  c.u_gate.mode = "walking";
  {
    PredictiveStabilizer gated(c, s.masses);
    const StabilizerResult& r = gated.solve(leaning(tick, 0.0, 0.0), s.plan);
    ASSERT_TRUE(r.has_step);
    EXPECT_EQ(r.step_index, step.index);
    EXPECT_FALSE(any_u(r)) << "undisturbed walking: u stays closed";
  }
  {
    PredictiveStabilizer gated(c, s.masses);
    // lean = 0.1 s x 0.6 rad/s = 0.06 rad, between lean_begin and lean_full: a smoothstep share
    // of u_max.
    const double lean = c.u_gate.rate_time_s * 0.6;
    const double x = (lean - c.u_gate.lean_begin_rad) / (c.u_gate.lean_full_rad - c.u_gate.lean_begin_rad);
    ASSERT_GT(x, 0.0);
    ASSERT_LT(x, 1.0);
    const double bound = x * x * (3.0 - 2.0 * x) * c.solver.u_max;
    const StabilizerResult& r = gated.solve(leaning(tick, 0.6, 0.0), s.plan);
    EXPECT_GT(std::abs(r.u[0].front()), 0.0) << "a forward lean opens the sagittal u";
    double largest = 0.0;
    for (const double v : r.u[0]) largest = std::max(largest, std::abs(v));
    EXPECT_LE(largest, bound + 1e-12) << "the gated bound " << bound << " of u_max " << c.solver.u_max;
    EXPECT_FALSE(std::any_of(r.u[1].begin(), r.u[1].end(), [](double v) { return v != 0.0; }))
        << "the lateral u stays closed: no lean there";
  }
  c.u_gate.mode = "never";
  PredictiveStabilizer ungated(c, s.masses);
  EXPECT_TRUE(any_u(ungated.solve(leaning(tick, 0.0, 0.0), s.plan)))
      << "ungated, the walking plan alone moves u (what the gate is for)";
}

// engage.mode on_lean: no output until a lean above its bound, then the full mpc (a step in
// the air starts from (21)'s Delta L^0) until hold_s after the lean was last above it; with
// `together` a lean in one direction engages both.
TEST(PredictiveStabilizer, OnLeanTheMpcActsFromAPushOnUntilHoldSAfterIt) {
  const SteppingInPlace s;
  PredictiveStabilizerConfig c = s.mpc_config("on_lean");
  c.engage.hold_s = 1.6;
  c.engage.return_omega = 0.0;  // the return of a left CoM offset: its own test below
  auto silent = [](const StabilizerResult& r, int d) {
    const auto du = static_cast<std::size_t>(d);
    return r.step_offset[d] == 0.0 && r.stats[du].iterations == 0 && all_zero(r.u[du]);
  };
  const uint64_t tick = s.tick_in_swing(0.1);
  // A forward lean rate with lean = 0.1 s x rate above sagittal_lean_rad, none laterally.
  const double rate = 1.5 * c.engage.sagittal_lean_rad / c.engage.rate_time_s;
  for (const bool together : {false, true}) {
    SCOPED_TRACE(together ? "together" : "per direction");
    c.engage.together = together;
    PredictiveStabilizer stabilizer(c, s.masses);
    const StabilizerResult calm = stabilizer.solve(leaning(tick, 0.0, 0.0), s.plan);
    ASSERT_TRUE(calm.has_step);
    EXPECT_TRUE(silent(calm, 0) && silent(calm, 1)) << "no lean yet: nothing is modified";
    const StabilizerResult pushed = stabilizer.solve(leaning(tick + 20, rate, 0.0), s.plan);
    EXPECT_EQ(pushed.step_index, calm.step_index) << "the same step, engaged in its swing";
    EXPECT_GT(pushed.step_offset.x(), 0.005) << "the push is answered by a longer step";
    EXPECT_GT(pushed.stats[0].iterations, 0);
    EXPECT_EQ(silent(pushed, 1), !together) << "the lateral direction, no lean of its own";
    // A lean below the bound: answered until hold_s after the push's lean, then not.
    const auto hold_ticks = static_cast<uint64_t>(std::lround(c.engage.hold_s * 1000.0));
    const double small_rate = rate / 3.0;
    const StabilizerResult held =
        stabilizer.solve(leaning(tick + hold_ticks, small_rate, 0.0), s.plan);
    EXPECT_FALSE(silent(held, 0)) << "still within hold_s";
    const StabilizerResult after =
        stabilizer.solve(leaning(tick + hold_ticks + 40, small_rate, 0.0), s.plan);
    EXPECT_TRUE(silent(after, 0) && silent(after, 1)) << "hold_s after the push's lean";
  }
  c.engage.mode = "always";
  PredictiveStabilizer always(c, s.masses);
  EXPECT_FALSE(silent(always.solve(leaning(tick, 0.0, 0.0), s.plan), 1))
      << "always on, the planned gait alone is answered (what on_lean is for)";
  c.engage.mode = "sometimes";
  EXPECT_THROW(PredictiveStabilizer(c, s.masses), std::invalid_argument);
}

// Disengaged, the CoM modification an engagement left returns to the plan (engage.return_omega):
// u opposes the executed offset and rate within u's bound, nothing is optimized, no step is
// moved, and the offset integrated over the horizon shrinks. A direction without an offset
// gets u = 0; with return_omega 0 u stays 0 and the offset keeps its rate (the drift that made
// push_in_place fall 7 s after its forward push).
TEST(PredictiveStabilizer, DisengagedTheCoMModificationReturnsToThePlan) {
  const SteppingInPlace s;
  PredictiveStabilizerConfig c = s.mpc_config("on_lean");
  c.engage.return_omega = 2.0;
  StabilizerInput in = leaning(s.tick_in_swing(0.1), 0.0, 0.0);  // calm: not engaged
  in.com_offset = Eigen::Vector2d(-0.03, 0.0);                   // 3 cm behind the plan
  in.com_velocity_offset = Eigen::Vector2d(-0.007, 0.0);         // and moving away
  PredictiveStabilizer stabilizer(c, s.masses);
  const StabilizerResult r = stabilizer.solve(in, s.plan);
  ASSERT_TRUE(r.has_step);
  EXPECT_EQ(r.stats[0].iterations + r.stats[1].iterations, 0) << "nothing is optimized";
  EXPECT_EQ(r.step_offset.x(), 0.0);
  EXPECT_EQ(r.step_offset.y(), 0.0);
  EXPECT_TRUE(all_zero(r.u[1])) << "no lateral offset: no lateral u";
  const std::vector<double>& u = r.u[0];
  ASSERT_FALSE(u.empty());
  EXPECT_GT(u.front(), 0.0) << "u pulls the CoM forward, back to the plan";
  for (double v : u)
    EXPECT_LE(std::abs(v), c.solver.u_max + 1e-12);
  // The sagittal axis of the heading-0 T frame is world x: offset and rate in body-point units.
  const double ratio = s.masses.body() / s.masses.total;
  double offset = in.com_offset.x() / ratio, rate = in.com_velocity_offset.x() / ratio;
  const double start = std::abs(offset);
  for (double v : u) {
    offset += r.u_step_s * rate;
    rate += r.u_step_s * v;
  }
  EXPECT_LT(std::abs(offset), 0.7 * start) << "back towards the plan within the horizon";

  c.engage.return_omega = 0.0;
  PredictiveStabilizer still(c, s.masses);
  const StabilizerResult kept = still.solve(in, s.plan);
  EXPECT_TRUE(all_zero(kept.u[0])) << "return_omega 0: u = 0";
}

// A step that engages within engage.late_step_s of its touchdown keeps where it is going (moved
// in its last 0.1-0.2 s, the foot lands early, part way, and drags the robot); u still acts, and
// the next step is modified as usual. With late_step_s 0 the same solve moves the step.
TEST(PredictiveStabilizer, ALateEngagedStepKeepsWhereItIsGoing) {
  const SteppingInPlace s;
  PredictiveStabilizerConfig c = s.mpc_config("on_lean");
  c.engage.together = true;
  c.engage.late_step_s = 0.25;
  ASSERT_LT(c.freeze_before_touchdown_s, 0.2);
  const pattern::Footstep& step = s.first_step();
  // Applied 0.2 s before the touchdown: within late_step_s, before the freeze.
  const auto tick = static_cast<uint64_t>(std::lround((step.t_touchdown_s - 0.2) * 1000.0)) -
                    static_cast<uint64_t>(c.apply_delay_ticks);
  const double rate = 1.5 * c.engage.sagittal_lean_rad / c.engage.rate_time_s;
  for (const double late : {0.25, 0.0}) {
    SCOPED_TRACE(late > 0.0 ? "late_step_s 0.25" : "late_step_s 0");
    c.engage.late_step_s = late;
    PredictiveStabilizer stabilizer(c, s.masses);
    const StabilizerResult calm = stabilizer.solve(leaning(tick - 20, 0.0, 0.0), s.plan);
    ASSERT_TRUE(calm.has_step);
    EXPECT_EQ(calm.step_offset, Eigen::Vector2d::Zero());
    const StabilizerResult pushed = stabilizer.solve(leaning(tick, rate, 0.0), s.plan);
    ASSERT_EQ(pushed.step_index, step.index);
    EXPECT_GT(pushed.stats[0].iterations, 0) << "engaged";
    if (late > 0.0) {
      EXPECT_EQ(pushed.step_offset, Eigen::Vector2d::Zero()) << "the late step is left as it is";
      const StabilizerResult next_solve = stabilizer.solve(leaning(tick + 20, rate, 0.0), s.plan);
      EXPECT_EQ(next_solve.step_index, step.index);
      EXPECT_EQ(next_solve.step_offset, Eigen::Vector2d::Zero()) << "and stays so";
      // The following step, still engaged: modified.
      const pattern::Footstep& following = s.plan.footsteps.at(1);
      const StabilizerResult later =
          stabilizer.solve(leaning(tick_in_swing(following, 0.1), rate, 0.0), s.plan);
      ASSERT_TRUE(later.has_step);
      EXPECT_EQ(later.step_index, following.index);
      EXPECT_GT(later.step_offset.x(), 0.005) << "the next step answers the push";
    } else {
      EXPECT_GT(pushed.step_offset.x(), 0.005) << "without it the landing step is moved";
    }
  }
}

// Walking, the gait leans forward by itself (0.3 m/s: 0.7 deg on average, up to 1.8 deg, above
// the in-place bound of 1.1 deg): engage.walking_sagittal_lean_rad is the bound then, so that
// an undisturbed walk is left alone; a lean above it still engages.
TEST(PredictiveStabilizer, WhileWalkingTheWalkingLeanBoundEngages) {
  const SteppingInPlace s;
  const pattern::WalkingPattern walking = walking_plan(s.robot);
  ASSERT_GT(walking.footsteps.size(), 4u);
  // a step of the walk, not its start
  const uint64_t tick = tick_in_swing(walking.footsteps[3], 0.1);
  PredictiveStabilizerConfig c = s.mpc_config("on_lean");
  c.engage.together = true;
  c.engage.sagittal_lean_rad = 0.02;
  auto engaged = [&](double walking_bound, double lean_rad, const pattern::WalkingPattern& plan,
                     uint64_t at) {
    c.engage.walking_sagittal_lean_rad = walking_bound;
    PredictiveStabilizer stabilizer(c, s.masses);
    const StabilizerResult& r =
        stabilizer.solve(leaning(at, lean_rad / c.engage.rate_time_s, 0.0), plan);
    EXPECT_TRUE(r.has_step);
    return r.stats[0].iterations > 0;
  };
  EXPECT_TRUE(engaged(-1.0, 0.028, walking, tick)) << "no walking bound: the in-place one";
  EXPECT_FALSE(engaged(0.035, 0.028, walking, tick)) << "below the walking bound";
  EXPECT_TRUE(engaged(0.035, 0.045, walking, tick)) << "above it";
  EXPECT_TRUE(engaged(0.035, 0.028, s.plan, s.tick_in_swing(0.1)))
      << "stepping in place the walking bound does not apply";
}

TEST(PredictiveStabilizer, AGateThatNeverOpensOrAnUnknownGateIsRefused) {
  const SteppingInPlace s;
  PredictiveStabilizerConfig c = s.config.algorithm;
  c.u_gate.lean_full_rad = c.u_gate.lean_begin_rad;
  EXPECT_THROW(PredictiveStabilizer(c, s.masses), std::invalid_argument);
  c = s.config.algorithm;
  c.u_gate.mode = "sometimes";
  EXPECT_THROW(PredictiveStabilizer(c, s.masses), std::invalid_argument);
}

// parallel_directions solves the lateral direction on a second thread: the directions share
// nothing but the inputs, so the results are the same bit for bit as solving one after the
// other, over solves that cross steps (new Delta L^0, warm starts, the freeze).
TEST(PredictiveStabilizer, SolvingTheDirectionsInParallelGivesTheSameResult) {
  SteppingInPlace s;
  const pattern::WalkingPattern stepping = s.plan;
  const pattern::WalkingPattern walking = walking_plan(s.robot);
  for (const auto& [mode, plan] : {std::pair<std::string, const pattern::WalkingPattern*>{"mpc", &stepping},
                                   {"heuristic", &stepping},
                                   {"mpc", &walking}}) {
    SCOPED_TRACE(mode + (plan == &walking ? " walking" : " stepping in place"));
    s.plan = *plan;
    PredictiveStabilizerConfig c = s.config.algorithm;
    c.mode = mode;
    c.engage.mode = "always";  // every solve solves, also at the small leans
    c.parallel_directions = false;
    PredictiveStabilizer serial(c, s.masses);
    c.parallel_directions = true;
    PredictiveStabilizer parallel(c, s.masses);
    const uint64_t first = s.tick_in_swing(0.0);
    for (uint64_t tick = first; tick < first + 2400; tick += 20) {
      const double t = static_cast<double>(tick) * 1e-3;
      const StabilizerInput in = leaning(tick, 0.3 * std::sin(3.0 * t), 0.2 * std::cos(2.0 * t));
      const StabilizerResult& a = serial.solve(in, s.plan);
      const StabilizerResult& b = parallel.solve(in, s.plan);
      ASSERT_EQ(a.step_offset, b.step_offset) << "tick " << tick;
      ASSERT_EQ(a.foot_rotation, b.foot_rotation) << "tick " << tick;
      ASSERT_EQ(a.foot_height, b.foot_height) << "tick " << tick;
      for (std::size_t d = 0; d < 2; ++d) {
        ASSERT_EQ(a.u[d], b.u[d]) << "tick " << tick << " direction " << d;
        ASSERT_EQ(a.stats[d].final_cost, b.stats[d].final_cost) << "tick " << tick;
        ASSERT_EQ(a.stats[d].iterations, b.stats[d].iterations) << "tick " << tick;
      }
    }
    // predict() (u = 0, no optimization) through both paths too.
    const StabilizerInput in = leaning(first + 100, 0.4, -0.3);
    serial.predict(in, s.plan);
    parallel.predict(in, s.plan);
    for (Direction d : {Direction::kSagittal, Direction::kLateral}) {
      const auto& pa = serial.prediction(d);
      const auto& pb = parallel.prediction(d);
      ASSERT_EQ(pa.size(), pb.size());
      for (std::size_t k = 0; k < pa.size(); ++k) ASSERT_EQ(pa[k], pb[k]) << "predict, grid point " << k;
    }
  }
}

TEST(PredictiveStabilizer, ASolveAllocatesNothing) {
  const SteppingInPlace s;
  for (const std::string nominal : {"none", "both"}) {  // with the nominal gait's prediction too
    SCOPED_TRACE("nominal_gait.directions " + nominal);
    // every solve solves: the leans below stay under engage's bounds
    PredictiveStabilizerConfig c = s.mpc_config("always");
    c.nominal_gait.directions = nominal;
    PredictiveStabilizer stabilizer(c, s.masses);
    const uint64_t first = s.tick_in_swing(0.0);
    stabilizer.solve(leaning(first, 0.0, 0.0), s.plan);  // the first solve may set things up
    double sink = 0.0;
    lola::test::AllocationCounter counter;
    for (uint64_t tick = first + 20; tick < first + 2000; tick += 20)
      sink +=
          stabilizer.solve(leaning(tick, 0.2 * std::sin(tick * 1e-2), 0.1), s.plan).step_offset.x();
    EXPECT_EQ(counter.count(), 0);
    EXPECT_TRUE(std::isfinite(sink));
  }
}

}  // namespace
}  // namespace lola::mpc_stabilizer

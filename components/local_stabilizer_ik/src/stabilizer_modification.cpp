#include "lola/local_stabilizer_ik/stabilizer_modification.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lola::local_stabilizer_ik {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

Eigen::Vector2d rotate(double yaw, double x, double y) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * x - s * y, s * x + c * y};
}

bool finite(double x) {
  return std::isfinite(x);
}

// Quintic smootherstep and its derivatives on f in [0, 1].
double smootherstep(double f) {
  return f * f * f * (10.0 + f * (-15.0 + 6.0 * f));
}
double smootherstep_rate(double f) {
  return 30.0 * f * f * (1.0 - f) * (1.0 - f);
}
double smootherstep_acceleration(double f) {
  return 60.0 * f * (1.0 - f) * (1.0 - 2.0 * f);
}

Eigen::Quaterniond exp_rotation(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  if (angle < 1e-15) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, r / angle));
}

Eigen::Vector3d log_rotation(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.normalized());
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) {  // the shorter way round
    angle = 2.0 * M_PI - angle;
    axis = -axis;
  }
  return angle * axis;
}

// Angular velocity (world axes) of exp(r(t)) for rdot: the left Jacobian of SO(3).
Eigen::Vector3d rotation_vector_rate_to_angular_velocity(const Eigen::Vector3d& r,
                                                         const Eigen::Vector3d& rdot) {
  const double angle = r.norm();
  double a, b;
  if (angle < 1e-6) {
    a = 0.5 - angle * angle / 24.0;
    b = 1.0 / 6.0 - angle * angle / 120.0;
  } else {
    a = (1.0 - std::cos(angle)) / (angle * angle);
    b = (angle - std::sin(angle)) / (angle * angle * angle);
  }
  const Eigen::Vector3d cross = r.cross(rdot);
  return rdot + a * cross + b * r.cross(cross);
}

}  // namespace

const char* check_command(const StabilizerCommand& c) {
  if (c.u_x_count < 0 || c.u_x_count > kMaxStabilizerSamples)
    return "u_x: sample count out of [0, 512]";
  if (c.u_y_count < 0 || c.u_y_count > kMaxStabilizerSamples)
    return "u_y: sample count out of [0, 512]";
  if (!finite(c.u_step_s)) return "u_step_s is not finite";
  if (!(c.u_step_s > 0.0)) return "u_step_s <= 0";
  const auto mode = static_cast<uint8_t>(c.mode);
  if (mode > static_cast<uint8_t>(StabilizerMode::kMpc)) return "unknown mode";
  if (!finite(c.frame_yaw)) return "frame_yaw is not finite";
  if (!c.step_offset.allFinite()) return "step_offset is not finite";
  if (!c.foot_rotation.allFinite()) return "foot_rotation is not finite";
  if (!finite(c.foot_height)) return "foot_height is not finite";
  for (int i = 0; i < c.u_x_count; ++i)
    if (!finite(c.u_x[i])) return "u_x is not finite";
  for (int i = 0; i < c.u_y_count; ++i)
    if (!finite(c.u_y[i])) return "u_y is not finite";
  return nullptr;
}

double body_mass_ratio(const model::Robot& robot) {
  const model::Model& m = robot.model;
  double foot = 0.0;
  for (model::Side side : model::kSides) {
    const model::FrameIndex sole = robot.description.sole_frames[side];
    foot += m.subtree_mass(m.frames()[sole].body);
  }
  return 1.0 - foot / m.total_mass();  // 1 - 2 m_f / M with m_f the mean of both feet
}

StabilizerModification::StabilizerModification(const StabilizerModificationConfig& config,
                                               const model::Robot& robot, double tick_s)
    : StabilizerModification(config, local_stabilizer_ik::body_mass_ratio(robot), tick_s) {}

StabilizerModification::StabilizerModification(const StabilizerModificationConfig& config,
                                               double mass_ratio_from_model, double tick_s)
    : config_(config),
      ratio_(config.body_mass_ratio > 0.0 ? config.body_mass_ratio : mass_ratio_from_model),
      dt_(tick_s),
      stale_ticks_(static_cast<uint64_t>(std::llround(config.stale_after_s / tick_s))) {
  if (!(ratio_ > 0.0 && ratio_ <= 1.0))
    throw std::invalid_argument(
        "StabilizerModification: body mass ratio m_b / M must be in (0, 1]");
  if (!(tick_s > 0.0)) throw std::invalid_argument("StabilizerModification: tick_s <= 0");
  if (!(config.fade_time_s > 0.0))
    throw std::invalid_argument("StabilizerModification: fade_time_s <= 0");
}

void StabilizerModification::reset() {
  pending_count_ = 0;
  has_current_ = false;
  new_in_force_ = false;
  have_newest_ = false;
  newest_apply_tick_ = 0;
  engaged_ = false;
  have_tick_ = false;
  last_tick_ = 0;
  fade_state_ = 0.0;
  weight_ = weight_rate_ = weight_acceleration_ = 0.0;
  stale_counted_ = false;
  body_offset_.setZero();
  body_velocity_.setZero();
  body_acceleration_.setZero();
  com_offset_.setZero();
  com_velocity_.setZero();
  com_acceleration_.setZero();
  for (Foot& f : feet_)
    f = Foot{};
  revision_count_ = 0;
  revision_next_ = 0;
  ++counters_.resets;
}

StabilizerModification::Offer StabilizerModification::offer(const StabilizerCommand& command) {
  const char* why = check_command(command);
  if (!why && have_newest_ && command.apply_tick <= newest_apply_tick_)
    why = "apply_tick not after the newest accepted command's (redelivery or out of order)";
  if (!why && pending_count_ == kMaxPending && have_tick_) {
    // A burst (late deliveries): of the commands that are all due at the next apply() only
    // the newest will be in force; the older ones are superseded now.
    while (pending_count_ >= 2 && pending_[1].apply_tick <= last_tick_ + 1) {
      for (int i = 1; i < pending_count_; ++i)
        pending_[i - 1] = pending_[i];
      --pending_count_;
      ++counters_.commands_superseded;
    }
  }
  if (!why && pending_count_ == kMaxPending) why = "too many commands waiting for their apply_tick";
  if (why) {
    problem_ = why;
    ++counters_.commands_rejected;
    return Offer::kRejected;
  }
  if (have_tick_ && command.apply_tick <= last_tick_) ++counters_.commands_late;
  StabilizerCommand& slot = pending_[pending_count_++];
  slot = command;
  if (slot.mode == StabilizerMode::kOff) {  // no modification: u = 0, Gamma = 0
    slot.u_x_count = slot.u_y_count = 0;
    slot.step_offset.setZero();
    slot.foot_rotation.setZero();
    slot.foot_height = 0.0;
  }
  newest_apply_tick_ = command.apply_tick;
  have_newest_ = true;
  ++counters_.commands_accepted;
  return Offer::kAccepted;
}

bool StabilizerModification::promote(uint64_t tick) {
  bool any = false;
  while (pending_count_ > 0 && pending_[0].apply_tick <= tick) {
    if (new_in_force_) ++counters_.commands_superseded;  // its Gamma never taken
    current_ = pending_[0];
    for (int i = 1; i < pending_count_; ++i)
      pending_[i - 1] = pending_[i];
    --pending_count_;
    has_current_ = true;
    new_in_force_ = true;
    stale_counted_ = false;
    any = true;
  }
  return any;
}

Eigen::Vector2d StabilizerModification::u_world(uint64_t tick) const {
  if (!has_current_ || tick < current_.apply_tick) return Eigen::Vector2d::Zero();
  const double elapsed = static_cast<double>(tick - current_.apply_tick) * dt_;
  const double index = std::floor(elapsed / current_.u_step_s + 1e-9);
  if (index >= static_cast<double>(kMaxStabilizerSamples)) return Eigen::Vector2d::Zero();
  const int i = static_cast<int>(index);
  const double ux = i < current_.u_x_count ? current_.u_x[i] : 0.0;
  const double uy = i < current_.u_y_count ? current_.u_y[i] : 0.0;
  return rotate(current_.frame_yaw, ux, uy);
}

void StabilizerModification::integrate_to(uint64_t tick) {
  if (have_tick_) {
    for (uint64_t k = last_tick_ + 1; k <= tick; ++k) {
      promote(k - 1);  // the command in force over [t_{k-1}, t_k)
      const Eigen::Vector2d a = u_world(k - 1);
      body_offset_ += body_velocity_ * dt_ + 0.5 * dt_ * dt_ * a;
      body_velocity_ += dt_ * a;
    }
  }
  promote(tick);
  body_acceleration_ = u_world(tick);
  const double limit = config_.max_com_offset / ratio_;  // on Delta x_b
  const double norm = body_offset_.norm();
  if (norm > limit) {
    const Eigen::Vector2d n = body_offset_ / norm;
    body_offset_ = limit * n;
    const double outward = n.dot(body_velocity_);
    if (outward > 0.0) body_velocity_ -= outward * n;
    const double outward_acceleration = n.dot(body_acceleration_);
    if (outward_acceleration > 0.0) body_acceleration_ -= outward_acceleration * n;
    ++counters_.com_offset_clamped;
  }
}

void StabilizerModification::update_fade(uint64_t ticks) {
  const bool active = has_current_ && current_.mode != StabilizerMode::kOff;
  const bool fresh = active && last_tick_ <= current_.apply_tick + stale_ticks_;
  if (active && !fresh && !stale_counted_) {
    ++counters_.stale_fades;
    stale_counted_ = true;
  }
  const double step = static_cast<double>(ticks) * dt_ / config_.fade_time_s;
  const double direction = fresh ? 1.0 : -1.0;
  fade_state_ = std::clamp(fade_state_ + direction * step, 0.0, 1.0);
  weight_ = smootherstep(fade_state_);
  weight_rate_ = direction * smootherstep_rate(fade_state_) / config_.fade_time_s;
  weight_acceleration_ =
      smootherstep_acceleration(fade_state_) / (config_.fade_time_s * config_.fade_time_s);
  if (!fresh && fade_state_ == 0.0) clear_modification();
}

void StabilizerModification::clear_modification() {
  has_current_ = false;
  new_in_force_ = false;
  body_offset_.setZero();
  body_velocity_.setZero();
  body_acceleration_.setZero();
  for (Foot& f : feet_) {
    f.cmd.active = false;
    f.pending = false;
  }
}

bool StabilizerModification::known_revision(uint32_t revision) const {
  for (int i = 0; i < revision_count_; ++i)
    if (revisions_[i] == revision) return true;
  return false;
}

StabilizerModification::State6 StabilizerModification::evaluate(const Blend& b,
                                                                uint64_t tick) const {
  State6 out;
  if (!b.active) return out;
  const double s = tick > b.origin ? static_cast<double>(tick - b.origin) * dt_ : 0.0;
  const bool done = s >= b.duration;
  for (int j = 0; j < 6; ++j) {
    const pattern::ChannelState x = pattern::evaluate_polynomial(b.c[j], done ? b.duration : s);
    out.p[j] = x.position;
    out.v[j] = done ? 0.0 : x.velocity;
    out.a[j] = done ? 0.0 : x.acceleration;
  }
  return out;
}

void StabilizerModification::start_blend(Blend& b, uint64_t tick, const State6& from,
                                         const Vector6d& to, double duration) const {
  b.active = true;
  b.origin = tick;
  b.duration = std::max(duration, dt_);
  for (int j = 0; j < 6; ++j)
    b.c[j] =
        pattern::quintic_hermite({from.p[j], from.v[j], from.a[j]}, {to[j], 0.0, 0.0}, b.duration);
}

void StabilizerModification::engage(const pattern::PatternSample& sample, TaskTargets& targets) {
  engaged_ = true;
  for (int side = 0; side < 2; ++side) {
    Foot& f = feet_[side];
    f = Foot{};
    f.stance = sample.feet[side].contact == pattern::Contact::kStance;
    f.hold_position = f.stance_position = targets.feet[side].position;
    f.hold_orientation = f.stance_orientation = targets.feet[side].orientation;
  }
}

void StabilizerModification::take_step_target(uint64_t tick, const pattern::WalkingPattern& plan,
                                              const pattern::PatternSample& sample) {
  const StabilizerCommand& c = current_;
  if (c.mode == StabilizerMode::kOff) return;
  const pattern::Footstep* step = nullptr;
  for (const pattern::Footstep& s : plan.footsteps)
    if (s.index == c.step_index) step = &s;
  const double t = sample.t;
  bool usable = known_revision(c.plan_revision) && step && t < step->t_touchdown_s;
  if (usable) {  // that foot's next step: none of its steps lands before it
    for (const pattern::Footstep& s : plan.footsteps)
      if (s.side == step->side && s.t_touchdown_s > t && s.t_touchdown_s < step->t_touchdown_s)
        usable = false;
  }
  if (!usable) {
    ++counters_.step_targets_ignored;
    return;
  }
  const double lx =
      std::clamp(c.step_offset.x(), -config_.max_step_offset, config_.max_step_offset);
  const double ly =
      std::clamp(c.step_offset.y(), -config_.max_step_offset, config_.max_step_offset);
  const double cx =
      std::clamp(c.foot_rotation.x(), -config_.max_foot_rotation, config_.max_foot_rotation);
  const double cy =
      std::clamp(c.foot_rotation.y(), -config_.max_foot_rotation, config_.max_foot_rotation);
  const double dz = std::clamp(c.foot_height, -config_.max_foot_height, config_.max_foot_height);
  if (lx != c.step_offset.x() || ly != c.step_offset.y() || cx != c.foot_rotation.x() ||
      cy != c.foot_rotation.y() || dz != c.foot_height)
    ++counters_.commands_clamped;
  Vector6d target;
  target.head<2>() = rotate(c.frame_yaw, lx, ly);
  target[2] = dz;
  target.segment<2>(3) = rotate(c.frame_yaw, cx, cy);
  target[5] = 0.0;

  if (t > step->t_touchdown_s - config_.freeze_before_touchdown_s) {
    ++counters_.step_targets_frozen;
    return;
  }
  Foot& f = feet_[pattern::foot_index(step->side)];
  if (sample.feet[pattern::foot_index(step->side)].contact == pattern::Contact::kSwing) {
    const State6 from = evaluate(f.cmd, tick);
    start_blend(f.cmd, tick, from, target, step->t_touchdown_s - t);
    f.cmd_step = step->index;
  } else {  // in stance before its liftoff: starts at the liftoff
    f.pending = true;
    f.pending_step = step->index;
    f.pending_target = target;
  }
}

void StabilizerModification::update_foot(int side, uint64_t tick,
                                         const pattern::WalkingPattern& plan,
                                         const pattern::PatternSample& sample, FootTarget& target) {
  Foot& f = feet_[side];
  const pattern::FootSample& planned = sample.feet[side];
  const bool stance = planned.contact == pattern::Contact::kStance;
  const Eigen::Quaterniond planned_orientation = target.orientation;  // R_id (to_task_targets)
  const double t = sample.t;

  if (f.stance && !stance) {  // liftoff: the stance offset continues as the carry blend
    State6 from;
    from.p.head<3>() = f.stance_position - planned.position;
    from.v.head<3>() = -planned.velocity;
    from.a.head<3>() = -planned.acceleration;
    from.p.tail<3>() = log_rotation(f.stance_orientation * planned_orientation.conjugate());
    from.v.tail<3>() = Eigen::Vector3d(0.0, 0.0, -planned.yaw_rate);
    from.a.tail<3>() = Eigen::Vector3d(0.0, 0.0, -planned.yaw_acceleration);
    double touchdown = t + config_.fade_time_s;  // no step in the plan: fallback
    uint32_t index = 0;
    bool found = false;
    if (sample.footstep >= 0 && sample.footstep < static_cast<int>(plan.footsteps.size())) {
      const pattern::Footstep& s = plan.footsteps[sample.footstep];
      if (pattern::foot_index(s.side) == side) {
        touchdown = s.t_touchdown_s;
        index = s.index;
        found = true;
      }
    }
    start_blend(f.carry, tick, from, Vector6d::Zero(), touchdown - t);
    f.cmd.active = false;
    if (f.pending && found && f.pending_step == index) {
      start_blend(f.cmd, tick, State6{}, f.pending_target, touchdown - t);
      f.cmd_step = index;
    }
    f.pending = false;
  }

  FootOffset& o = f.offset;
  if (!stance || !f.stance) {  // in the air, or landing now: carry + w cmd at this tick
    const State6 carry = evaluate(f.carry, tick);
    const State6 cmd = evaluate(f.cmd, tick);
    const double w = weight_, wd = weight_rate_, wdd = weight_acceleration_;
    const Vector6d p = carry.p + w * cmd.p;
    const Vector6d v = carry.v + w * cmd.v + wd * cmd.p;
    const Vector6d a = carry.a + w * cmd.a + 2.0 * wd * cmd.v + wdd * cmd.p;
    o.position = p.head<3>();
    o.velocity = v.head<3>();
    o.acceleration = a.head<3>();
    o.rotation = p.tail<3>();
    o.rotation_rate = v.tail<3>();
  }
  if (!stance) {
    const Eigen::Quaterniond r_off = exp_rotation(o.rotation);
    target.position += o.position;
    target.linear_velocity += o.velocity;
    target.orientation = (r_off * planned_orientation).normalized();
    target.angular_velocity =
        rotation_vector_rate_to_angular_velocity(o.rotation, o.rotation_rate) +
        r_off * target.angular_velocity;
  } else {
    if (!f.stance) {  // touchdown: hold what is executed now
      f.hold_position = target.position + o.position;
      f.hold_orientation = (exp_rotation(o.rotation) * planned_orientation).normalized();
      f.hold_height = o.position.z();
      f.hold_tilt = Eigen::Vector3d(o.rotation.x(), o.rotation.y(), 0.0);
      f.touchdown_tick = tick;
      f.carry.active = false;
      f.cmd.active = false;
    }
    // The held height and tilt go back to the plan (header comment): released 0 -> 1 of
    // what they were at the touchdown, relative to the hold (a re-anchored plan makes no jump).
    double released = 0.0, released_rate = 0.0;
    if (config_.landed_release_s > 0.0) {
      const double s = std::min(
          1.0, static_cast<double>(tick - f.touchdown_tick) * dt_ / config_.landed_release_s);
      released = smootherstep(s);
      released_rate = s < 1.0 ? smootherstep_rate(s) / config_.landed_release_s : 0.0;
    }
    // Settling onto the plan (the re-anchored one once the planner answered the touchdown),
    // at a bounded speed (header comment).
    Eigen::Vector3d settle_velocity = Eigen::Vector3d::Zero();
    double settle_yaw_rate = 0.0;
    if (tick > f.touchdown_tick) {
      if (config_.stance_settle_speed > 0.0) {
        Eigen::Vector2d d = planned.position.head<2>() - f.hold_position.head<2>();
        const double most = config_.stance_settle_speed * dt_;
        if (d.norm() > most) d *= most / d.norm();
        f.hold_position.head<2>() += d;
        settle_velocity.head<2>() = d / dt_;
      }
      if (config_.stance_settle_yaw_rate > 0.0) {
        const auto yaw_of = [](const Eigen::Quaterniond& q) {
          return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                            1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
        };
        double d =
            std::remainder(yaw_of(planned_orientation) - yaw_of(f.hold_orientation), 2.0 * M_PI);
        const double most = config_.stance_settle_yaw_rate * dt_;
        d = std::clamp(d, -most, most);
        f.hold_orientation = (Eigen::Quaterniond(Eigen::AngleAxisd(d, Eigen::Vector3d::UnitZ())) *
                              f.hold_orientation)
                                 .normalized();
        settle_yaw_rate = d / dt_;
      }
    }
    const Eigen::Vector3d height_rate(0.0, 0.0, -released_rate * f.hold_height);
    const Eigen::Quaterniond untilt = exp_rotation(-released * f.hold_tilt);
    f.stance_position = f.hold_position;
    f.stance_position.z() -= released * f.hold_height;
    f.stance_orientation = (untilt * f.hold_orientation).normalized();
    o.position = f.stance_position - planned.position;
    o.velocity = height_rate + settle_velocity - planned.velocity;
    o.acceleration = -planned.acceleration;
    o.rotation = log_rotation(f.stance_orientation * planned_orientation.conjugate());
    o.rotation_rate = -released_rate * f.hold_tilt +
                      Eigen::Vector3d(0.0, 0.0, settle_yaw_rate - planned.yaw_rate);
    target.position = f.stance_position;
    target.orientation = f.stance_orientation;
    target.linear_velocity = height_rate + settle_velocity;
    target.angular_velocity =
        -released_rate * f.hold_tilt + Eigen::Vector3d(0.0, 0.0, settle_yaw_rate);
  }
  f.stance = stance;
}

void StabilizerModification::apply(uint64_t tick, const pattern::WalkingPattern& plan,
                                   const pattern::PatternSample& sample, TaskTargets& targets) {
  if (have_tick_ && (tick < last_tick_ || tick - last_tick_ > kMaxTickGap)) reset();
  bool switched = false;
  if (revision_count_ == 0 ||
      revisions_[(revision_next_ + kRevisionMemory - 1) % kRevisionMemory] != plan.revision) {
    switched = revision_count_ > 0;
    revisions_[revision_next_] = plan.revision;
    revision_next_ = (revision_next_ + 1) % kRevisionMemory;
    revision_count_ = std::min(revision_count_ + 1, kRevisionMemory);
  }
  const uint64_t ticks = have_tick_ ? tick - last_tick_ : 1;
  new_in_force_ = false;
  integrate_to(tick);
  have_tick_ = true;
  last_tick_ = tick;
  update_fade(ticks);
  // A revision that took over the CoM modification at its start (header comment). Only at
  // the switch itself: a plan already running when this process started is left alone.
  if (switched && engaged_ && tick >= plan.start_tick && tick - plan.start_tick <= kAbsorbWindowTicks &&
      (plan.absorbed_com_offset.squaredNorm() > 0.0 || plan.absorbed_com_velocity_offset.squaredNorm() > 0.0)) {
    const double scale = ratio_ * std::max(weight_, 0.5);
    body_offset_ -= plan.absorbed_com_offset / scale;
    body_velocity_ -= plan.absorbed_com_velocity_offset / scale;
    ++counters_.com_offsets_absorbed;
  }

  if (!engaged_) {
    if (!has_current_ || current_.mode == StabilizerMode::kOff) return;
    engage(sample, targets);
  }
  if (new_in_force_) take_step_target(tick, plan, sample);

  const double w = weight_, wd = weight_rate_, wdd = weight_acceleration_;
  com_offset_ = ratio_ * w * body_offset_;
  com_velocity_ = ratio_ * (w * body_velocity_ + wd * body_offset_);
  com_acceleration_ =
      ratio_ * (w * body_acceleration_ + 2.0 * wd * body_velocity_ + wdd * body_offset_);
  targets.com_position.head<2>() += com_offset_;
  targets.com_velocity.head<2>() += com_velocity_;
  targets.com_acceleration.head<2>() += com_acceleration_;
  for (int side = 0; side < 2; ++side)
    update_foot(side, tick, plan, sample, targets.feet[side]);
}

Eigen::Vector3d StabilizerModification::swing_foot_offset() const {
  for (const Foot& f : feet_)
    if (!f.stance) return f.offset.position;
  return Eigen::Vector3d::Zero();
}

}  // namespace lola::local_stabilizer_ik

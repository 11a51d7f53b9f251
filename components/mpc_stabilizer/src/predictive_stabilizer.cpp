#include "lola/mpc_stabilizer/predictive_stabilizer.hpp"

#include <pthread.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace lola::mpc_stabilizer {
namespace {

constexpr Direction kDirections[2] = {Direction::kSagittal, Direction::kLateral};

void quintic_blend(double t, double t_begin, double t_end, double& s, double& sd, double& sdd) {
  if (t_end <= t_begin || t >= t_end) {
    s = t >= t_end ? 1.0 : 0.0;
    sd = sdd = 0.0;
    return;
  }
  if (t <= t_begin) {
    s = sd = sdd = 0.0;
    return;
  }
  const double T = t_end - t_begin, x = (t - t_begin) / T;
  s = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
  sd = 30.0 * x * x * (1.0 - x) * (1.0 - x) / T;
  sdd = 60.0 * x * (1.0 - 3.0 * x + 2.0 * x * x) / (T * T);
}

// The model's masses and Theta are the robot's (MassSplit), whatever the config's model
// sections say: the observer runs the same (one model, components/observer/README.md).
PredictiveStabilizerConfig with_masses(PredictiveStabilizerConfig c, const MassSplit& m) {
  for (Direction d : kDirections) {
    ModelParameters* p = d == Direction::kSagittal ? &c.sagittal : &c.lateral;
    p->body_mass = m.body();
    p->foot_mass = m.foot;
    p->body_inertia = m.inertia[static_cast<std::size_t>(d)];
  }
  return c;
}

int horizon_steps(const PredictiveStabilizerConfig& c) {
  const int n = static_cast<int>(std::lround(c.horizon_s / c.euler_step_s));
  if (n < 1 || n > 2000)
    throw std::invalid_argument("mpc_stabilizer: horizon_s / euler_step_s = " + std::to_string(n) +
                                " steps (1..2000)");
  return n;
}

}  // namespace

// The lateral direction's solve on its own thread while the caller solves the sagittal one.
// The thread is created with the stabilizer (it inherits the creator's scheduling: a node at
// --rt-priority N solves both directions at N) and waits on a condition variable between
// solves: no allocation and no thread creation per solve.
class PredictiveStabilizer::DirectionThread {
 public:
  explicit DirectionThread(PredictiveStabilizer& owner) : owner_(owner), thread_([this] { run(); }) {
    pthread_setname_np(thread_.native_handle(), "mpc_lateral");
  }
  ~DirectionThread() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  DirectionThread(const DirectionThread&) = delete;
  DirectionThread& operator=(const DirectionThread&) = delete;

  void start() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = true;
      done_ = false;
    }
    wake_.notify_all();
  }
  /// Until the lateral solve has finished, dropping what it threw (the caller's error wins).
  void finish() {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [this] { return done_; });
    error_ = nullptr;
  }
  /// Until the lateral solve has finished; rethrows what it threw.
  void wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [this] { return done_; });
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }

 private:
  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return pending_ || stop_; });
      if (stop_) return;
      pending_ = false;
      lock.unlock();
      std::exception_ptr error;
      try {
        owner_.solve_direction(Direction::kLateral);
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      error_ = error;
      done_ = true;
      wake_.notify_all();
    }
  }

  PredictiveStabilizer& owner_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool pending_ = false, done_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts after the members it uses exist
};

const char* mode_name(StabilizerMode m) {
  switch (m) {
    case StabilizerMode::kOff: return "off";
    case StabilizerMode::kHeuristic: return "heuristic";
    case StabilizerMode::kMpc: return "mpc";
  }
  return "?";
}

bool parse_mode(const std::string& text, StabilizerMode& out) {
  if (text == "off") out = StabilizerMode::kOff;
  else if (text == "heuristic") out = StabilizerMode::kHeuristic;
  else if (text == "mpc") out = StabilizerMode::kMpc;
  else return false;
  return true;
}

PredictiveStabilizer::PredictiveStabilizer(const PredictiveStabilizerConfig& config,
                                           const MassSplit& masses)
    : config_(with_masses(config, masses)),
      masses_(masses),
      mode_(StabilizerMode::kOff),
      steps_(horizon_steps(config)),
      solvers_{{MpcSolver(config_.sagittal, config_.weights, config_.solver, steps_),
                MpcSolver(config_.lateral, config_.weights, config_.solver, steps_)}},
      nominal_{{NominalGait(config.nominal_gait), NominalGait(config.nominal_gait)}} {
  if (!(masses.foot >= 0.0 && masses.body() > 0.0))
    throw std::invalid_argument("mpc_stabilizer: mass split M = " + std::to_string(masses.total) +
                                " kg, m_f = " + std::to_string(masses.foot) + " kg leaves no body mass");
  if (!parse_mode(config.mode, mode_))
    throw std::invalid_argument("mpc_stabilizer: unknown mode '" + config.mode + "'");
  if (!(config.u_gate.lean_full_rad > config.u_gate.lean_begin_rad))
    throw std::invalid_argument("mpc_stabilizer: u_gate.lean_full_rad (" + std::to_string(config.u_gate.lean_full_rad) +
                                ") must be above u_gate.lean_begin_rad (" + std::to_string(config.u_gate.lean_begin_rad) + ")");
  if (config.u_gate.mode == "never") u_gate_mode_ = UGateMode::kNever;
  else if (config.u_gate.mode == "walking") u_gate_mode_ = UGateMode::kWalking;
  else if (config.u_gate.mode == "always") u_gate_mode_ = UGateMode::kAlways;
  else throw std::invalid_argument("mpc_stabilizer: unknown u_gate.mode '" + config.u_gate.mode + "' (never | walking | always)");
  if (config.engage.mode == "on_lean")
    engage_on_lean_ = true;
  else if (config.engage.mode != "always")
    throw std::invalid_argument("mpc_stabilizer: unknown engage.mode '" + config.engage.mode +
                                "' (always | on_lean)");
  const std::string& eq = config.equilibrium_torque;
  equilibrium_ = {eq == "both" || eq == "sagittal", eq == "both" || eq == "lateral"};
  const std::string& ng = config.nominal_gait.directions;
  nominal_on_ = {ng == "both" || ng == "sagittal", ng == "both" || ng == "lateral"};
  for (auto& z : zero_u_)
    z.assign(static_cast<std::size_t>(steps_), 0.0);
  for (auto& m : nominal_motion_)
    m.resize(static_cast<std::size_t>(steps_) + 1);
  for (Horizon& h : horizons_) {
    h.reserve(steps_);
    h.set_steps(steps_);
    h.step_s = config.euler_step_s;
  }
  for (StabilizerResult* r : {&result_, &previous_}) {
    r->u_step_s = config.euler_step_s;
    for (auto& u : r->u) u.assign(static_cast<std::size_t>(steps_), 0.0);
  }
  if (config_.parallel_directions) worker_ = std::make_unique<DirectionThread>(*this);
}

PredictiveStabilizer::~PredictiveStabilizer() = default;

void PredictiveStabilizer::reset() {
  previous_.valid = false;
  engaged_ = {false, false};
  late_step_ = {0, 0};
}

void PredictiveStabilizer::update_engagement(const StabilizerInput& in, const TFrame& frame) {
  SolveContext& c = context_;
  c.just_engaged = {false, false};
  if (!engage_on_lean_ || predict_only_) {  // predict() leaves the latch alone
    c.engaged = {true, true};
    return;
  }
  const EngageConfig& g = config_.engage;
  std::array<bool, 2> above{false, false};
  for (Direction d : kDirections) {
    const auto du = static_cast<std::size_t>(direction_index(d));
    const double lean = direction_inclination(in.inclination, frame, d) +
                        g.rate_time_s * direction_inclination(in.inclination_rate, frame, d);
    const bool sagittal = d == Direction::kSagittal;
    const double walking_bound =
        sagittal ? g.walking_sagittal_lean_rad : g.walking_lateral_lean_rad;
    const double bound = c.walking && walking_bound >= 0.0
                             ? walking_bound
                             : (sagittal ? g.sagittal_lean_rad : g.lateral_lean_rad);
    above[du] = std::abs(lean) > bound;
  }
  if (g.together) above[0] = above[1] = above[0] || above[1];
  for (std::size_t du = 0; du < 2; ++du) {
    if (above[du]) {
      lean_tick_[du] = in.tick;
      c.just_engaged[du] = !engaged_[du];
      engaged_[du] = true;
    } else if (engaged_[du] && static_cast<double>(in.tick - std::min(in.tick, lean_tick_[du])) *
                                       pattern::kTickPeriodS >
                                   g.hold_s) {
      engaged_[du] = false;
    }
  }
  c.engaged = engaged_;
}

void PredictiveStabilizer::set_nominal_reference(Direction d, int k1, Eigen::Vector2d& com_error) {
  const SolveContext& c = context_;
  const std::size_t du = static_cast<std::size_t>(direction_index(d));
  Horizon& H = horizons_[du];
  H.use_reference = false;
  com_error.setZero();
  if (!nominal_on_[du] || !c.step || predict_only_) return;
  const int side = pattern::foot_index(c.step->side);
  const double to_touchdown = c.step->t_touchdown_s - c.t_apply;
  NominalGait& table = nominal_[du];
  NominalGait::Vector4d nominal;
  const bool known = table.lookup(side, to_touchdown, nominal);
  const State x = H.initial;
  table.learn(side, to_touchdown, x.head<4>());
  if (!known) return;
  // The undisturbed gait's prediction: from the nominal state on the plan's motion without the
  // executed offsets (swapped in, no copy), no CoM modification, no u, no step moved.
  MpcSolver& solver = solvers_[du];
  const double offset_start = H.offset_start;
  H.motion.swap(nominal_motion_[du]);
  H.offset_start = 0.0;
  H.initial.head<4>() = nominal;
  H.initial.tail<2>().setZero();
  solver.cost(H, zero_u_[du].data(), 0.0);
  const std::vector<State>& xn = solver.trajectory();
  std::copy(xn.begin(), xn.begin() + H.steps + 1, H.reference.begin());
  com_error = solver.model().com_error(xn[static_cast<std::size_t>(k1)].head<4>(),
                                       solver.applied_inputs(H, k1, 0.0, 0.0));
  H.motion.swap(nominal_motion_[du]);
  H.offset_start = offset_start;
  H.initial = x;
  H.use_reference = true;
}

double PredictiveStabilizer::u_at(int d, uint64_t tick) const {
  if (!previous_.valid || previous_.mode != StabilizerMode::kMpc || tick < previous_.apply_tick) return 0.0;
  const double t = static_cast<double>(tick - previous_.apply_tick) * pattern::kTickPeriodS;
  const auto k = static_cast<std::size_t>(std::floor(t / previous_.u_step_s + 1e-9));
  const std::vector<double>& u = previous_.u[static_cast<std::size_t>(d)];
  return k < u.size() ? u[k] : 0.0;
}

const StabilizerResult& PredictiveStabilizer::solve(const StabilizerInput& in,
                                                    const pattern::WalkingPattern& plan) {
  StabilizerResult& r = result_;
  const double h = config_.euler_step_s;
  const double tick_s = pattern::kTickPeriodS;
  r.valid = true;
  r.mode = mode_;
  r.tick = in.tick;
  r.apply_tick = in.tick + static_cast<uint64_t>(config_.apply_delay_ticks);
  r.plan_revision = plan.revision;
  r.u_step_s = h;
  const double t_apply = plan.time_of(r.apply_tick);
  plan.evaluate(t_apply, sample_);

  // T frame and the step to modify.
  TFrame frame;
  frame.origin = sample_.com_position.head<2>();
  const pattern::Footstep* step = nullptr;
  if (sample_.footstep >= 0 && sample_.footstep < static_cast<int>(plan.footsteps.size()))
    step = &plan.footsteps[static_cast<std::size_t>(sample_.footstep)];
  if (step && step->t_touchdown_s <= t_apply) step = nullptr;
  if (step) {
    frame.yaw = sample_.feet[static_cast<std::size_t>(pattern::foot_index(pattern::other_foot(step->side)))].yaw;
  } else {
    frame.yaw = 0.5 * (sample_.feet[0].yaw + sample_.feet[1].yaw);
  }
  r.frame_yaw = frame.yaw;
  // The other foot's step after the modified one (re-anchored at the moved foot).
  const pattern::Footstep* following = nullptr;
  if (step) {
    const auto next = static_cast<std::size_t>(step - plan.footsteps.data()) + 1;
    if (next < plan.footsteps.size() && plan.footsteps[next].side != step->side &&
        plan.footsteps[next].t_liftoff_s >= step->t_touchdown_s)
      following = &plan.footsteps[next];
  }
  const int feet_on_ground = sample_.support == pattern::Support::kDouble ? 2 : 1;
  r.has_step = step != nullptr;
  r.step_index = step ? step->index : 0;
  const bool same_step = step && previous_.valid && previous_.has_step && previous_.step_index == step->index;
  r.step_offset.setZero();
  r.foot_rotation.setZero();
  r.foot_height = 0.0;
  for (auto& u : r.u) std::fill(u.begin(), u.end(), 0.0);
  r.stats = {};
  if (mode_ == StabilizerMode::kOff && !predict_only_) {
    previous_ = r;
    return r;
  }

  // The horizons' motion: one plan evaluation per grid point for both directions (with the
  // direction thread, each direction evaluates the plan itself, in parallel).
  if (!worker_) {
    for (int k = 0; k <= steps_; ++k) {
      plan.evaluate(t_apply + k * h, sample_);
      for (Direction d : kDirections) set_motion(d, k, sample_, frame, in);
    }
  }
  SolveContext& c = context_;
  c.input = &in;
  c.plan = &plan;
  c.frame = frame;
  c.step = step;
  c.following = following;
  c.same_step = same_step;
  c.feet_on_ground = feet_on_ground;
  c.t_apply = t_apply;
  c.walking = plan_walks(plan, step, config_.u_gate.walking_stride_m);
  c.ratio = masses_.body() / masses_.total;  // Delta x_com = ratio * Delta x_b
  c.time_constant = std::sqrt(std::max(plan.com_height_m, 0.1) / 9.81);
  update_engagement(in, frame);
  c.elapsed = previous_.valid ? static_cast<double>(r.apply_tick - std::min(r.apply_tick, previous_.apply_tick)) * tick_s : 0.0;
  if (worker_) {  // the lateral direction on the worker thread, the sagittal one here
    worker_->start();
    try {
      solve_direction(Direction::kSagittal);
    } catch (...) {
      worker_->finish();  // it must not still write while the error is handled, or run into the next solve
      throw;
    }
    worker_->wait();
  } else {
    for (Direction d : kDirections) solve_direction(d);
  }
  const double foot_height = foot_height_[0] + foot_height_[1];
  r.foot_rotation = r.foot_rotation.cwiseMax(-config_.max_foot_rotation).cwiseMin(config_.max_foot_rotation);
  r.foot_height = std::clamp(foot_height, -config_.max_foot_height, config_.max_foot_height);
  if (!predict_only_) previous_ = r;
  return r;
}

void PredictiveStabilizer::set_motion(Direction d, int k, const pattern::PatternSample& sample,
                                      const TFrame& frame, const StabilizerInput& in) {
  const auto di = static_cast<std::size_t>(direction_index(d));
  ModelInputs& mi = horizons_[di].motion[static_cast<std::size_t>(k)];
  mi = model_inputs(sample, frame, d, masses_, in.foot_offsets);
  mi.external_torque =
      config_.predict_disturbance ? direction_inclination(in.disturbance, frame, d) : 0.0;
  if (nominal_on_[di]) {  // the undisturbed gait: the plan's feet without executed offsets
    static const std::array<Eigen::Vector3d, 2> kNoOffsets{Eigen::Vector3d::Zero(),
                                                           Eigen::Vector3d::Zero()};
    ModelInputs& nm = nominal_motion_[di][static_cast<std::size_t>(k)];
    nm = model_inputs(sample, frame, d, masses_, kNoOffsets);
    nm.external_torque = 0.0;
  }
}

bool PredictiveStabilizer::plan_walks(const pattern::WalkingPattern& plan, const pattern::Footstep* step,
                                      double stride_m) {
  if (!step) return false;
  // From the modified step to its foot's next one: the stride the gait plans (0 stepping in
  // place, also in the plans re-anchored after a push; 2 x 0.24 m at 0.3 m/s).
  for (const pattern::Footstep& s : plan.footsteps)
    if (s.side == step->side && s.t_touchdown_s > step->t_touchdown_s)
      return (s.position.head<2>() - step->position.head<2>()).norm() > stride_m;
  return false;
}

double PredictiveStabilizer::u_max_of(Direction d) const {
  return d == Direction::kLateral && config_.lateral_u_max >= 0.0
             ? std::min(config_.lateral_u_max, config_.solver.u_max)
             : config_.solver.u_max;
}

double PredictiveStabilizer::u_gate(Direction d, double phi, double phid) const {
  const UGateConfig& g = config_.u_gate;
  const double bound = u_max_of(d);
  const bool gated = u_gate_mode_ == UGateMode::kAlways || (u_gate_mode_ == UGateMode::kWalking && context_.walking);
  if (!gated) return bound;
  const double lean = std::abs(phi + g.rate_time_s * phid);
  const double x = std::clamp((lean - g.lean_begin_rad) / (g.lean_full_rad - g.lean_begin_rad), 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x) * bound;
}

void PredictiveStabilizer::solve_direction(Direction d) {
  const SolveContext& c = context_;
  const StabilizerInput& in = *c.input;
  const pattern::WalkingPattern& plan = *c.plan;
  const TFrame& frame = c.frame;
  const pattern::Footstep* step = c.step;
  const pattern::Footstep* following = c.following;
  const bool same_step = c.same_step;
  const int feet_on_ground = c.feet_on_ground;
  const double t_apply = c.t_apply, ratio = c.ratio, time_constant = c.time_constant, elapsed = c.elapsed;
  const double h = config_.euler_step_s;
  const double tick_s = pattern::kTickPeriodS;
  const int n = steps_;
  StabilizerResult& r = result_;
  const int di = direction_index(d);
  const std::size_t du = static_cast<std::size_t>(di);
  foot_height_[du] = 0.0;
  Horizon& H = horizons_[du];
  MpcSolver& solver = solvers_[du];
  const PredictionModel& model = solver.model();
  const Eigen::Vector2d axis = frame.axis(d);

  if (worker_) {
    for (int k = 0; k <= n; ++k) {
      plan.evaluate(t_apply + k * h, direction_samples_[du]);
      set_motion(d, k, direction_samples_[du], frame, in);
    }
  }

  // Initial state at `tick`, propagated to apply_tick with the executed modification.
  State x;
  const double phi = direction_inclination(in.inclination, frame, d);
  const double phid = direction_inclination(in.inclination_rate, frame, d);
  double z = in.z[du];
  if (!std::isfinite(z)) {
    z = model.parameters().contact_rest_length -
        model.total_mass() * model.parameters().gravity / (feet_on_ground * model.parameters().contact_stiffness);
  }
  x << z, phi, std::isfinite(in.zd[du]) ? in.zd[du] : 0.0, phid, axis.dot(in.com_offset) / ratio,
      axis.dot(in.com_velocity_offset) / ratio;
  for (uint64_t tk = in.tick; tk < r.apply_tick; ++tk) {
    pattern::PatternSample& sample = direction_samples_[du];
    plan.evaluate(plan.time_of(tk), sample);
    ModelInputs mi = model_inputs(sample, frame, d, masses_, in.foot_offsets);
    const double u = u_at(di, tk);
    mi.body.x += x[4];
    mi.body.xd += x[5];
    mi.body.xdd += u;
    const Eigen::Vector2d qdd = model.acceleration(x.head<4>(), mi);
    x.head<2>() += tick_s * x.segment<2>(2);
    x.segment<2>(2) += tick_s * qdd;
    x[4] += tick_s * x[5];
    x[5] += tick_s * u;
  }
  H.initial = x;
  if (equilibrium_[du]) add_equilibrium_torque(model, H);

  // The modified step: the foot's offset blends from where it is to p at the touchdown.
  double p = 0.0;
  H.clear_blends();
  int k1 = n;
  if (step) {
    const int side = pattern::foot_index(step->side);
    H.modified_foot = side;
    H.offset_start = axis.dot(in.foot_offsets[static_cast<std::size_t>(side)].head<2>());
    const double t_begin = std::max(t_apply, step->t_liftoff_s);
    for (int k = 0; k <= n; ++k)
      quintic_blend(t_apply + k * h, t_begin, step->t_touchdown_s, H.blend[static_cast<std::size_t>(k)],
                    H.blend_rate[static_cast<std::size_t>(k)], H.blend_acceleration[static_cast<std::size_t>(k)]);
    if (config_.follow_step && following && following->t_liftoff_s < t_apply + n * h) {
      for (int k = 0; k <= n; ++k)
        quintic_blend(t_apply + k * h, following->t_liftoff_s, following->t_touchdown_s,
                      H.follow_blend[static_cast<std::size_t>(k)], H.follow_blend_rate[static_cast<std::size_t>(k)],
                      H.follow_blend_acceleration[static_cast<std::size_t>(k)]);
    }
    const int td = static_cast<int>(std::lround((step->t_touchdown_s - t_apply) / h));
    H.touchdown_step = td <= n ? td : -1;
    k1 = std::min(td, n);
    if (d == Direction::kSagittal) {
      const double bound =
          config_.max_step_sagittal >= 0.0 ? config_.max_step_sagittal : config_.max_step_offset;
      H.parameter_min = -bound;
      H.parameter_max = bound;
    } else if (step->side == pattern::Foot::kLeft) {  // lateral axis points left: outward +
      H.parameter_min = -config_.max_step_inward;
      H.parameter_max = config_.max_step_offset;
    } else {
      H.parameter_min = -config_.max_step_offset;
      H.parameter_max = config_.max_step_inward;
    }
    const double to_touchdown = step->t_touchdown_s - t_apply;
    if (c.just_engaged[du] && to_touchdown < config_.engage.late_step_s)
      late_step_[du] = step->index + 1ULL;
    if (to_touchdown < config_.freeze_before_touchdown_s || late_step_[du] == step->index + 1ULL) {
      const double frozen = same_step ? previous_.step_offset[di] : H.offset_start;
      H.parameter_min = H.parameter_max = frozen;
    }
    p = same_step ? previous_.step_offset[di] : H.offset_start;
  } else {
    H.modified_foot = -1;
    H.touchdown_step = -1;
    H.offset_start = 0.0;
    H.parameter_min = H.parameter_max = 0.0;
  }

  Eigen::Vector2d nominal_com_error;
  set_nominal_reference(d, k1, nominal_com_error);

  std::vector<double>& u = r.u[du];
  const bool enabled = config_.directions == "both" ||
                       (config_.directions == "sagittal") == (d == Direction::kSagittal);
  if (predict_only_ || !enabled) {  // predict(): u = 0, the foot lands where it is going now
    solver.cost(H, u.data(), H.offset_start);
    r.step_offset[di] = step && !predict_only_ ? H.offset_start : 0.0;
    return;
  }
  // Not engaged (engage.mode on_lean, no push yet, or hold_s after the last one): nothing is
  // optimized and a moved foot lands where it is going. The CoM modification an engagement
  // left (H.initial's dx_b, dxdot_b: what the local stabilizer executes) returns to the plan.
  const bool just_engaged = c.just_engaged[du];
  if (mode_ == StabilizerMode::kMpc && !c.engaged[du]) {
    const double w = config_.engage.return_omega;
    H.u_max = u_max_of(d);
    const double bound = solver.u_bound(H);
    double offset = H.initial[4], rate = H.initial[5];
    for (int k = 0; k < n; ++k) {
      const double uk = w > 0.0 ? std::clamp(-w * w * offset - 2.0 * w * rate, -bound, bound) : 0.0;
      u[static_cast<std::size_t>(k)] = uk;
      offset += h * rate;
      rate += h * uk;
    }
    r.stats[du] = SolveStats{};
    r.stats[du].initial_cost = r.stats[du].final_cost = solver.cost(H, u.data(), H.offset_start);
    r.step_offset[di] = step ? H.offset_start : 0.0;
    return;
  }
  // This solve's bound of u (the gate), then the warm start (20) within it: the previous u
  // shifted by the elapsed time, the tail 0.
  H.u_max = mode_ == StabilizerMode::kMpc ? u_gate(d, phi, phid) : -1.0;
  if (mode_ == StabilizerMode::kMpc && previous_.valid && previous_.mode == StabilizerMode::kMpc) {
    const std::vector<double>& up = previous_.u[du];
    const double bound = solver.u_bound(H);
    for (int k = 0; k < n; ++k) {
      const auto j = static_cast<std::size_t>(std::floor((k * h + elapsed) / previous_.u_step_s + 1e-9));
      u[static_cast<std::size_t>(k)] = j < up.size() ? std::clamp(up[j], -bound, bound) : 0.0;
    }
  }

  // Delta L^0 from the heuristic (21) on the prediction with the warm start.
  const bool frozen = H.parameter_min == H.parameter_max;
  if (step && !frozen && (mode_ == StabilizerMode::kHeuristic || !same_step || just_engaged)) {
    solver.cost(H, u.data(), H.offset_start);
    const State& xt = solver.trajectory()[static_cast<std::size_t>(k1)];
    // With a nominal gait, the deviation of the CoM error from the undisturbed gait's.
    const Eigen::Vector2d e =
        model.com_error(xt.head<4>(), solver.applied_inputs(H, k1, 0.0, H.offset_start)) -
        nominal_com_error;
    const double dx = e[0] + ratio * xt[4], dv = e[1] + ratio * xt[5];
    // The baseline's k_1 is tuned by its own envelope; the mpc's start is a separate figure,
    // so tuning the baseline does not change the mpc.
    const double k1_gain =
        mode_ == StabilizerMode::kHeuristic ? config_.heuristic_gain : config_.initial_step_gain;
    p = k1_gain * (dx + time_constant * dv);
  }
  p = std::clamp(p, H.parameter_min, H.parameter_max);

  if (mode_ == StabilizerMode::kMpc) {
    r.stats[du] = solver.solve(H, u.data(), p);
  } else {
    r.stats[du].initial_cost = r.stats[du].final_cost = solver.cost(H, u.data(), p);
  }
  r.step_offset[di] = step ? p : 0.0;

  // Gamma's foot rotation and height from the predicted state at the touchdown (mpc only: the
  // heuristic baseline is (21)'s Delta L alone).
  if (step && mode_ == StabilizerMode::kMpc) {
    const State& xt = solver.trajectory()[static_cast<std::size_t>(k1)];
    const double phi_t = xt[1];
    const double foot_x = solver.applied_inputs(H, k1, 0.0, p).feet[static_cast<std::size_t>(H.modified_foot)].x;
    foot_height_[du] = config_.foot_height_gain * foot_x * std::sin(phi_t);
    const double rot = config_.foot_rotation_gain * phi_t;
    // Sagittal lean (about +y_T) is undone about y; a lateral lean towards +y_T is a
    // negative rotation about x_T, undone by a positive one.
    if (d == Direction::kSagittal) r.foot_rotation[1] = -rot;
    else r.foot_rotation[0] = rot;
  }
}

void PredictiveStabilizer::predict(const StabilizerInput& input, const pattern::WalkingPattern& plan) {
  predict_only_ = true;
  try {
    solve(input, plan);
  } catch (...) {
    predict_only_ = false;
    throw;
  }
  predict_only_ = false;
}

}  // namespace lola::mpc_stabilizer

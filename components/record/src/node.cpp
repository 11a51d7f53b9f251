// record: the per-tick log of a simulated run (DESIGN.md sections 2-4: "the recorder is
// RELIABLE: no tick lost").
//
// Ports (QoS: each topic's default reader profile, components/bus/include/lola/bus/topics.hpp):
//   in   rt/lola/sim/truth              GroundTruth           lola.record (RELIABLE, last 10000):
//                                                             the row clock, one row per tick
//   in   rt/lola/sensors                SensorState           lola.stream (RELIABLE)
//   in   rt/lola/plan                   WalkingPlan           lola.latched; PlanFollower
//   in   rt/lola/control/modification   ExecutedModification  lola.latched
//   in   rt/lola/stabilizer             StabilizerOutput      lola.event; may be absent (optional:
//                                                             READY does not wait for it); each
//                                                             message also one line of
//                                                             stabilizer.csv
//   out  rt/lola/health                 Health                rows written, counters
// Threads: the middleware's receive thread runs the callbacks (CallbackReader), which only
// convert each sample and queue it, in arrival order, on one bounded queue (kMaxQueued events,
// about 20 s of truth and sensors; full, it holds the receive thread up); the recording thread
// (run()) works the queue off every 5 ms: RowAssembler (which rows, when), the plan, and
// RecordWriter, whose buffer goes to the file in whole rows every 1000 rows or once its oldest
// row is 1 s old: a SIGKILL loses at most about the last second (README.md, "Flush policy").
// So neither the file nor the row work slows down the reception (measured: the recorder fell
// 7.5 s behind a 60 s realtime run at load 12-18 when the callbacks did everything). READY once
// a truth sample arrived: every truth sample written after READY is recorded.
#include "node.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <variant>

#include "lola/bus/endpoints.hpp"
#include "lola/pattern/plan_follower.hpp"
#include "lola/record/planned_motion.hpp"
#include "lola/record/row_assembler.hpp"
#include "lola/record/stabilizer_writer.hpp"
#include "lola_msgs/msg/ExecutedModificationPubSubTypes.h"
#include "lola_msgs/msg/GroundTruthPubSubTypes.h"
#include "lola_msgs/msg/HealthPubSubTypes.h"
#include "lola_msgs/msg/SensorStatePubSubTypes.h"
#include "lola_msgs/msg/StabilizerOutputPubSubTypes.h"
#include "lola_msgs/msg/WalkingPlanPubSubTypes.h"

namespace lola::record {
namespace {

using namespace std::chrono_literals;

template <std::size_t N>
void copy(std::array<double, N>& to, const std::array<double, N>& from) {
  to = from;
}
template <std::size_t N, std::size_t M>
void copy_slice(std::array<double, N>& to, const std::array<double, M>& from, std::size_t first) {
  for (std::size_t i = 0; i < N; ++i)
    to[i] = from[first + i];
}

void from_message(const lola_msgs::msg::GroundTruth& m, TruthPart& t) {
  t.tick = m.tick();
  t.stamp_ns = m.stamp_ns();
  copy(t.inclination, m.inclination());
  copy(t.inclination_rate, m.inclination_rate());
  copy(t.com_position, m.com_position());
  for (std::size_t f = 0; f < 2; ++f) {
    copy_slice(t.sole_position[f], m.foot_position(), 3 * f);
    copy_slice(t.contact_force[f], m.contact_force(), 3 * f);
  }
  copy(t.push_force, m.push_force());
  t.fallen = m.fallen();
}

void from_message(const lola_msgs::msg::SensorState& m, SensorPart& s) {
  s.tick = static_cast<int64_t>(m.tick());
  copy(s.inclination, m.inclination());
  copy(s.inclination_rate, m.inclination_rate());
  for (std::size_t f = 0; f < 2; ++f) {
    copy(s.force[f], m.foot_wrench()[f].force());
    copy(s.torque[f], m.foot_wrench()[f].torque());
    s.contact[f] = m.foot_contact()[f];
  }
  s.total_normal_force = m.total_normal_force();
}

void from_message(const lola_msgs::msg::ExecutedModification& m, ModificationPart& p) {
  p.tick = static_cast<int64_t>(m.tick());
  copy(p.com_offset, m.com_offset());
  copy(p.com_velocity_offset, m.com_velocity_offset());
  copy(p.swing_foot_offset, m.swing_foot_offset());
  p.touchdown_count = m.touchdown_count();
  copy(p.touchdown_position, m.touchdown_position());
  p.fade = m.fade();
  for (std::size_t f = 0; f < 2; ++f)
    copy_slice(p.foot_offsets[f], m.foot_offsets(), 3 * f);
}

void from_message(const lola_msgs::msg::StabilizerOutput& m, StabilizerPart& p) {
  p.tick = static_cast<int64_t>(m.tick());
  p.apply_tick = static_cast<int64_t>(m.apply_tick());
  p.mode = m.mode();
  copy(p.step_offset, m.step_offset());
  copy(p.foot_rotation, m.foot_rotation());
  p.foot_height = m.foot_height();
}

/// The whole message for stabilizer.csv; `r`'s vectors keep their capacity.
void from_message(const lola_msgs::msg::StabilizerOutput& m, StabilizerRecord& r) {
  r.tick = m.tick();
  r.apply_tick = m.apply_tick();
  r.mode = m.mode();
  r.step_index = m.step_index();
  r.frame_yaw = m.frame_yaw();
  copy(r.step_offset, m.step_offset());
  copy(r.foot_rotation, m.foot_rotation());
  r.foot_height = m.foot_height();
  copy(r.cost, m.cost());
  r.iterations = m.iterations();
  r.solve_time_ms = m.solve_time_ms();
  r.u_step_s = m.u_step_s();
  r.u_x.assign(m.u_x().begin(), m.u_x().end());
  r.u_y.assign(m.u_y().begin(), m.u_y().end());
}

class RecordNode {
 public:
  RecordNode(bus::NodeContext& ctx, const RecordOptions& options, RecordWriter& writer,
             StabilizerWriter& stabilizer_writer)
      : ctx_(ctx),
        writer_(writer),
        stabilizer_writer_(stabilizer_writer),
        drain_max_(options.drain_max_s),
        rows_(options.sensor_wait_ticks),
        rows_written_(ctx.health().counter("rows_written")),
        rows_flushed_(ctx.health().counter("rows_flushed")),
        ticks_missing_(ctx.health().counter("ticks_missing")),
        flush_max_us_(ctx.health().counter("flush_max_us")),
        truth_duplicates_(ctx.health().counter("truth_duplicates")),
        rows_without_own_sensors_(ctx.health().counter("rows_without_own_sensors")),
        plans_refused_(ctx.health().counter("plans_refused")),
        stabilizer_outputs_(ctx.health().counter("stabilizer_outputs")),
        queue_max_(ctx.health().counter("queue_max")),
        queue_full_waits_(ctx.health().counter("queue_full_waits")) {
    using namespace lola_msgs::msg;
    plan_in_ = std::make_unique<bus::CallbackReader<WalkingPlanPubSubType>>(
        ctx.participant(), bus::topics::kPlan, [this](const WalkingPlan& m) { on_plan(m); });
    modification_in_ = std::make_unique<bus::CallbackReader<ExecutedModificationPubSubType>>(
        ctx.participant(), bus::topics::kModification,
        [this](const ExecutedModification& m) { on_modification(m); });
    stabilizer_in_ = std::make_unique<bus::CallbackReader<StabilizerOutputPubSubType>>(
        ctx.participant(), bus::topics::kStabilizer,
        [this](const StabilizerOutput& m) { on_stabilizer(m); });
    sensors_in_ = std::make_unique<bus::CallbackReader<SensorStatePubSubType>>(
        ctx.participant(), bus::topics::kSensors, [this](const SensorState& m) { on_sensors(m); });
    truth_in_ = std::make_unique<bus::CallbackReader<GroundTruthPubSubType>>(
        ctx.participant(), bus::topics::kTruth, [this](const GroundTruth& m) { on_truth(m); });
    health_in_ = std::make_unique<bus::CallbackReader<HealthPubSubType>>(
        ctx.participant(), bus::topics::kHealth, [this](const Health& m) { on_health(m); });
    ctx.health().watch("truth", truth_in_->counters());
    ctx.health().watch("sensors", sensors_in_->counters());
    ctx.health().watch("plan", plan_in_->counters());
    ctx.health().watch("modification", modification_in_->counters());
    ctx.health().watch("stabilizer", stabilizer_in_->counters());
  }

  int run() {
    // READY once a truth sample arrived, not only once the reader matched: matching is seen
    // from each side at its own time, and a sample the simulator sends before its writer
    // matched this reader is lost (a paused simulator republishes its tick, so this comes).
    ctx_.health().set_state(bus::HealthState::kStarting, "waiting for rt/lola/sim/truth");
    while (!truth_seen_.load()) {
      if (ctx_.shutdown().wait_for(5ms)) break;
    }
    if (!ctx_.shutdown().requested()) ctx_.announce_ready();
    auto next_health = std::chrono::steady_clock::now();
    int health_loops = 0;
    while (!ctx_.shutdown().wait_for(kPoll)) {
      process_queue();
      const auto now = std::chrono::steady_clock::now();
      writer_.flush_if_due(now);
      if (now >= next_health) {
        next_health = now + 100ms;
        if (++health_loops % 10 == 0) stabilizer_writer_.flush();  // ~1 s (not whole-row)
        update_health();
      }
    }
    drain();
    // Samples the middleware knows it lost (the simulator's writer dropped them from its
    // history before this reader had them: a recorder more than 10000 ticks behind).
    const uint64_t truth_lost = truth_in_->counters().samples_lost.load();
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      accepting_ = false;  // a callback waiting for room must not hold up the readers' deletion
    }
    not_full_.notify_all();
    // No callback after this; then what they queued, then the rows waiting for their sensors.
    truth_in_.reset();
    health_in_.reset();
    sensors_in_.reset();
    stabilizer_in_.reset();
    modification_in_.reset();
    plan_in_.reset();
    process_queue();
    rows_.finish();
    write_ready_rows();
    writer_.flush();
    stabilizer_writer_.flush();
    update_counters();
    // The summary: a gap in the rows is a tick the recorder never got (or dropped).
    log::info(
        "record summary: rows ", writer_.rows_written(), ", ticks ", writer_.first_tick(), "..",
        writer_.last_tick(), ", ticks_missing ", writer_.ticks_missing(), ", tick_restarts ",
        writer_.tick_restarts(), ", truth_samples_lost (DDS) ", truth_lost, ", truth_duplicates ",
        rows_.truth_duplicates(), ", flushes ", writer_.flushes(), ", flush_max_us ",
        std::chrono::duration_cast<std::chrono::microseconds>(writer_.max_flush_time()).count(),
        ", queue_max ", queue_max_.load(), ", queue_full_waits ", queue_full_waits_.load());
    if (!writer_.ok() || !stabilizer_writer_.ok()) {
      log::error("writing the record failed");
      return 1;
    }
    return 0;
  }

 private:
  struct StabilizerEvent {
    StabilizerPart part;
    StabilizerRecord record;
  };
  /// One received sample, queued in arrival order for the recording thread.
  using Event = std::variant<TruthPart, SensorPart, ModificationPart, StabilizerEvent,
                             std::unique_ptr<lola_msgs::msg::WalkingPlan>>;
  /// Queued events at most (about 20 s of truth and sensors, ~11 MB); a full queue holds up the
  /// receive thread (the middleware's history then buffers, as without the queue).
  static constexpr std::size_t kMaxQueued = 40000;
  static constexpr auto kPoll = 5ms;  // the recording thread's period

  // The callbacks (the middleware's receive thread): convert and queue, nothing more.
  void on_truth(const lola_msgs::msg::GroundTruth& m) {
    truth_seen_.store(true);
    TruthPart t;
    from_message(m, t);
    truth_samples_.fetch_add(1);
    if (m.tick() > truth_tick_max_.load()) truth_tick_max_.store(m.tick());
    push(Event(std::in_place_type<TruthPart>, t));
  }

  /// The newest device tick any component reports (the simulator's, in practice): how far
  /// the truth stream has got, for drain().
  void on_health(const lola_msgs::msg::Health& m) {
    if (m.tick() > device_tick_.load()) device_tick_.store(m.tick());
    health_reports_.fetch_add(1);
  }

  void on_sensors(const lola_msgs::msg::SensorState& m) {
    SensorPart s;
    from_message(m, s);
    push(Event(std::in_place_type<SensorPart>, s));
  }

  void on_modification(const lola_msgs::msg::ExecutedModification& m) {
    ModificationPart p;
    from_message(m, p);
    push(Event(std::in_place_type<ModificationPart>, p));
  }

  void on_stabilizer(const lola_msgs::msg::StabilizerOutput& m) {
    StabilizerEvent e;
    from_message(m, e.part);
    from_message(m, e.record);
    push(Event(std::in_place_type<StabilizerEvent>, std::move(e)));
  }

  void on_plan(const lola_msgs::msg::WalkingPlan& m) {
    push(Event(std::make_unique<lola_msgs::msg::WalkingPlan>(m)));
  }

  void push(Event&& event) {
    std::unique_lock<std::mutex> lock(queue_mutex_);
    if (accepting_ && queue_.size() >= kMaxQueued) {
      queue_full_waits_.fetch_add(1);
      not_full_.wait(lock, [&] { return queue_.size() < kMaxQueued || !accepting_; });
    }
    queue_.push_back(std::move(event));
    if (static_cast<int64_t>(queue_.size()) > queue_max_.load())
      queue_max_.store(static_cast<int64_t>(queue_.size()));
  }

  // The recording thread (run()): everything below queue_ is its own.
  void process_queue() {
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      batch_.swap(queue_);
    }
    not_full_.notify_all();
    for (Event& event : batch_)
      std::visit([this](auto& e) { handle(e); }, event);
    batch_.clear();
  }

  void handle(const TruthPart& t) {
    rows_.offer_truth(t);
    write_ready_rows();
  }
  void handle(const SensorPart& s) {
    rows_.offer_sensors(s);
    write_ready_rows();
  }
  void handle(const ModificationPart& m) { rows_.offer_modification(m); }
  void handle(const StabilizerEvent& e) {
    rows_.offer_stabilizer(e.part);
    stabilizer_writer_.write(e.record);
  }
  void handle(const std::unique_ptr<lola_msgs::msg::WalkingPlan>& plan) {
    const auto offer = plans_.offer(*plan);
    if (offer == pattern::PlanFollower::Offer::kRefused ||
        offer == pattern::PlanFollower::Offer::kOverflow) {
      ++plans_refused_;
      log::warn(plans_.problem());
    }
  }

  /// After SIGINT/SIGTERM, before the readers go: a recorder that lags behind the truth stream
  /// (a loaded machine; compose stops it while the simulator still runs) works off what is
  /// still coming, so that the ticks published before the stop are in the file. It goes on
  /// while truth samples arrive faster than the real-time pace (more than kCaughtUpSamples per
  /// kDrainWindow: a backlog), at most drain_max_ (--drain-max-s, below the time compose gives
  /// it between SIGINT and SIGTERM, the graph's stop_timeout_s). A caught-up recorder stops
  /// after one window; with the simulator stopped, after two empty ones once it has the
  /// device's tick, after ten (1 s) short of it. What was received is recorded in any case
  /// (the queue is worked off after the readers are gone).
  ///
  /// A pace is no proof of being caught up: a recorder starved on a loaded machine takes fewer
  /// than that while it is behind (it stopped 584 ticks short of a lockstep run's end). So
  /// first it takes the newest device tick the components report after the stop (their next
  /// ~10 Hz health, waited for up to kReportWait), and the pace counts only once the truth
  /// stream has reached that tick.
  void drain() {
    constexpr auto kDrainWindow = 100ms;
    constexpr int64_t kCaughtUpSamples = 150;  // 1.5x the 100 samples of 1 kHz in 100 ms
    constexpr auto kReportWait = 250ms;
    constexpr int kEmptyWindowsCaughtUp = 2;  // the simulator stopped after the device's tick
    constexpr int kEmptyWindowsShort = 10;    // 1 s without a sample short of it: it is gone
    const auto start = std::chrono::steady_clock::now();
    const int64_t reports = health_reports_.load();
    while (health_reports_.load() == reports &&
           std::chrono::steady_clock::now() - start < kReportWait) {
      std::this_thread::sleep_for(kPoll);
      process_queue();
    }
    const uint64_t target = device_tick_.load();
    const int64_t first = truth_samples_.load();
    int64_t last = first;
    int empty_windows = 0;
    for (;;) {
      const auto window_end = std::chrono::steady_clock::now() + kDrainWindow;
      while (std::chrono::steady_clock::now() < window_end) {
        std::this_thread::sleep_for(kPoll);
        process_queue();
        writer_.flush_if_due(RecordWriter::Clock::now());
      }
      const int64_t in_window = truth_samples_.load() - last;
      last += in_window;
      const auto spent = std::chrono::steady_clock::now() - start;
      empty_windows = in_window == 0 ? empty_windows + 1 : 0;
      const bool reached = truth_tick_max_.load() >= target;
      // Silence short of the device's tick is a receive thread held up on a loaded machine
      // (a 97 s wall lockstep run stopped 156 ticks short after two empty windows): the
      // samples are still in the writer's history, so wait for them, up to drain_max_.
      const int empty_limit = reached ? kEmptyWindowsCaughtUp : kEmptyWindowsShort;
      if ((reached && in_window > 0 && in_window <= kCaughtUpSamples) ||
          empty_windows >= empty_limit)
        break;
      if (spent >= drain_max_) {
        log::warn("shutdown: still ", in_window, " truth samples per 100 ms after ",
                  std::chrono::duration_cast<std::chrono::milliseconds>(spent).count(),
                  " ms of draining; stopping (the rest is not recorded)");
        break;
      }
    }
    log::info("shutdown: ", last - first, " truth samples more in ",
              std::chrono::duration_cast<std::chrono::milliseconds>(
                  std::chrono::steady_clock::now() - start)
                  .count(),
              " ms of draining, up to tick ", truth_tick_max_.load(), " (the device reported ",
              target, " after the stop)");
  }

  void write_ready_rows() {
    while (rows_.next_row(row_)) {
      planned_at(plans_, row_.truth.tick, plan_sample_, row_.plan);
      writer_.write(row_);
      last_tick_ = row_.truth.tick;
    }
  }

  void update_counters() {
    rows_written_.store(static_cast<int64_t>(writer_.rows_written()));
    rows_flushed_.store(static_cast<int64_t>(writer_.rows_flushed()));
    ticks_missing_.store(writer_.ticks_missing());
    flush_max_us_.store(
        std::chrono::duration_cast<std::chrono::microseconds>(writer_.max_flush_time()).count());
    truth_duplicates_.store(rows_.truth_duplicates());
    rows_without_own_sensors_.store(rows_.rows_without_own_sensors());
    stabilizer_outputs_.store(static_cast<int64_t>(stabilizer_writer_.rows_written()));
    ctx_.health().set_tick(last_tick_);
  }

  void update_health() {
    update_counters();
    if (!writer_.ok() || !stabilizer_writer_.ok()) {
      ctx_.health().set_state(bus::HealthState::kFault, "writing the record failed");
    } else if (writer_.rows_written() == 0) {
      ctx_.health().set_state(bus::HealthState::kOk, "waiting for the first truth tick");
    } else {
      ctx_.health().set_state(bus::HealthState::kOk);
    }
  }

  bus::NodeContext& ctx_;
  RecordWriter& writer_;
  StabilizerWriter& stabilizer_writer_;
  std::chrono::duration<double> drain_max_;  // --drain-max-s
  std::mutex queue_mutex_;  // guards queue_ and accepting_ (receive thread and recording thread)
  std::condition_variable not_full_;
  std::deque<Event> queue_;
  bool accepting_ = true;
  std::deque<Event> batch_;  // the recording thread's: the events it works off
  RowAssembler rows_;
  pattern::PlanFollower plans_;
  pattern::PatternSample plan_sample_;
  RecordRow row_;
  uint64_t last_tick_ = 0;
  std::atomic<int64_t> truth_samples_{0};    // truth samples received (drain())
  std::atomic<uint64_t> truth_tick_max_{0};  // the newest truth tick received (drain())
  std::atomic<uint64_t> device_tick_{0};     // the newest tick on any health report (drain())
  std::atomic<int64_t> health_reports_{0};
  std::atomic<int64_t>& rows_written_;
  std::atomic<int64_t>& rows_flushed_;
  std::atomic<int64_t>& ticks_missing_;
  std::atomic<int64_t>& flush_max_us_;
  std::atomic<int64_t>& truth_duplicates_;
  std::atomic<int64_t>& rows_without_own_sensors_;
  std::atomic<int64_t>& plans_refused_;
  std::atomic<int64_t>& stabilizer_outputs_;
  std::atomic<int64_t>& queue_max_;  // deepest queue seen [events]
  std::atomic<int64_t>& queue_full_waits_;
  // Declared last: destroyed first, so no callback runs on a half-destroyed node.
  std::atomic<bool> truth_seen_{false};  // a truth sample arrived (READY)
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::WalkingPlanPubSubType>> plan_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::ExecutedModificationPubSubType>>
      modification_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::StabilizerOutputPubSubType>> stabilizer_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::SensorStatePubSubType>> sensors_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::GroundTruthPubSubType>> truth_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::HealthPubSubType>> health_in_;
};

}  // namespace

int run_record_node(bus::NodeContext& ctx, const RecordOptions& options, RecordWriter& writer,
                    StabilizerWriter& stabilizer_writer) {
  RecordNode node(ctx, options, writer, stabilizer_writer);
  return node.run();
}

}  // namespace lola::record

// record: the per-tick log of a simulated run (DESIGN.md sections 2-4: "the recorder is
// RELIABLE: no tick lost").
//
// Ports (QoS: each topic's default reader profile, components/bus/include/lola/bus/topics.hpp):
//   in   rt/lola/sim/truth              GroundTruth           lola.record (RELIABLE, last 2000):
//                                                             the row clock, one row per tick
//   in   rt/lola/sensors                SensorState           lola.stream (RELIABLE)
//   in   rt/lola/plan                   WalkingPlan           lola.latched; PlanFollower
//   in   rt/lola/control/modification   ExecutedModification  lola.latched
//   in   rt/lola/stabilizer             StabilizerOutput      lola.event; may be absent (optional:
//                                                             READY does not wait for it); each
//                                                             message also one line of stabilizer.csv
//   out  rt/lola/health                 Health                rows written, counters
// Every input is handled on the middleware's receive thread (CallbackReader), serialized by
// one mutex; rows are written from the truth and sensors callbacks (RowAssembler decides
// when). READY once the truth reader is matched: every truth sample written after READY is
// recorded.
#include "node.hpp"

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>

#include "lola/bus/endpoints.hpp"
#include "lola/pattern/plan_follower.hpp"
#include "lola/record/planned_motion.hpp"
#include "lola/record/row_assembler.hpp"
#include "lola/record/stabilizer_writer.hpp"
#include "lola_msgs/msg/ExecutedModificationPubSubTypes.h"
#include "lola_msgs/msg/GroundTruthPubSubTypes.h"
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
        rows_(options.sensor_wait_ticks),
        rows_written_(ctx.health().counter("rows_written")),
        truth_duplicates_(ctx.health().counter("truth_duplicates")),
        rows_without_own_sensors_(ctx.health().counter("rows_without_own_sensors")),
        plans_refused_(ctx.health().counter("plans_refused")),
        stabilizer_outputs_(ctx.health().counter("stabilizer_outputs")) {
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
    while (!ctx_.shutdown().wait_for(100ms))
      update_health();
    // No callback after this; then the rows still waiting for their sensors.
    truth_in_.reset();
    sensors_in_.reset();
    stabilizer_in_.reset();
    modification_in_.reset();
    plan_in_.reset();
    std::lock_guard<std::mutex> lock(mutex_);
    rows_.finish();
    write_ready_rows();
    writer_.flush();
    stabilizer_writer_.flush();
    update_counters();
    if (!writer_.ok() || !stabilizer_writer_.ok()) {
      log::error("writing the record failed");
      return 1;
    }
    return 0;
  }

 private:
  void on_truth(const lola_msgs::msg::GroundTruth& m) {
    truth_seen_.store(true);
    std::lock_guard<std::mutex> lock(mutex_);
    from_message(m, truth_);
    rows_.offer_truth(truth_);
    write_ready_rows();
  }

  void on_sensors(const lola_msgs::msg::SensorState& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    from_message(m, sensors_);
    rows_.offer_sensors(sensors_);
    write_ready_rows();
  }

  void on_modification(const lola_msgs::msg::ExecutedModification& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    from_message(m, modification_);
    rows_.offer_modification(modification_);
  }

  void on_stabilizer(const lola_msgs::msg::StabilizerOutput& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    from_message(m, stabilizer_);
    rows_.offer_stabilizer(stabilizer_);
    from_message(m, stabilizer_record_);
    stabilizer_writer_.write(stabilizer_record_);
  }

  void on_plan(const lola_msgs::msg::WalkingPlan& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto offer = plans_.offer(m);
    if (offer == pattern::PlanFollower::Offer::kRefused ||
        offer == pattern::PlanFollower::Offer::kOverflow) {
      ++plans_refused_;
      log::warn(plans_.problem());
    }
  }

  /// Under mutex_.
  void write_ready_rows() {
    while (rows_.next_row(row_)) {
      planned_at(plans_, row_.truth.tick, plan_sample_, row_.plan);
      writer_.write(row_);
      last_tick_ = row_.truth.tick;
    }
  }

  /// Under mutex_.
  void update_counters() {
    rows_written_.store(static_cast<int64_t>(writer_.rows_written()));
    truth_duplicates_.store(rows_.truth_duplicates());
    rows_without_own_sensors_.store(rows_.rows_without_own_sensors());
    stabilizer_outputs_.store(static_cast<int64_t>(stabilizer_writer_.rows_written()));
    ctx_.health().set_tick(last_tick_);
  }

  void update_health() {
    std::lock_guard<std::mutex> lock(mutex_);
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
  std::mutex mutex_;  // guards everything below (the receive callbacks and the health loop)
  RowAssembler rows_;
  pattern::PlanFollower plans_;
  pattern::PatternSample plan_sample_;
  RecordRow row_;
  TruthPart truth_;
  SensorPart sensors_;
  ModificationPart modification_;
  StabilizerPart stabilizer_;
  StabilizerRecord stabilizer_record_;
  uint64_t last_tick_ = 0;
  std::atomic<int64_t>& rows_written_;
  std::atomic<int64_t>& truth_duplicates_;
  std::atomic<int64_t>& rows_without_own_sensors_;
  std::atomic<int64_t>& plans_refused_;
  std::atomic<int64_t>& stabilizer_outputs_;
  // Declared last: destroyed first, so no callback runs on a half-destroyed node.
  std::atomic<bool> truth_seen_{false};  // a truth sample arrived (READY)
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::WalkingPlanPubSubType>> plan_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::ExecutedModificationPubSubType>>
      modification_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::StabilizerOutputPubSubType>> stabilizer_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::SensorStatePubSubType>> sensors_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::GroundTruthPubSubType>> truth_in_;
};

}  // namespace

int run_record_node(bus::NodeContext& ctx, const RecordOptions& options, RecordWriter& writer,
                    StabilizerWriter& stabilizer_writer) {
  RecordNode node(ctx, options, writer, stabilizer_writer);
  return node.run();
}

}  // namespace lola::record

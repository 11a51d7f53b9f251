// One row of the recorder's per-tick log (record.csv): what the simulator says happened, what
// the sensors measured, what the plan asked for and what the controllers modified, all at one
// device tick. Plain data, no DDS; for_each_column() is the one place that fixes the CSV
// column names and their order (README.md of components/record lists them with units).
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>

namespace lola::record {

/// "No sample of this input yet" in the *_tick fields of the input parts.
inline constexpr int64_t kNoSample = -1;

using Vec2 = std::array<double, 2>;
using Vec3 = std::array<double, 3>;

/// rt/lola/sim/truth (GroundTruth): the row clock. World frame.
struct TruthPart {
  uint64_t tick = 0;
  int64_t stamp_ns = 0;                 // sim time [ns]
  Vec2 inclination{};                   // [about x, about y] [rad]
  Vec2 inclination_rate{};              // [rad/s]
  Vec3 com_position{};                  // [m]
  std::array<Vec3, 2> sole_position{};  // sole centres [left, right] [m]
  std::array<Vec3, 2> contact_force{};  // ground contact force per foot [left, right] [N]
  Vec3 push_force{};                    // external push acting now [N]
  bool fallen = false;
};

/// rt/lola/sensors (SensorState): the hal's measurement. Wrenches in each sole frame.
struct SensorPart {
  int64_t tick = kNoSample;
  Vec2 inclination{};               // phi_m [rad]
  Vec2 inclination_rate{};          // [rad/s]
  std::array<Vec3, 2> force{};      // measured sole force [left, right] [N]
  std::array<Vec3, 2> torque{};     // measured sole torque [left, right] [N m]
  std::array<bool, 2> contact{};    // contact flags [left, right]
  double total_normal_force = 0.0;  // [N]
};

/// w_id at the row's tick, from rt/lola/plan. World frame.
struct PlanPart {
  int64_t revision = kNoSample;         // WalkingPlan.revision evaluated; kNoSample: no plan
  Vec3 com_position{};                  // [m]
  std::array<Vec3, 2> sole_position{};  // [left, right] [m]
  std::array<bool, 2> stance{};         // planned contact [left, right]
};

/// rt/lola/control/modification (ExecutedModification), joined on its tick.
struct ModificationPart {
  int64_t tick = kNoSample;
  Vec2 com_offset{};           // Delta x_b [m], world
  Vec2 com_velocity_offset{};  // Delta xdot_b [m/s], world
  Vec3 swing_foot_offset{};    // [m], world
  uint32_t touchdown_count = 0;
  Vec3 touchdown_position{};  // actual sole centre at the latest touchdown [m], world
  double fade = 0.0;          // blend factor of the stabilizer's modification [0, 1]
  std::array<Vec3, 2> foot_offsets{};  // executed offset of each sole from w_id [left, right] [m], world
};

/// rt/lola/stabilizer (StabilizerOutput), joined on its apply_tick (the output in force).
struct StabilizerPart {
  int64_t tick = kNoSample;        // tick of the estimate the solve started from
  int64_t apply_tick = kNoSample;  // from this tick on it applies
  uint8_t mode = 0;                // StabilizerOutput_Constants::MODE_*
  Vec2 step_offset{};              // Delta L [m], T frame
  Vec2 foot_rotation{};            // Delta c [rad]
  double foot_height = 0.0;        // Delta z [m]
};

struct RecordRow {
  TruthPart truth;
  SensorPart sensors;
  PlanPart plan;
  ModificationPart modification;
  StabilizerPart stabilizer;
};

/// Calls column(name, value) for every column of `row` in the CSV order. `value` is a
/// uint64_t, int64_t, uint32_t, uint8_t, bool or double (the time column is a double [s]).
template <class Row, class Column>
void for_each_column(Row& row, Column&& column) {
  const char* const xyz[3] = {"x", "y", "z"};
  const char* const side[2] = {"l", "r"};
  char name[40];
  auto vec = [&](const char* prefix, const auto& v, int n) {
    for (int i = 0; i < n; ++i) {
      std::snprintf(name, sizeof name, "%s_%s", prefix, xyz[i]);
      column(static_cast<const char*>(name), v[i]);
    }
  };
  auto per_foot = [&](const char* prefix, const char* suffix, const auto& v) {
    for (int f = 0; f < 2; ++f) {
      char foot_prefix[32];
      std::snprintf(foot_prefix, sizeof foot_prefix, "%s_%s%s", prefix, side[f], suffix);
      vec(foot_prefix, v[f], 3);
    }
  };
  auto flags = [&](const char* prefix, const auto& v) {
    for (int f = 0; f < 2; ++f) {
      std::snprintf(name, sizeof name, "%s_%s", prefix, side[f]);
      column(static_cast<const char*>(name), v[f]);
    }
  };
  const auto& t = row.truth;
  const auto& s = row.sensors;
  const auto& p = row.plan;
  const auto& m = row.modification;
  const auto& u = row.stabilizer;
  column("tick", t.tick);
  column("time_s", static_cast<double>(t.stamp_ns) * 1e-9);
  column("sensors_tick", s.tick);
  column("plan_revision", p.revision);
  column("modification_tick", m.tick);
  column("stabilizer_tick", u.tick);
  column("stabilizer_apply_tick", u.apply_tick);
  vec("incl_true", t.inclination, 2);
  vec("incl_meas", s.inclination, 2);
  vec("incl_rate_true", t.inclination_rate, 2);
  vec("incl_rate_meas", s.inclination_rate, 2);
  vec("com_plan", p.com_position, 3);
  vec("com_true", t.com_position, 3);
  per_foot("foot", "_plan", p.sole_position);
  per_foot("foot", "_true", t.sole_position);
  flags("contact_plan", p.stance);
  flags("contact_meas", s.contact);
  per_foot("force", "_true", t.contact_force);
  per_foot("fts_force", "", s.force);
  per_foot("fts_torque", "", s.torque);
  column("total_normal_force", s.total_normal_force);
  vec("push", t.push_force, 3);
  column("fallen", t.fallen);
  vec("com_offset", m.com_offset, 2);
  vec("com_velocity_offset", m.com_velocity_offset, 2);
  vec("swing_offset", m.swing_foot_offset, 3);
  column("touchdown_count", m.touchdown_count);
  vec("touchdown", m.touchdown_position, 3);
  column("fade", m.fade);
  per_foot("foot_offset", "", m.foot_offsets);
  column("stabilizer_mode", u.mode);
  vec("step_offset", u.step_offset, 2);
  vec("foot_rotation", u.foot_rotation, 2);
  column("foot_height", u.foot_height);
}

}  // namespace lola::record

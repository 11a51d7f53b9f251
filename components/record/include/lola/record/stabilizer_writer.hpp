// stabilizer.csv: every StabilizerOutput (rt/lola/stabilizer) the recorder received, one line
// per message in arrival order (one writer, RELIABLE: its publication order), with the whole
// u_x, u_y grids. record.csv holds only Gamma of the output in force at each tick; this file is
// what tools/plot_modification.py integrates into the single optimizations' predictions.
// Numbers as in record.csv (csv_number.hpp); u_x and u_y are one column each, their values
// joined with ';' (empty when the grid is empty). No DDS.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "lola/record/record_row.hpp"

namespace lola::record {

/// One StabilizerOutput, as stabilizer.csv writes it (fields and units: the IDL,
/// idl/lola_msgs/msg/StabilizerOutput.idl).
struct StabilizerRecord {
  uint64_t tick = 0;          // tick of the estimate the solve started from
  uint64_t apply_tick = 0;    // u_x[0], u_y[0] apply from this tick on
  uint8_t mode = 0;           // StabilizerOutput_Constants::MODE_*
  uint32_t step_index = 0;    // Footstep.index of the modified landing
  double frame_yaw = 0.0;     // heading of the T frame [rad]
  Vec2 step_offset{};         // Delta L [m], T frame
  Vec2 foot_rotation{};       // Delta c [rad]
  double foot_height = 0.0;   // Delta z [m]
  Vec2 cost{};                // final J [x, y]
  std::array<uint32_t, 2> iterations{};  // CG iterations [x, y]
  double solve_time_ms = 0.0;  // wall clock: differs between identical runs
  double u_step_s = 0.0;       // grid step h of u [s]
  std::vector<double> u_x;     // [m/s^2], u_x[i] on [apply + i h, apply + (i+1) h)
  std::vector<double> u_y;     // [m/s^2]
};

class StabilizerWriter {
 public:
  /// Writes the header line to `out`, which must outlive the writer.
  explicit StabilizerWriter(std::ostream& out);

  /// Appends `record` as one line.
  void write(const StabilizerRecord& record);
  void flush() { out_.flush(); }
  bool ok() const { return static_cast<bool>(out_); }
  std::size_t rows_written() const { return rows_written_; }

  /// The column names, in order: tick, apply_tick, mode, step_index, frame_yaw,
  /// step_offset_x, step_offset_y, foot_rotation_x, foot_rotation_y, foot_height, cost_x,
  /// cost_y, iterations_x, iterations_y, solve_time_ms, u_step_s, u_x, u_y.
  static std::vector<std::string> column_names();
  static std::string header();

 private:
  std::ostream& out_;
  std::string line_;
  std::size_t rows_written_ = 0;
};

}  // namespace lola::record

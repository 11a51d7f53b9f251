// StabilizerWriter: StabilizerRecord -> one line of stabilizer.csv (see stabilizer_writer.hpp).
#include "lola/record/stabilizer_writer.hpp"

#include "lola/record/csv_number.hpp"

namespace lola::record {
namespace {

/// Calls column(name, value) for every scalar column in order; the two u grids follow.
template <class Column>
void for_each_scalar(const StabilizerRecord& r, Column&& column) {
  column("tick", r.tick);
  column("apply_tick", r.apply_tick);
  column("mode", r.mode);
  column("step_index", r.step_index);
  column("frame_yaw", r.frame_yaw);
  column("step_offset_x", r.step_offset[0]);
  column("step_offset_y", r.step_offset[1]);
  column("foot_rotation_x", r.foot_rotation[0]);
  column("foot_rotation_y", r.foot_rotation[1]);
  column("foot_height", r.foot_height);
  column("cost_x", r.cost[0]);
  column("cost_y", r.cost[1]);
  column("iterations_x", r.iterations[0]);
  column("iterations_y", r.iterations[1]);
  column("solve_time_ms", r.solve_time_ms);
  column("u_step_s", r.u_step_s);
}

void append_grid(std::string& line, const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) line.push_back(';');
    append_number(line, values[i]);
  }
}

}  // namespace

StabilizerWriter::StabilizerWriter(std::ostream& out) : out_(out) {
  out_ << header() << '\n';
  line_.reserve(16384);
}

void StabilizerWriter::write(const StabilizerRecord& record) {
  line_.clear();
  for_each_scalar(record, [&](const char*, auto value) {
    append_number(line_, value);
    line_.push_back(',');
  });
  append_grid(line_, record.u_x);
  line_.push_back(',');
  append_grid(line_, record.u_y);
  line_.push_back('\n');
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  ++rows_written_;
}

std::vector<std::string> StabilizerWriter::column_names() {
  std::vector<std::string> names;
  for_each_scalar(StabilizerRecord{}, [&](const char* name, auto) { names.emplace_back(name); });
  names.emplace_back("u_x");
  names.emplace_back("u_y");
  return names;
}

std::string StabilizerWriter::header() {
  std::string line;
  for (const std::string& name : column_names()) {
    if (!line.empty()) line.push_back(',');
    line += name;
  }
  return line;
}

}  // namespace lola::record

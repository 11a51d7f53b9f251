// The body of the lola_record process (src/node.cpp).
#pragma once

#include <string>

#include "lola/bus/node.hpp"
#include "lola/record/record_writer.hpp"
#include "lola/record/stabilizer_writer.hpp"

namespace lola::record {

struct RecordOptions {
  std::string out_dir;         // --out DIR: DIR/record.csv and DIR/stabilizer.csv
  int sensor_wait_ticks = 20;  // --sensor-wait-ticks N (RowAssembler)
  // --drain-max-s S: the longest drain at the stop (RecordNode::drain) [s]; below the time the
  // launcher gives it between SIGINT and SIGTERM (the graph's stop_timeout_s).
  double drain_max_s = 2.0;
};

/// Records until shutdown into `writer` (one row per truth tick) and `stabilizer_writer` (one
/// line per StabilizerOutput), then writes the rows still pending and flushes.
/// The exit code: 0, or 1 if writing failed.
int run_record_node(bus::NodeContext& ctx, const RecordOptions& options, RecordWriter& writer,
                    StabilizerWriter& stabilizer_writer);

}  // namespace lola::record

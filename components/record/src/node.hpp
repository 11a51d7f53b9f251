// The body of the lola_record process (src/node.cpp).
#pragma once

#include <string>

#include "lola/bus/node.hpp"
#include "lola/record/record_writer.hpp"

namespace lola::record {

struct RecordOptions {
  std::string out_dir;         // --out DIR: the log is DIR/record.csv
  int sensor_wait_ticks = 20;  // --sensor-wait-ticks N (RowAssembler)
};

/// Records until shutdown into `writer`, then writes the rows still pending and flushes.
/// The exit code: 0, or 1 if writing failed.
int run_record_node(bus::NodeContext& ctx, const RecordOptions& options, RecordWriter& writer);

}  // namespace lola::record

// `deploy/compose run` from a test: the scenario player's graph on a given DDS domain, with
// the already built binaries, and what two such runs of a lockstep scenario must share.
#pragma once

#include <string>
#include <vector>

#include "lola/test/process.hpp"

namespace lola::test {

/// `SOURCE_DIR/deploy/compose run --domain DOMAIN ARGS...` with LOLA_BIN_DIR=`bin_dir` and no
/// build step, within `timeout`.
RunResult compose_run(const std::string& source_dir, const std::string& bin_dir, int domain,
                      const std::vector<std::string>& args, Milliseconds timeout);

/// metrics.json without its wall-clock `timing` block: the part two lockstep runs of the same
/// scenario give identically.
std::string metrics_without_timing(const std::string& metrics);

}  // namespace lola::test

// `deploy/compose run` from a test: the scenario player's graph on a given DDS domain, with
// the already built binaries, and what two such runs of a lockstep scenario must share.
#pragma once

#include <string>
#include <vector>

#include "lola/test/files.hpp"
#include "lola/test/json.hpp"
#include "lola/test/process.hpp"

namespace lola::test {

/// `SOURCE_DIR/deploy/compose run --domain DOMAIN ARGS...` with LOLA_BIN_DIR=`bin_dir` and no
/// build step, within `timeout`.
RunResult compose_run(const std::string& source_dir, const std::string& bin_dir, int domain,
                      const std::vector<std::string>& args, Milliseconds timeout);

/// A run into `out`/`name` (its --out; --runs-dir `out`): the result and that directory.
struct ComposeRunIn {
  RunResult result;
  std::string dir;
};
ComposeRunIn compose_run_in(const std::string& source_dir, const std::string& bin_dir, TempDir& out,
                            const std::string& name, const std::vector<std::string>& args, int domain,
                            Milliseconds timeout);

/// The metrics.json in a run's --out directory; throws std::runtime_error naming the
/// directory if there is none.
Json metrics_of(const std::string& dir);
inline Json metrics_of(const ComposeRunIn& run) { return metrics_of(run.dir); }

/// metrics.json without its wall-clock `timing` block: the part two lockstep runs of the same
/// scenario give identically.
std::string metrics_without_timing(const std::string& metrics);

/// Where two texts first differ, for a failure message: "line N:\n  a: ...\n  b: ..." with
/// the line counts of both; empty if they are equal.
std::string first_difference(const std::string& a, const std::string& b);

/// What two lockstep runs of one scenario give identically, from a run's --out directory:
/// metrics.json without its timing and the per-tick log.csv ("missing" for an absent file).
struct LockstepRecord {
  std::string metrics;
  std::string log;
};
LockstepRecord lockstep_record(const std::string& dir);

/// Empty if the two records are identical; otherwise which part differs, and where.
std::string lockstep_difference(const LockstepRecord& a, const LockstepRecord& b);

}  // namespace lola::test

#include "lola/test/compose_run.hpp"

#include <sstream>
#include <stdexcept>

namespace lola::test {

RunResult compose_run(const std::string& source_dir, const std::string& bin_dir, int domain,
                      const std::vector<std::string>& args, Milliseconds timeout) {
  std::vector<std::string> argv{source_dir + "/deploy/compose", "run", "--domain",
                                std::to_string(domain)};
  argv.insert(argv.end(), args.begin(), args.end());
  return run({argv, {{"LOLA_COMPOSE_NO_BUILD", "1"}, {"LOLA_BIN_DIR", bin_dir}}}, timeout);
}

ComposeRunIn compose_run_in(const std::string& source_dir, const std::string& bin_dir, TempDir& out,
                            const std::string& name, const std::vector<std::string>& args, int domain,
                            Milliseconds timeout) {
  ComposeRunIn run;
  run.dir = out.path() + "/" + name;
  std::vector<std::string> all{"--out", run.dir, "--runs-dir", out.path()};
  all.insert(all.end(), args.begin(), args.end());
  run.result = compose_run(source_dir, bin_dir, domain, all, timeout);
  return run;
}

Json metrics_of(const std::string& dir) {
  const auto text = read_file(dir + "/metrics.json");
  if (!text) throw std::runtime_error("no metrics.json in " + dir);
  return Json::parse(*text);
}

std::string metrics_without_timing(const std::string& metrics) {
  const auto at = metrics.find("\"timing\"");
  return at == std::string::npos ? metrics : metrics.substr(0, at);
}

std::string first_difference(const std::string& a, const std::string& b) {
  if (a == b) return {};
  std::istringstream in_a(a), in_b(b);
  std::string line_a, line_b;
  long line = 0, lines_a = 0, lines_b = 0, first = -1;
  std::string at_a, at_b;
  for (;;) {
    const bool more_a = static_cast<bool>(std::getline(in_a, line_a));
    const bool more_b = static_cast<bool>(std::getline(in_b, line_b));
    if (!more_a && !more_b) break;
    ++line;
    lines_a += more_a;
    lines_b += more_b;
    if (first < 0 && (more_a != more_b || line_a != line_b)) {
      first = line;
      at_a = more_a ? line_a : "(end)";
      at_b = more_b ? line_b : "(end)";
    }
  }
  std::ostringstream out;
  out << "first difference at line " << first << " (of " << lines_a << " and " << lines_b
      << " lines):\n  a: " << at_a << "\n  b: " << at_b;
  return out.str();
}

LockstepRecord lockstep_record(const std::string& dir) {
  return {metrics_without_timing(read_file(dir + "/metrics.json").value_or("missing")),
          read_file(dir + "/log.csv").value_or("missing")};
}

std::string lockstep_difference(const LockstepRecord& a, const LockstepRecord& b) {
  std::string difference;
  if (a.metrics != b.metrics)
    difference += "metrics.json differs, " + first_difference(a.metrics, b.metrics) + "\n";
  if (a.log != b.log)
    difference += "the per-tick logs differ, " + first_difference(a.log, b.log) + "\n";
  return difference;
}

}  // namespace lola::test

#include "lola/test/compose_run.hpp"

namespace lola::test {

RunResult compose_run(const std::string& source_dir, const std::string& bin_dir, int domain,
                      const std::vector<std::string>& args, Milliseconds timeout) {
  std::vector<std::string> argv{source_dir + "/deploy/compose", "run", "--domain",
                                std::to_string(domain)};
  argv.insert(argv.end(), args.begin(), args.end());
  return run({argv, {{"LOLA_COMPOSE_NO_BUILD", "1"}, {"LOLA_BIN_DIR", bin_dir}}}, timeout);
}

std::string metrics_without_timing(const std::string& metrics) {
  const auto at = metrics.find("\"timing\"");
  return at == std::string::npos ? metrics : metrics.substr(0, at);
}

}  // namespace lola::test

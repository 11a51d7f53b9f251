// lola_hardware_bridge: the robot's wire protocol <-> the device topics.
#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "lola/bus/node.hpp"
#include "node.hpp"

int main(int argc, char** argv) {
  lola::bus::NodeMain node(
      "lola_hardware_bridge",
      "Bridges the robot's wire protocol (UDP, docs/hardware_protocol.md) to the device\n"
      "topics: device/state out, device/command in, as lola_sim serves them.");
  lola::hardware_bridge::BridgeNodeConfig config;
  node.cli().add("--listen", "HOST:PORT", "where the STATE frames arrive (listen)", &config.listen);
  node.cli().add("--robot", "HOST:PORT", "the robot's command port (robot)", &config.robot);
  node.cli().add("--link-drop", "X", "fraction of COMMAND frames dropped", &config.faults.drop);
  node.cli().add("--link-corrupt", "X", "fraction with one bit flipped", &config.faults.corrupt);
  node.cli().add("--link-duplicate", "X", "fraction sent twice", &config.faults.duplicate);
  node.cli().add("--link-reorder", "X", "fraction sent after the next", &config.faults.reorder);
  node.cli().add("--link-delay-ms", "MS", "added delay of every COMMAND frame [ms]",
                 &config.faults.delay_ms);
  long seed = -1;
  node.cli().add("--link-seed", "N", "seed of the injected faults", &seed);
  node.add_time_mode_flags(&config.time_mode, "reliable device/command reader (deterministic runs)",
                           "newest-sample device/command reader");
  if (const int rc = node.parse(argc, argv, config); rc >= 0) return rc;
  if (seed >= 0) config.faults.seed = static_cast<uint64_t>(seed);
  // A bad address from the command line is a usage error (2); from the config file a config
  // error (1) naming the file, line and key.
  for (const auto& [key, value] :
       {std::pair<const char*, const std::string&>{"listen", config.listen},
        {"robot", config.robot}}) {
    try {
      lola::hardware_protocol::parse_udp_address(value);
    } catch (const std::invalid_argument& e) {
      const std::string flag = std::string("--") + key;
      const bool from_flag = std::any_of(argv + 1, argv + argc, [&](const char* arg) {
        return arg == flag || std::string(arg).rfind(flag + "=", 0) == 0;
      });
      const std::string& file = node.options().config_file;
      if (from_flag || file.empty()) {
        lola::log::error(flag, ": ", e.what());
        return 2;
      }
      lola::log::error(
          lola::config::ConfigError(file, lola::config::line_of_key(file, key), key, e.what())
              .what());
      return 1;
    }
  }
  for (double f :
       {config.faults.drop, config.faults.corrupt, config.faults.duplicate, config.faults.reorder})
    if (!(f >= 0.0 && f <= 1.0)) {
      lola::log::error("--link-*: a fraction must be in [0, 1]");
      return 2;
    }
  return node.run([&](lola::bus::NodeContext& ctx) {
    return lola::hardware_bridge::run_bridge_node(ctx, config);
  });
}

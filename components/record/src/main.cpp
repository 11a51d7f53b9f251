// lola_record: the per-tick log of the main signals (ground truth, sensors, plan,
// modifications, stabilizer output) of a simulated run, as DIR/record.csv, and every
// stabilizer output with its u grids as DIR/stabilizer.csv.
#include <filesystem>
#include <fstream>
#include <system_error>

#include "lola/bus/node.hpp"
#include "node.hpp"

int main(int argc, char** argv) {
  lola::bus::NodeMain node(
      "lola_record",
      "Writes one CSV row per rt/lola/sim/truth tick with the sensors, the plan evaluated at\n"
      "that tick, the executed modification and the stabilizer output to DIR/record.csv\n"
      "(see components/record/README.md; plot with tools/plot_record.py DIR), and every\n"
      "rt/lola/stabilizer message to DIR/stabilizer.csv.");
  lola::record::RecordOptions options;
  node.cli().add("--out", "DIR", "output directory (created if missing); required",
                 &options.out_dir);
  node.cli().add("--sensor-wait-ticks", "N",
                 "truth ticks a row waits for its tick's sensors (default 20; 0: none)",
                 &options.sensor_wait_ticks);
  node.cli().add("--drain-max-s", "S",
                 "the longest drain of the truth stream at the stop (default 2; below the "
                 "launcher's time between SIGINT and SIGTERM)",
                 &options.drain_max_s);
  if (const int rc = node.parse(argc, argv); rc >= 0) return rc;
  if (options.out_dir.empty()) {
    lola::log::error("--out DIR is required");
    return 2;
  }
  if (!(options.drain_max_s >= 0.0 && options.drain_max_s <= 600.0)) {
    lola::log::error("--drain-max-s must be in [0, 600] s");
    return 2;
  }
  if (options.sensor_wait_ticks < 0) {
    lola::log::error("--sensor-wait-ticks must be >= 0");
    return 2;
  }
  // The file first: a path that cannot be written fails before any DDS entity exists.
  std::error_code error;
  std::filesystem::create_directories(options.out_dir, error);
  const std::string path = (std::filesystem::path(options.out_dir) / "record.csv").string();
  std::ofstream file;
  // Unbuffered: RecordWriter buffers whole rows itself, so each of its flushes is one write(2)
  // of complete lines and a killed process leaves no half-written buffer behind.
  file.rdbuf()->pubsetbuf(nullptr, 0);
  file.open(path, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!file) {
    lola::log::error(path, ": cannot write the record",
                     error ? " (" + error.message() + ")" : std::string());
    return 1;
  }
  const std::string stabilizer_path =
      (std::filesystem::path(options.out_dir) / "stabilizer.csv").string();
  std::ofstream stabilizer_file(stabilizer_path,
                                std::ios::out | std::ios::trunc | std::ios::binary);
  if (!stabilizer_file) {
    lola::log::error(stabilizer_path, ": cannot write the stabilizer record");
    return 1;
  }
  lola::record::RecordWriter writer(file);
  lola::record::StabilizerWriter stabilizer_writer(stabilizer_file);
  const int rc = node.run([&](lola::bus::NodeContext& ctx) {
    return lola::record::run_record_node(ctx, options, writer, stabilizer_writer);
  });
  file.close();
  stabilizer_file.close();
  if (!file || !stabilizer_file) {
    lola::log::error(!file ? path : stabilizer_path, ": writing the record failed");
    return 1;
  }
  lola::log::info("wrote ", writer.rows_written(), " rows to ", path, ", ",
                  stabilizer_writer.rows_written(), " stabilizer outputs to ", stabilizer_path);
  return rc;
}

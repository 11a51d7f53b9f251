// lola_record seen from the bus: the test plays the simulator (rt/lola/sim/truth), the hal
// (rt/lola/sensors) and the local stabilizer (rt/lola/control/modification) and reads the
// CSV the process wrote. Domain id 7.
#include <atomic>
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lola/bus/endpoints.hpp"
#include "lola/record/record_writer.hpp"
#include "lola/test/files.hpp"
#include "lola/test/process.hpp"
#include "lola_msgs/msg/ExecutedModificationPubSubTypes.h"
#include "lola_msgs/msg/GroundTruthPubSubTypes.h"
#include "lola_msgs/msg/SensorStatePubSubTypes.h"

namespace {

using namespace std::chrono_literals;
constexpr int kDomain = 7;

std::vector<std::vector<std::string>> read_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream fields_in(line);
    std::string field;
    while (std::getline(fields_in, field, ','))
      fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

lola::test::Process start_record(const std::string& out) {
  return lola::test::Process({{LOLA_RECORD, "--out", out},
                              {{"LOLA_DOMAIN", std::to_string(kDomain)},
                               {"LOLA_QOS_FILE", LOLA_SOURCE_DIR "/config/qos/lola_qos.xml"}}});
}

void wait_acknowledged(eprosima::fastdds::dds::DataWriter* writer) {
  writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
}

TEST(RecordBus, OneRowPerTruthTickJoinedWithItsSensors) {
  lola::test::TempDir dir("record_bus");
  lola::bus::ParticipantOptions options;
  options.domain_id = kDomain;
  options.qos_file = LOLA_SOURCE_DIR "/config/qos/lola_qos.xml";
  options.name = "record_bus_test";
  lola::bus::Participant participant(options);
  lola::bus::Writer<lola_msgs::msg::GroundTruthPubSubType> truth(participant,
                                                                 lola::bus::topics::kTruth);
  lola::bus::Writer<lola_msgs::msg::SensorStatePubSubType> sensors(participant,
                                                                   lola::bus::topics::kSensors);
  lola::bus::Writer<lola_msgs::msg::ExecutedModificationPubSubType> modification(
      participant, lola::bus::topics::kModification);

  auto record = start_record(dir.path());
  // READY comes with the first truth sample: publish tick 0 as a paused simulator does (every
  // 100 ms; the recorder writes a repeated tick once).
  lola_msgs::msg::GroundTruth t{};
  t.com_position() = {0.0, 0.0, 0.93};  // tick 0 as the loop below sends it
  t.contact_force() = {0, 0, 290.0, 0, 0, 291.0};
  std::atomic<bool> ready{false};
  std::thread paused_device([&] {
    while (!ready.load()) {
      truth.publish(t);
      std::this_thread::sleep_for(100ms);
    }
  });
  const bool got_ready = record
                             .wait_for_line(lola::test::Stream::out,
                                            [](const std::string& l) { return l == "READY"; },
                                            20000ms)
                             .has_value();
  ready.store(true);
  paused_device.join();
  ASSERT_TRUE(got_ready) << record.transcript();
  // The truth path is up; the others match at about the same time.
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((sensors.matched() == 0 || modification.matched() == 0) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);
  ASSERT_GT(sensors.matched(), 0);

  constexpr uint64_t kTicks = 300;
  lola_msgs::msg::SensorState s{};
  lola_msgs::msg::ExecutedModification m{};
  for (uint64_t k = 0; k < kTicks; ++k) {
    t.tick(k);
    t.stamp_ns(static_cast<int64_t>(k) * 1000000);
    t.com_position() = {0.001 * static_cast<double>(k), 0.0, 0.93};
    t.contact_force() = {0, 0, 290.0, 0, 0, 291.0};
    truth.publish(t);
    if (k == 100) truth.publish(t);  // a redelivery: no second row
    if (k == 150) {
      m.tick(150);
      m.touchdown_count(1);
      modification.publish(m);
    }
    s.tick(k);
    s.inclination() = {1e-4 * static_cast<double>(k), -1e-4};
    sensors.publish(s);
    std::this_thread::sleep_for(200us);
  }
  wait_acknowledged(truth.dds());
  wait_acknowledged(sensors.dds());
  wait_acknowledged(modification.dds());

  record.send_signal(SIGINT);
  const auto status = record.wait(15000ms);
  ASSERT_TRUE(status) << record.transcript();
  EXPECT_TRUE(status->success()) << status->describe() << "\n" << record.transcript();

  const auto text = lola::test::read_file(dir.path() + "/record.csv");
  ASSERT_TRUE(text);
  const auto rows = read_csv(*text);
  ASSERT_EQ(rows.size(), kTicks + 1) << record.transcript();
  const auto& header = rows[0];
  EXPECT_EQ(header, lola::record::RecordWriter::column_names());
  const std::size_t tick = column(header, "tick"), sensors_tick = column(header, "sensors_tick"),
                    incl = column(header, "incl_meas_x"), com = column(header, "com_true_x"),
                    mod_tick = column(header, "modification_tick"),
                    touchdowns = column(header, "touchdown_count"),
                    plan = column(header, "plan_revision"),
                    force = column(header, "force_r_true_z");
  for (uint64_t k = 0; k < kTicks; ++k) {
    const auto& row = rows[k + 1];
    ASSERT_EQ(row.size(), header.size());
    const std::string ks = std::to_string(k);
    EXPECT_EQ(row[tick], ks);
    EXPECT_EQ(row[sensors_tick], ks) << "row " << k;
    EXPECT_EQ(std::stod(row[incl]), 1e-4 * static_cast<double>(k));
    EXPECT_EQ(std::stod(row[com]), 0.001 * static_cast<double>(k));
    EXPECT_EQ(row[mod_tick], k < 150 ? "-1" : "150") << "row " << k;
    EXPECT_EQ(row[touchdowns], k < 150 ? "0" : "1");
    EXPECT_EQ(row[plan], "-1");
    EXPECT_EQ(row[force], "291");
  }
}

TEST(RecordBus, CommandLineAndFileErrors) {
  auto missing_out = lola::test::run({{LOLA_RECORD}, {{"LOLA_DOMAIN", "7"}}}, 10000ms);
  ASSERT_TRUE(missing_out.status);
  EXPECT_EQ(missing_out.status->code, 2) << missing_out.err;
  EXPECT_NE(missing_out.err.find("--out"), std::string::npos) << missing_out.err;

  lola::test::TempDir dir("record_bus");
  const std::string blocker = dir.path() + "/file";
  std::FILE* file = std::fopen(blocker.c_str(), "w");  // a file where --out wants a directory
  ASSERT_NE(file, nullptr);
  std::fclose(file);
  auto unwritable =
      lola::test::run({{LOLA_RECORD, "--out", blocker + "/sub"}, {{"LOLA_DOMAIN", "7"}}}, 10000ms);
  ASSERT_TRUE(unwritable.status);
  EXPECT_EQ(unwritable.status->code, 1) << unwritable.err;
  EXPECT_NE(unwritable.err.find("record.csv"), std::string::npos) << unwritable.err;
}

}  // namespace

// The QoS XML is what the endpoints get: the profile values, not Fast DDS defaults.
#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>

#include "bus_test_util.hpp"
#include "lola/bus/endpoints.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/UserCommandPubSubTypes.h"

namespace {

using namespace eprosima::fastdds::dds;
using lola::bus::Reader;
using lola::bus::ShutdownSignal;
using lola::bus::Writer;
using StateType = lola_msgs::msg::DeviceStatePubSubType;
namespace topics = lola::bus::topics;
namespace profiles = lola::bus::profiles;

TEST(QosProfile, ParticipantLeaseAndAnnouncementComeFromTheXml) {
  auto p = lola::bus::test::make_participant(101);
  const auto& discovery = p->dds()->get_qos().wire_protocol().builtin.discovery_config;
  EXPECT_EQ(discovery.leaseDuration.seconds, 2);
  EXPECT_EQ(discovery.leaseDuration.nanosec, 0u);
  EXPECT_EQ(discovery.leaseDuration_announcementperiod.seconds, 0);
  EXPECT_EQ(discovery.leaseDuration_announcementperiod.nanosec, 500000000u);
}

TEST(QosProfile, StreamWriterReportsTheXmlDeadlineAndReliability) {
  auto p = lola::bus::test::make_participant(102);
  Writer<StateType> writer(*p, topics::kDeviceState);
  const DataWriterQos qos = writer.dds()->get_qos();
  EXPECT_EQ(qos.deadline().period.seconds, 0);
  EXPECT_EQ(qos.deadline().period.nanosec, 5000000u);  // 5 ms, as in config/qos/lola_qos.xml
  EXPECT_EQ(qos.reliability().kind, RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(qos.durability().kind, VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(qos.history().kind, KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(qos.history().depth, 8);
  EXPECT_EQ(qos.liveliness().kind, AUTOMATIC_LIVELINESS_QOS);
  EXPECT_EQ(qos.liveliness().lease_duration.seconds, 1);
  EXPECT_EQ(qos.data_sharing().kind(), OFF);  // a dead data-sharing reader can block a writer
  EXPECT_EQ(qos.publish_mode().kind, SYNCHRONOUS_PUBLISH_MODE);
}

TEST(QosProfile, ReaderProfilesForLockstepAndRealtime) {
  auto p = lola::bus::test::make_participant(103);
  ShutdownSignal shutdown;
  Reader<StateType> lockstep(*p, topics::kDeviceState, shutdown);
  Reader<StateType> latest(*p, topics::kDeviceState, shutdown, profiles::kStreamLatest);
  EXPECT_EQ(lockstep.dds()->get_qos().reliability().kind, RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(lockstep.dds()->get_qos().deadline().period.nanosec, 5000000u);
  EXPECT_EQ(latest.dds()->get_qos().reliability().kind, BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(latest.dds()->get_qos().history().depth, 1);
  EXPECT_EQ(latest.dds()->get_qos().data_sharing().kind(), OFF);
}

TEST(QosProfile, UserCommandsAreKeptForLateJoiners) {
  auto p = lola::bus::test::make_participant(104);
  Writer<lola_msgs::msg::UserCommandPubSubType> writer(*p, topics::kUserCommand);
  const DataWriterQos qos = writer.dds()->get_qos();
  EXPECT_EQ(qos.history().kind, KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(qos.durability().kind, TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(qos.reliability().kind, RELIABLE_RELIABILITY_QOS);
}

TEST(QosProfile, DefaultParticipantIsUdpOnlyAndTheShmOneHasTheBuiltinTransports) {
  auto udp = lola::bus::test::make_participant(105, "udp", profiles::kParticipant);
  EXPECT_FALSE(udp->dds()->get_qos().transport().use_builtin_transports);
  EXPECT_EQ(udp->dds()->get_qos().transport().user_transports.size(), 1u);
  auto shm = lola::bus::test::make_participant(105, "shm", profiles::kParticipantShm);
  EXPECT_TRUE(shm->dds()->get_qos().transport().use_builtin_transports);
  EXPECT_EQ(shm->dds()->get_qos().transport().user_transports.size(), 0u);
}

TEST(QosProfile, UnknownProfileIsAnErrorNamingIt) {
  auto p = lola::bus::test::make_participant(106);
  try {
    Writer<StateType> writer(*p, topics::kDeviceState, "lola.no_such_profile");
    FAIL() << "created a writer with an unknown profile";
  } catch (const lola::bus::BusError& e) {
    EXPECT_NE(std::string(e.what()).find("lola.no_such_profile"), std::string::npos) << e.what();
  }
  EXPECT_THROW(lola::bus::test::make_participant(106, "x", "lola.no_participant"),
               lola::bus::BusError);
}

TEST(QosProfile, MissingQosFileIsNamed) {
  try {
    lola::bus::load_qos_profiles("/nonexistent/qos.xml");
    FAIL() << "no error";
  } catch (const lola::bus::BusError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/qos.xml"), std::string::npos);
  }
}

TEST(QosProfile, TopicTypeMismatchIsRefused) {
  auto p = lola::bus::test::make_participant(107);
  Writer<StateType> writer(*p, topics::kDeviceState);
  EXPECT_THROW(Writer<lola_msgs::msg::UserCommandPubSubType>(*p, topics::kDeviceState),
               lola::bus::BusError);
}

}  // namespace

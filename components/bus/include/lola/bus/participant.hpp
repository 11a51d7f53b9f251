// One DomainParticipant per process, created from the project's QoS profile file.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "lola/bus/security.hpp"

namespace lola::bus {

/// A bus set-up error (QoS file, profile, entity creation); what() says which.
class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ParticipantOptions {
  int domain_id = 0;                         // DDS domain [0, 232]; one per graph run
  std::string qos_file;                      // the project's QoS XML (config/qos/lola_qos.xml)
  std::string profile = "lola.participant";  // participant profile in qos_file
  std::string name = "lola";                 // participant name, shown by discovery tools
  // RTPS participant id [0, kMaxParticipantId], which picks its unicast ports (SHM and UDP);
  // -1: Fast DDS takes the lowest free one. The launcher gives every process it starts a new
  // id, so that a respawned process never reopens the shared-memory port of the one it
  // replaces (Fast DDS 2.9 loses the data of a process that takes over a dead one's SHM
  // port: eProsima/Fast-DDS#4728).
  int participant_id = -1;
  SecurityFiles security;  // DDS Security material (lola/bus/security.hpp); none: an open participant
};

/// The largest participant id whose unicast ports (7410 + 250 d + 2 id + {0, 1}) stay inside
/// the domain's 250-port range.
constexpr int kMaxParticipantId = 119;

/// Loads `path` into the participant factory once per process (later calls with the same
/// path do nothing; a different path is an error: profiles are process-wide).
void load_qos_profiles(const std::string& path);

/// Domain id from the LOLA_DOMAIN environment variable; -1 if unset. Throws BusError if set
/// but not an integer in [0, 232].
int domain_from_environment();

/// Participant id from the LOLA_PARTICIPANT_ID environment variable (set by the launcher);
/// -1 if unset. Throws BusError if set but not an integer in [0, kMaxParticipantId].
int participant_id_from_environment();

/// A DomainParticipant with one Publisher and one Subscriber, and its topics. Deleting it
/// deletes every entity it contains; destroy the Writers and Readers made from it first.
class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// The topic `name` of the type PubSubType (registered on first use).
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    eprosima::fastdds::dds::TypeSupport type(new PubSubType());
    return topic(name, type);
  }

  eprosima::fastdds::dds::DomainParticipant* dds() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  int domain_id() const { return domain_id_; }

 private:
  eprosima::fastdds::dds::Topic* topic(const std::string& name,
                                       eprosima::fastdds::dds::TypeSupport type);

  int domain_id_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace lola::bus

#include "lola/bus/participant.hpp"

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fstream>

#include "lola/bus/qos_check.hpp"

namespace lola::bus {

using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastdds::dds::DomainParticipantQos;
using eprosima::fastrtps::types::ReturnCode_t;

void load_qos_profiles(const std::string& path) {
  static std::mutex mutex;
  static std::string loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (!loaded.empty()) {
    if (loaded != path)
      throw BusError("QoS profiles already loaded from " + loaded + ", cannot load " + path);
    return;
  }
  if (!std::ifstream(path)) throw BusError(path + ": cannot open the QoS profile file");
  // Never read a DEFAULT_FASTRTPS_PROFILES.xml lying in the working directory.
  setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  check_qos_profile_file(path);  // syntax and required profiles, with the line
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK) {
    const std::string where = locate_qos_rejection(path);
    throw BusError(where.empty()
                       ? path + ": Fast DDS rejected the QoS profile file (see its log above)"
                       : where);
  }
  loaded = path;
}

namespace {

/// The integer in environment variable `name`, in [lo, hi]; -1 if unset or empty.
int integer_from_environment(const char* name, long lo, long hi, const char* what) {
  const char* text = std::getenv(name);
  if (!text || !*text) return -1;
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (*end != '\0' || value < lo || value > hi)
    throw BusError(std::string(name) + "='" + text + "' is not " + what + " in [" +
                   std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(value);
}

}  // namespace

int domain_from_environment() { return integer_from_environment("LOLA_DOMAIN", 0, 232, "a domain id"); }

int participant_id_from_environment() {
  return integer_from_environment("LOLA_PARTICIPANT_ID", 0, kMaxParticipantId, "a participant id");
}

Participant::Participant(const ParticipantOptions& options) : domain_id_(options.domain_id) {
  if (options.domain_id < 0 || options.domain_id > 232)
    throw BusError("domain id " + std::to_string(options.domain_id) + " is not in [0, 232]");
  load_qos_profiles(options.qos_file);
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(options.profile, qos) != ReturnCode_t::RETCODE_OK)
    throw BusError(options.qos_file + ": no participant profile '" + options.profile + "'");
  qos.name(options.name);
  if (options.participant_id > kMaxParticipantId)
    throw BusError("participant id " + std::to_string(options.participant_id) + " is not in [0, " +
                   std::to_string(kMaxParticipantId) + "]");
  if (options.participant_id >= 0) qos.wire_protocol().participant_id = options.participant_id;
  if (options.security.enabled()) apply_security(options.security, qos);  // throws naming a file
  participant_ = factory->create_participant(options.domain_id, qos);
  if (!participant_ && options.security.enabled())
    throw BusError("cannot create a secure participant on domain " +
                   std::to_string(options.domain_id) + " with the certificate " +
                   options.security.identity_certificate + " and the permissions " +
                   options.security.permissions +
                   " (the Fast DDS security error above says which check failed)");
  if (!participant_)
    throw BusError("cannot create a participant on domain " + std::to_string(options.domain_id) +
                   (options.participant_id >= 0
                        ? " with participant id " + std::to_string(options.participant_id)
                        : std::string()));
  publisher_ = participant_->create_publisher(eprosima::fastdds::dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(eprosima::fastdds::dds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw BusError("cannot create the publisher/subscriber");
  }
}

Participant::~Participant() {
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

eprosima::fastdds::dds::Topic* Participant::topic(const std::string& name,
                                                  eprosima::fastdds::dds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = topics_.find(name);
  if (it != topics_.end()) {
    if (it->second->get_type_name() != type.get_type_name())
      throw BusError("topic " + name + " already has type " + it->second->get_type_name());
    return it->second;
  }
  const std::string type_name = type.get_type_name();
  if (!participant_->find_type(type_name).get() &&
      type.register_type(participant_) != ReturnCode_t::RETCODE_OK)
    throw BusError("cannot register type " + type_name);
  auto* topic =
      participant_->create_topic(name, type_name, eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
  if (!topic) throw BusError("cannot create topic " + name + " of type " + type_name);
  topics_.emplace(name, topic);
  return topic;
}

}  // namespace lola::bus

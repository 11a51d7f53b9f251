// Shared set-up of the bus tests: the project's QoS file and one DDS domain per test case
// (ctest runs cases in parallel processes; domains keep them apart).
#pragma once

#include <memory>
#include <string>

#include "lola/bus/participant.hpp"

namespace lola::bus::test {

inline std::unique_ptr<Participant> make_participant(
    int domain, const std::string& name = "test", const std::string& profile = "lola.participant") {
  ParticipantOptions options;
  options.domain_id = domain;
  options.qos_file = LOLA_QOS_FILE;
  options.profile = profile;
  options.name = name;
  return std::make_unique<Participant>(options);
}

}  // namespace lola::bus::test

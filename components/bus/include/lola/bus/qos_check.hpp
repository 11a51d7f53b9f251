// Checks of the QoS profile file that name its line and element: Fast DDS 2.9 only says that
// it rejected a file ("Error parsing ..."), not where.
#pragma once

#include <string>

namespace lola::bus {

/// Before Fast DDS loads `path`: XML syntax (line of the error) and the presence of every
/// profile the topics of topics.hpp use (a missing one would otherwise fail only when the
/// first endpoint is created, with no file named). Throws BusError "FILE:LINE: KEY: problem".
void check_qos_profile_file(const std::string& path);

/// After Fast DDS rejected `path` as a whole: finds the element it rejects by loading each
/// profile alone, then the same profile with one element left out at a time, and returns
/// "FILE:LINE: data_writer 'NAME' > qos > ...: problem". Empty if no single element explains
/// it. Fast DDS's own log is silenced while it searches.
std::string locate_qos_rejection(const std::string& path);

}  // namespace lola::bus

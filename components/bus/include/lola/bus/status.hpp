// Endpoint status counters fed by Fast DDS listener callbacks, and the shutdown signal
// every blocking wait of a node observes.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <mutex>
#include <string>
#include <vector>

namespace lola::bus {

/// Counters of one DataWriter or DataReader. Written by the middleware's listener thread,
/// read by anyone (atomics, no lock).
struct EndpointCounters {
  std::atomic<int32_t> matched{0};  // currently matched remote endpoints
  std::atomic<uint64_t> deadline_missed{
      0};                                 // offered (writer) or requested (reader) deadline misses
  std::atomic<uint64_t> samples_lost{0};  // reader: samples known lost (sequence gaps)
  std::atomic<uint64_t> samples_rejected{0};  // reader: samples refused for lack of resources
  std::atomic<uint64_t> liveliness_lost{
      0};  // reader: a writer went not-alive; writer: own liveliness lost
  std::atomic<uint64_t> incompatible_qos{0};  // endpoints that could not match for QoS
  std::atomic<uint64_t> write_failures{0};    // writer: write() calls the middleware refused
};

/// Name of a QoS policy, e.g. "DEADLINE", for incompatible-QoS logs.
const char* qos_policy_name(eprosima::fastdds::dds::QosPolicyId_t id);

/// Set once, on SIGINT/SIGTERM or by the program; wakes every registered wait.
class ShutdownSignal {
 public:
  void request();
  bool requested() const { return requested_.load(); }
  /// Sleeps up to `timeout`; returns true at once when shutdown is (or gets) requested.
  bool wait_for(std::chrono::nanoseconds timeout);
  /// Guard conditions triggered by request(); a Reader attaches its WaitSet's guard here.
  void attach(eprosima::fastdds::dds::GuardCondition* guard);
  void detach(eprosima::fastdds::dds::GuardCondition* guard);

 private:
  std::atomic<bool> requested_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<eprosima::fastdds::dds::GuardCondition*> guards_;
};

}  // namespace lola::bus

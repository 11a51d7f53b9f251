#include "lola/bus/status.hpp"

#include <algorithm>

namespace lola::bus {

using namespace eprosima::fastdds::dds;

const char* qos_policy_name(QosPolicyId_t id) {
  switch (id) {
    case DURABILITY_QOS_POLICY_ID:
      return "DURABILITY";
    case DEADLINE_QOS_POLICY_ID:
      return "DEADLINE";
    case LATENCYBUDGET_QOS_POLICY_ID:
      return "LATENCY_BUDGET";
    case OWNERSHIP_QOS_POLICY_ID:
      return "OWNERSHIP";
    case LIVELINESS_QOS_POLICY_ID:
      return "LIVELINESS";
    case RELIABILITY_QOS_POLICY_ID:
      return "RELIABILITY";
    case DESTINATIONORDER_QOS_POLICY_ID:
      return "DESTINATION_ORDER";
    case HISTORY_QOS_POLICY_ID:
      return "HISTORY";
    case RESOURCELIMITS_QOS_POLICY_ID:
      return "RESOURCE_LIMITS";
    case PRESENTATION_QOS_POLICY_ID:
      return "PRESENTATION";
    case PARTITION_QOS_POLICY_ID:
      return "PARTITION";
    case DATAREPRESENTATION_QOS_POLICY_ID:
      return "DATA_REPRESENTATION";
    case TYPECONSISTENCYENFORCEMENT_QOS_POLICY_ID:
      return "TYPE_CONSISTENCY_ENFORCEMENT";
    case DISABLEPOSITIVEACKS_QOS_POLICY_ID:
      return "DISABLE_POSITIVE_ACKS";
    default:
      return "UNKNOWN_POLICY";
  }
}

void ShutdownSignal::request() {
  std::lock_guard<std::mutex> lock(mutex_);
  requested_.store(true);
  for (GuardCondition* guard : guards_)
    guard->set_trigger_value(true);
  cv_.notify_all();
}

bool ShutdownSignal::wait_for(std::chrono::nanoseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, timeout, [this] { return requested_.load(); });
}

void ShutdownSignal::attach(GuardCondition* guard) {
  std::lock_guard<std::mutex> lock(mutex_);
  guards_.push_back(guard);
  if (requested_) guard->set_trigger_value(true);
}

void ShutdownSignal::detach(GuardCondition* guard) {
  std::lock_guard<std::mutex> lock(mutex_);
  guards_.erase(std::remove(guards_.begin(), guards_.end(), guard), guards_.end());
}

}  // namespace lola::bus

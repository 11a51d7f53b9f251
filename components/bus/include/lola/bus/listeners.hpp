// Listeners that turn Fast DDS status callbacks into EndpointCounters and log lines.
#pragma once

#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <string>

#include "lola/bus/status.hpp"

namespace lola::bus {

class CountingWriterListener : public eprosima::fastdds::dds::DataWriterListener {
 public:
  CountingWriterListener(std::string topic, EndpointCounters& counters)
      : topic_(std::move(topic)), counters_(counters) {}
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override;
  void on_offered_deadline_missed(
      eprosima::fastdds::dds::DataWriter*,
      const eprosima::fastdds::dds::OfferedDeadlineMissedStatus& s) override;
  void on_offered_incompatible_qos(
      eprosima::fastdds::dds::DataWriter*,
      const eprosima::fastdds::dds::OfferedIncompatibleQosStatus& s) override;
  void on_liveliness_lost(eprosima::fastdds::dds::DataWriter*,
                          const eprosima::fastdds::dds::LivelinessLostStatus& s) override;
  /// The statuses these callbacks handle.
  static eprosima::fastdds::dds::StatusMask mask();

 private:
  std::string topic_;
  EndpointCounters& counters_;
};

/// Handles every reader status except DATA_AVAILABLE, which the Reader's WaitSet waits on.
class CountingReaderListener : public eprosima::fastdds::dds::DataReaderListener {
 public:
  CountingReaderListener(std::string topic, EndpointCounters& counters)
      : topic_(std::move(topic)), counters_(counters) {}
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override;
  void on_requested_deadline_missed(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& s) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& s) override;
  void on_sample_lost(eprosima::fastdds::dds::DataReader*,
                      const eprosima::fastdds::dds::SampleLostStatus& s) override;
  void on_sample_rejected(eprosima::fastdds::dds::DataReader*,
                          const eprosima::fastdds::dds::SampleRejectedStatus& s) override;
  void on_requested_incompatible_qos(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& s) override;
  static eprosima::fastdds::dds::StatusMask mask();

 private:
  std::string topic_;
  EndpointCounters& counters_;
};

}  // namespace lola::bus

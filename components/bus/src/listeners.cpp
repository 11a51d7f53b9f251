#include "lola/bus/listeners.hpp"

#include "lola/bus/log.hpp"

namespace lola::bus {

using namespace eprosima::fastdds::dds;

void CountingWriterListener::on_publication_matched(DataWriter*,
                                                    const PublicationMatchedStatus& s) {
  counters_.matched.store(s.current_count);
  log::debug("writer ", topic_, ": matched readers ", s.current_count);
}

void CountingWriterListener::on_offered_deadline_missed(DataWriter*,
                                                        const OfferedDeadlineMissedStatus& s) {
  counters_.deadline_missed.fetch_add(static_cast<uint64_t>(s.total_count_change));
}

void CountingWriterListener::on_offered_incompatible_qos(DataWriter*,
                                                         const OfferedIncompatibleQosStatus& s) {
  counters_.incompatible_qos.fetch_add(static_cast<uint64_t>(s.total_count_change));
  log::warn("writer ", topic_, ": a reader requested incompatible QoS (",
            qos_policy_name(s.last_policy_id), ")");
}

void CountingWriterListener::on_liveliness_lost(DataWriter*, const LivelinessLostStatus& s) {
  counters_.liveliness_lost.fetch_add(static_cast<uint64_t>(s.total_count_change));
}

StatusMask CountingWriterListener::mask() {
  return StatusMask::publication_matched()
         << StatusMask::offered_deadline_missed() << StatusMask::offered_incompatible_qos()
         << StatusMask::liveliness_lost();
}

void CountingReaderListener::on_subscription_matched(DataReader*,
                                                     const SubscriptionMatchedStatus& s) {
  counters_.matched.store(s.current_count);
  log::debug("reader ", topic_, ": matched writers ", s.current_count);
}

void CountingReaderListener::on_requested_deadline_missed(DataReader*,
                                                          const RequestedDeadlineMissedStatus& s) {
  counters_.deadline_missed.fetch_add(static_cast<uint64_t>(s.total_count_change));
}

void CountingReaderListener::on_liveliness_changed(DataReader*, const LivelinessChangedStatus& s) {
  if (s.not_alive_count_change > 0 || s.alive_count_change < 0) {
    counters_.liveliness_lost.fetch_add(1);
    log::info("reader ", topic_, ": a writer lost liveliness (alive ", s.alive_count, ")");
  }
}

void CountingReaderListener::on_sample_lost(DataReader*, const SampleLostStatus& s) {
  counters_.samples_lost.fetch_add(static_cast<uint64_t>(s.total_count_change));
}

void CountingReaderListener::on_sample_rejected(DataReader*, const SampleRejectedStatus& s) {
  counters_.samples_rejected.fetch_add(static_cast<uint64_t>(s.total_count_change));
}

void CountingReaderListener::on_requested_incompatible_qos(
    DataReader*, const RequestedIncompatibleQosStatus& s) {
  counters_.incompatible_qos.fetch_add(static_cast<uint64_t>(s.total_count_change));
  log::warn("reader ", topic_, ": a writer offers incompatible QoS (",
            qos_policy_name(s.last_policy_id), ")");
}

StatusMask CountingReaderListener::mask() {
  return StatusMask::subscription_matched()
         << StatusMask::requested_deadline_missed() << StatusMask::liveliness_changed()
         << StatusMask::sample_lost() << StatusMask::sample_rejected()
         << StatusMask::requested_incompatible_qos();
}

}  // namespace lola::bus

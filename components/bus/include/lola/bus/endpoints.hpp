// Typed DataWriter / DataReader wrappers over the project's QoS profiles.
//
//   Writer<lola_msgs::msg::DeviceStatePubSubType> out(participant, topics::kDeviceState);
//   Reader<lola_msgs::msg::JointCommandPubSubType> in(participant, topics::kDeviceCommand,
//   shutdown); out.publish(state); if (in.wait_for_tick(k, 5ms, command) == WaitResult::kSample)
//   ...
//
// Both count their statuses (EndpointCounters) for the node's Health report. A Reader is
// used from one thread (the component's loop); its counters may be read from any thread.
// Fixed-size messages are taken into preallocated samples: no allocation per sample.
#pragma once

#include <chrono>
#include <cstdint>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <functional>
#include <string>

#include "lola/bus/listeners.hpp"
#include "lola/bus/participant.hpp"
#include "lola/bus/status.hpp"
#include "lola/bus/topics.hpp"

namespace lola::bus {

enum class WaitResult { kSample, kTimeout, kShutdown };

/// Polls `done` every 5 ms until it holds, the timeout passes or shutdown is requested.
template <class Predicate>
bool wait_until(Predicate done, std::chrono::nanoseconds timeout, ShutdownSignal& shutdown) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    if (shutdown.wait_for(std::chrono::milliseconds(5))) return false;
  }
  return true;
}

/// A DataReader on `topic` with `profile` (default: the topic's reader profile); throws
/// BusError naming the topic and profile if Fast DDS refuses it.
template <class PubSubType>
eprosima::fastdds::dds::DataReader* create_reader(
    Participant& participant, const TopicSpec& topic, const char* profile,
    eprosima::fastdds::dds::DataReaderListener* listener,
    const eprosima::fastdds::dds::StatusMask& mask) {
  auto* dds_topic = participant.topic<PubSubType>(topic.name);
  const std::string profile_name = profile ? profile : topic.reader_profile;
  auto* reader = participant.subscriber()->create_datareader_with_profile(dds_topic, profile_name,
                                                                          listener, mask);
  if (!reader)
    throw BusError("cannot create a reader on " + std::string(topic.name) + " with profile '" +
                   profile_name + "' (unknown profile, inconsistent QoS, or DDS Security's access control denies it)");
  return reader;
}

template <class PubSubType>
class Writer {
 public:
  using Message = typename PubSubType::type;

  /// `profile` overrides the topic's default writer profile.
  Writer(Participant& participant, const TopicSpec& topic, const char* profile = nullptr)
      : participant_(participant), listener_(topic.name, counters_) {
    auto* dds_topic = participant.topic<PubSubType>(topic.name);
    const std::string profile_name = profile ? profile : topic.writer_profile;
    writer_ = participant.publisher()->create_datawriter_with_profile(
        dds_topic, profile_name, &listener_, CountingWriterListener::mask());
    if (!writer_)
      throw BusError("cannot create a writer on " + std::string(topic.name) + " with profile '" +
                     profile_name + "' (unknown profile, inconsistent QoS, or DDS Security's access control denies it)");
  }
  ~Writer() { participant_.publisher()->delete_datawriter(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Sends `message`; false (and counted) if the middleware refused it.
  bool publish(const Message& message) {
    if (writer_->write(const_cast<Message*>(&message))) return true;  // write() does not modify
    counters_.write_failures.fetch_add(1);
    return false;
  }

  const EndpointCounters& counters() const { return counters_; }
  int matched() const { return counters_.matched.load(); }
  eprosima::fastdds::dds::DataWriter* dds() const { return writer_; }

 private:
  Participant& participant_;
  EndpointCounters counters_;
  CountingWriterListener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

template <class PubSubType>
class Reader {
 public:
  using Message = typename PubSubType::type;

  /// `profile` overrides the topic's default reader profile (e.g. profiles::kStreamLatest).
  Reader(Participant& participant, const TopicSpec& topic, ShutdownSignal& shutdown,
         const char* profile = nullptr)
      : participant_(participant), shutdown_(shutdown), listener_(topic.name, counters_) {
    reader_ = create_reader<PubSubType>(participant, topic, profile, &listener_,
                                        CountingReaderListener::mask());
    reader_->get_statuscondition().set_enabled_statuses(
        eprosima::fastdds::dds::StatusMask::data_available());
    waitset_.attach_condition(reader_->get_statuscondition());
    waitset_.attach_condition(shutdown_guard_);
    shutdown_.attach(&shutdown_guard_);
  }
  ~Reader() {
    shutdown_.detach(&shutdown_guard_);
    waitset_.detach_condition(shutdown_guard_);
    waitset_.detach_condition(reader_->get_statuscondition());
    participant_.subscriber()->delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Takes the oldest waiting sample into `out`; false if none is waiting.
  bool take_one(Message& out) {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&scratch_, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;  // a dispose/unregister notification, no data
      newest_ = scratch_;
      have_newest_ = true;
      out = scratch_;
      return true;
    }
    return false;
  }

  /// Takes every waiting sample, calling f(const Message&) for each in arrival order.
  template <class F>
  std::size_t take_each(F&& f) {
    std::size_t taken = 0;
    while (take_one(sample_)) {
      ++taken;
      f(static_cast<const Message&>(sample_));
    }
    return taken;
  }

  /// Takes what is waiting and copies the newest sample ever received; false if none yet.
  bool latest(Message& out) {
    take_each([](const Message&) {});
    if (have_newest_) out = newest_;
    return have_newest_;
  }

  /// Waits until a sample with tick >= `tick` arrives (or already has), copying the first
  /// such sample into `out`. Older samples taken meanwhile are dropped; later ones stay
  /// waiting for the next call.
  WaitResult wait_for_tick(uint64_t tick, std::chrono::nanoseconds timeout, Message& out) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    if (have_newest_ && newest_.tick() >= tick) {
      out = newest_;
      return WaitResult::kSample;
    }
    for (;;) {
      while (take_one(out)) {
        if (out.tick() >= tick) return WaitResult::kSample;
      }
      const WaitResult r = wait(deadline - std::chrono::steady_clock::now());
      if (r != WaitResult::kSample) return r;
    }
  }

  /// Blocks until data is waiting (not taken), the timeout passes or shutdown.
  WaitResult wait(std::chrono::nanoseconds timeout) {
    if (shutdown_.requested()) return WaitResult::kShutdown;
    if (timeout <= std::chrono::nanoseconds::zero()) return WaitResult::kTimeout;
    const auto ns = timeout.count();
    eprosima::fastdds::dds::ConditionSeq active;
    const auto rc = waitset_.wait(
        active, eprosima::fastrtps::Duration_t(static_cast<int32_t>(ns / 1000000000),
                                               static_cast<uint32_t>(ns % 1000000000)));
    if (shutdown_.requested()) return WaitResult::kShutdown;
    return rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK ? WaitResult::kSample
                                                                     : WaitResult::kTimeout;
  }

  const EndpointCounters& counters() const { return counters_; }
  int matched() const { return counters_.matched.load(); }
  eprosima::fastdds::dds::DataReader* dds() const { return reader_; }

 private:
  Participant& participant_;
  ShutdownSignal& shutdown_;
  EndpointCounters counters_;
  CountingReaderListener listener_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  eprosima::fastdds::dds::WaitSet waitset_;
  eprosima::fastdds::dds::GuardCondition shutdown_guard_;
  Message scratch_{};  // take_next_sample() writes here
  Message sample_{};   // what take_each() hands out
  Message newest_{};
  bool have_newest_ = false;
};

/// A reader that hands every sample to a callback on the middleware's receive thread: one
/// thread wake-up less than Reader's WaitSet, for forwarding paths where latency is all
/// (an echo, a relay). The callback must be short and must not block.
template <class PubSubType>
class CallbackReader {
 public:
  using Message = typename PubSubType::type;
  using Callback = std::function<void(const Message&)>;

  CallbackReader(Participant& participant, const TopicSpec& topic, Callback callback,
                 const char* profile = nullptr)
      : participant_(participant), listener_(topic.name, counters_, std::move(callback)) {
    reader_ = create_reader<PubSubType>(
        participant, topic, profile, &listener_,
        CountingReaderListener::mask() << eprosima::fastdds::dds::StatusMask::data_available());
  }
  ~CallbackReader() { participant_.subscriber()->delete_datareader(reader_); }
  CallbackReader(const CallbackReader&) = delete;
  CallbackReader& operator=(const CallbackReader&) = delete;

  const EndpointCounters& counters() const { return counters_; }
  int matched() const { return counters_.matched.load(); }
  /// Inside the callback: when the writer wrote the sample being delivered (its DDS source
  /// timestamp, CLOCK_REALTIME) [ns]. A latency from another process's write to now.
  int64_t source_timestamp_ns() const { return listener_.source_ns(); }

 private:
  class Listener : public CountingReaderListener {
   public:
    Listener(std::string topic, EndpointCounters& counters, Callback callback)
        : CountingReaderListener(std::move(topic), counters), callback_(std::move(callback)) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      eprosima::fastdds::dds::SampleInfo info;
      while (reader->take_next_sample(&scratch_, &info) ==
             eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        source_ns_ = info.source_timestamp.to_ns();
        callback_(scratch_);
      }
    }
    int64_t source_ns() const { return source_ns_; }

   private:
    Callback callback_;
    Message scratch_{};    // only the middleware's receive thread touches it
    int64_t source_ns_ = 0;  // of the sample in the callback
  };

  Participant& participant_;
  EndpointCounters counters_;
  Listener listener_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace lola::bus

// A small UDP endpoint for the robot link (library lola_hardware_udp): one non-blocking IPv4
// socket bound to a configured address and port, sending to one configured peer, with a fault
// injector on the send side for tests (drop, delay, duplicate, reorder, corrupt; seeded, so a
// run is repeatable). No allocation per datagram: delayed and held datagrams live in a fixed
// ring of kMaxDatagram-byte slots allocated by open().
//
//   UdpEndpoint link;
//   link.open(parse_udp_address("127.0.0.1:47801"), parse_udp_address("127.0.0.1:47800"));
//   link.send(bytes, n);
//   if (link.wait_readable(1ms)) while ((got = link.receive(buf, sizeof buf, &foreign)) >= 0) ...
//
// Not thread-safe: one owner.
#pragma once

#include <netinet/in.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "lola/config/config.hpp"

namespace lola::hardware_protocol {

struct UdpAddress {
  std::string host = "127.0.0.1";  // dotted IPv4 address, or "localhost"
  uint16_t port = 0;               // 0: any free port (bind only)
};

/// "HOST:PORT" or "udp://HOST:PORT". Throws std::invalid_argument naming the text.
UdpAddress parse_udp_address(const std::string& text);
std::string to_string(const UdpAddress& address);

/// Faults the endpoint injects into what it sends (tests only; all 0: a plain socket).
struct UdpFaultConfig {
  double drop = 0.0;       // fraction of datagrams not sent at all [0, 1]
  double duplicate = 0.0;  // fraction sent twice [0, 1]
  double reorder = 0.0;    // fraction held back and sent after the next one [0, 1]
  double corrupt = 0.0;    // fraction with one random bit flipped [0, 1]
  double delay_ms = 0.0;   // every datagram sent this much later [ms]
  double reorder_hold_ms = 2.0;  // a held datagram goes out after this at the latest [ms]
  uint64_t seed = 1;             // of the fault draws
  bool any() const {
    return drop > 0 || duplicate > 0 || reorder > 0 || corrupt > 0 || delay_ms > 0;
  }
  template <class V>
  void visit(V& v) {
    v.field("drop", drop, "fraction of frames dropped", config::Range{0.0, 1.0});
    v.field("duplicate", duplicate, "fraction sent twice", config::Range{0.0, 1.0});
    v.field("reorder", reorder, "fraction sent after the next one", config::Range{0.0, 1.0});
    v.field("corrupt", corrupt, "fraction with one bit flipped", config::Range{0.0, 1.0});
    v.field("delay_ms", delay_ms, "added delay [ms]", config::Range{0.0, 1000.0});
    v.field("reorder_hold_ms", reorder_hold_ms, "longest hold of a reordered frame [ms]",
            config::Range{0.0, 1000.0});
    v.field("seed", seed, "of the fault draws");
  }
};

struct UdpCounters {
  uint64_t sent = 0;          // datagrams handed to the kernel (duplicates included)
  uint64_t send_errors = 0;   // sendto() failed (e.g. no buffer space)
  uint64_t received = 0;      // datagrams read
  uint64_t foreign = 0;       // ...of them from another address than the peer
  uint64_t truncated = 0;     // ...of them larger than the caller's buffer
  uint64_t dropped = 0;       // injected
  uint64_t duplicated = 0;    // injected
  uint64_t reordered = 0;     // injected
  uint64_t corrupted = 0;     // injected
  uint64_t delayed = 0;       // injected (delay_ms > 0)
  uint64_t queue_full = 0;    // the delay ring was full: sent without the delay
};

class UdpEndpoint {
 public:
  static constexpr std::size_t kMaxDatagram = 1472;  // UDP payload in one Ethernet frame
  static constexpr int kQueueSlots = 512;            // delayed datagrams in flight at most

  UdpEndpoint() = default;
  ~UdpEndpoint();
  UdpEndpoint(const UdpEndpoint&) = delete;
  UdpEndpoint& operator=(const UdpEndpoint&) = delete;

  /// Binds `local` and sends to `peer`. Throws std::runtime_error naming the address.
  void open(const UdpAddress& local, const UdpAddress& peer, const UdpFaultConfig& faults = {});
  void set_peer(const UdpAddress& peer);
  void close();
  bool is_open() const { return fd_ >= 0; }

  /// Sends one datagram (at most kMaxDatagram bytes) through the fault injector; false if it
  /// is too large or sendto() failed.
  bool send(const uint8_t* data, std::size_t size);
  /// The next datagram without blocking: its size, or -1 if none is there. `foreign`: its
  /// source is not the peer. A datagram larger than `capacity` is cut (its full size is
  /// returned, so the decoder rejects it as wrong_length).
  long receive(uint8_t* buffer, std::size_t capacity, bool* foreign);
  /// Waits until a datagram can be read or `timeout` passed, sending delayed datagrams as
  /// they fall due. True if one can be read.
  bool wait_readable(std::chrono::nanoseconds timeout);
  /// Sends the delayed and held datagrams that are due.
  void flush_due();

  uint16_t local_port() const { return local_port_; }
  const UdpCounters& counters() const { return counters_; }
  int fd() const { return fd_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Slot {
    Clock::time_point due;
    std::size_t size = 0;
  };
  bool transmit(const uint8_t* data, std::size_t size);  // the delay stage
  bool emit(const uint8_t* data, std::size_t size);      // sendto()
  uint8_t* slot_data(int i) { return &storage_[static_cast<std::size_t>(i) * kMaxDatagram]; }
  bool draw(double p) { return p > 0.0 && uniform_(rng_) < p; }
  Clock::time_point next_due() const;

  int fd_ = -1;
  uint16_t local_port_ = 0;
  sockaddr_in peer_{};
  UdpFaultConfig faults_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  UdpCounters counters_;
  std::vector<uint8_t> storage_;  // kQueueSlots + 2 slots: the delay ring, held, scratch
  std::vector<Slot> queue_;       // the delay ring
  int head_ = 0, count_ = 0;
  bool held_ = false;  // slot kQueueSlots holds a datagram for reordering
  Slot held_slot_;
};

}  // namespace lola::hardware_protocol

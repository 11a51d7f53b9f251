#include "lola/hardware_protocol/udp_endpoint.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace lola::hardware_protocol {
namespace {

sockaddr_in to_sockaddr(const UdpAddress& a) {
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_port = htons(a.port);
  const std::string host = a.host == "localhost" ? "127.0.0.1" : a.host;
  if (inet_pton(AF_INET, host.c_str(), &s.sin_addr) != 1)
    throw std::invalid_argument("not an IPv4 address: '" + a.host + "'");
  return s;
}

}  // namespace

UdpAddress parse_udp_address(const std::string& text) {
  std::string rest = text;
  if (rest.rfind("udp://", 0) == 0) rest = rest.substr(6);
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == rest.size())
    throw std::invalid_argument("expected HOST:PORT or udp://HOST:PORT, got '" + text + "'");
  UdpAddress a;
  a.host = rest.substr(0, colon);
  const std::string port = rest.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (*end != '\0' || p < 0 || p > 65535)
    throw std::invalid_argument("bad port in '" + text + "'");
  a.port = static_cast<uint16_t>(p);
  (void)to_sockaddr(a);  // checks the host
  return a;
}

std::string to_string(const UdpAddress& address) {
  return address.host + ":" + std::to_string(address.port);
}

UdpEndpoint::~UdpEndpoint() { close(); }

void UdpEndpoint::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void UdpEndpoint::open(const UdpAddress& local, const UdpAddress& peer,
                       const UdpFaultConfig& faults) {
  close();
  const sockaddr_in bind_address = to_sockaddr(local);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("socket(): ") + std::strerror(errno));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&bind_address), sizeof bind_address) != 0) {
    const int e = errno;
    close();
    throw std::runtime_error("cannot bind UDP " + to_string(local) + ": " + std::strerror(e));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  local_port_ = ntohs(bound.sin_port);
  set_peer(peer);
  faults_ = faults;
  rng_.seed(faults.seed);
  storage_.assign(static_cast<std::size_t>(kQueueSlots + 2) * kMaxDatagram, 0);
  queue_.assign(kQueueSlots, Slot{});
  head_ = count_ = 0;
  held_ = false;
  counters_ = {};
}

void UdpEndpoint::set_peer(const UdpAddress& peer) { peer_ = to_sockaddr(peer); }

bool UdpEndpoint::emit(const uint8_t* data, std::size_t size) {
  const ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&peer_),
                             sizeof peer_);
  if (n != static_cast<ssize_t>(size)) {
    ++counters_.send_errors;
    return false;
  }
  ++counters_.sent;
  return true;
}

bool UdpEndpoint::transmit(const uint8_t* data, std::size_t size) {
  if (faults_.delay_ms <= 0.0) return emit(data, size);
  if (count_ == kQueueSlots) {
    ++counters_.queue_full;
    return emit(data, size);
  }
  const int i = (head_ + count_) % kQueueSlots;
  std::memcpy(slot_data(i), data, size);
  queue_[static_cast<std::size_t>(i)].size = size;
  queue_[static_cast<std::size_t>(i)].due =
      Clock::now() + std::chrono::nanoseconds(static_cast<int64_t>(faults_.delay_ms * 1e6));
  ++count_;
  ++counters_.delayed;
  return true;
}

bool UdpEndpoint::send(const uint8_t* data, std::size_t size) {
  if (fd_ < 0 || size > kMaxDatagram) return false;
  if (!faults_.any()) return emit(data, size);
  flush_due();
  if (draw(faults_.drop)) {
    ++counters_.dropped;
    return true;
  }
  const uint8_t* out = data;
  if (draw(faults_.corrupt) && size > 0) {
    uint8_t* scratch = slot_data(kQueueSlots + 1);
    std::memcpy(scratch, data, size);
    const auto bit = static_cast<std::size_t>(uniform_(rng_) * static_cast<double>(size * 8));
    scratch[std::min(bit / 8, size - 1)] ^= static_cast<uint8_t>(1u << (bit % 8));
    out = scratch;
    ++counters_.corrupted;
  }
  const bool twice = draw(faults_.duplicate);
  if (!held_ && draw(faults_.reorder)) {  // goes out after the next one
    std::memcpy(slot_data(kQueueSlots), out, size);
    held_slot_.size = size;
    held_slot_.due = Clock::now() + std::chrono::nanoseconds(
                                        static_cast<int64_t>(faults_.reorder_hold_ms * 1e6));
    held_ = true;
    ++counters_.reordered;
    if (twice) ++counters_.duplicated;  // the copy goes now, the held one after the next
    return twice ? transmit(out, size) : true;
  }
  bool ok = transmit(out, size);
  if (twice) {
    ++counters_.duplicated;
    ok = transmit(out, size) && ok;
  }
  if (held_) {
    held_ = false;
    ok = transmit(slot_data(kQueueSlots), held_slot_.size) && ok;
  }
  return ok;
}

void UdpEndpoint::flush_due() {
  if (fd_ < 0) return;
  const Clock::time_point now = Clock::now();
  if (held_ && held_slot_.due <= now) {
    held_ = false;
    transmit(slot_data(kQueueSlots), held_slot_.size);
  }
  while (count_ > 0 && queue_[static_cast<std::size_t>(head_)].due <= now) {
    emit(slot_data(head_), queue_[static_cast<std::size_t>(head_)].size);
    head_ = (head_ + 1) % kQueueSlots;
    --count_;
  }
}

UdpEndpoint::Clock::time_point UdpEndpoint::next_due() const {
  Clock::time_point t = Clock::time_point::max();
  if (held_) t = held_slot_.due;
  if (count_ > 0) t = std::min(t, queue_[static_cast<std::size_t>(head_)].due);
  return t;
}

long UdpEndpoint::receive(uint8_t* buffer, std::size_t capacity, bool* foreign) {
  if (fd_ < 0) return -1;
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, buffer, capacity, MSG_TRUNC,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      if (errno == EINTR || errno == ECONNREFUSED) continue;  // ICMP of an earlier send
      return -1;                                              // EAGAIN: nothing there
    }
    ++counters_.received;
    if (static_cast<std::size_t>(n) > capacity) ++counters_.truncated;
    const bool other = from.sin_addr.s_addr != peer_.sin_addr.s_addr ||
                       from.sin_port != peer_.sin_port;
    if (other) ++counters_.foreign;
    if (foreign) *foreign = other;
    return static_cast<long>(n);
  }
}

bool UdpEndpoint::wait_readable(std::chrono::nanoseconds timeout) {
  if (fd_ < 0) return false;
  const Clock::time_point end = Clock::now() + timeout;
  for (;;) {
    flush_due();
    const Clock::time_point now = Clock::now();
    const Clock::time_point until = std::min(end, next_due());
    const auto wait = std::chrono::duration_cast<std::chrono::microseconds>(until - now);
    pollfd p{fd_, POLLIN, 0};
    struct timespec ts {};
    const int64_t us = std::max<int64_t>(0, wait.count());
    ts.tv_sec = static_cast<time_t>(us / 1000000);
    ts.tv_nsec = static_cast<long>((us % 1000000) * 1000);
    const int r = ::ppoll(&p, 1, &ts, nullptr);
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) return false;
    if (Clock::now() >= end) {
      flush_due();
      return false;
    }
  }
}

}  // namespace lola::hardware_protocol

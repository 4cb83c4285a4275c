// The rig of the Go1 backend tests that run a backend over real UDP (tests/cpp/test_go1_backends.cpp):
// a private network namespace for the test process (its only interface loopback, so no datagram
// can leave it and no other test can hear it: docs/design.md §8), and the robot's side of the link,
// a Go1UdpLink bound where the backend sends, which the test drives tick by tick with the real wire
// codec: a state out, the backend's read and write, the command it sent in.
#pragma once

#include <gtest/gtest.h>

#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "backends/go1/go1_udp_link.hpp"
#include "backends/go1/go1_wire.hpp"

namespace quadctl {
namespace test {

// Moves this process into a new network namespace whose loopback is up (once; later calls return
// the first result): "" on success, else why not. As root with unshare(CLONE_NEWNET); otherwise in
// a new user namespace too, where the kernel allows it (as quadctl.netns does with unshare -rn).
// Call it before any thread is started (a user namespace needs a single-threaded caller); threads
// started afterwards are in the namespace as well.
inline std::string enter_private_network() {
  static const std::string why = [] {
    const int flags = ::geteuid() == 0 ? CLONE_NEWNET : CLONE_NEWUSER | CLONE_NEWNET;
    if (::unshare(flags) != 0) return std::string("unshare: ") + std::strerror(errno);
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) return std::string("socket: ") + std::strerror(errno);
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
    std::string err;
    if (::ioctl(fd, SIOCGIFFLAGS, &ifr) != 0) err = std::string("SIOCGIFFLAGS lo: ") + std::strerror(errno);
    ifr.ifr_flags |= IFF_UP;
    if (err.empty() && ::ioctl(fd, SIOCSIFFLAGS, &ifr) != 0)
      err = std::string("SIOCSIFFLAGS lo up: ") + std::strerror(errno);
    ::close(fd);
    ::setenv("QUADCTL_TEST", "1", 1);  // the backends refuse any robot address but loopback
    return err;
  }();
  return why;
}

// The robot's end of the link: bound to 127.0.0.1:robot_port, connected to the backend's
// local_port (only its datagrams are received).
class RobotPeer {
 public:
  RobotPeer(int robot_port, int backend_port) { opened_ = link_.open("127.0.0.1", backend_port, robot_port); }
  bool ok() const { return opened_; }
  const char* error() const { return link_.error(); }

  void send(const uint8_t* bytes, std::size_t n) { EXPECT_TRUE(link_.send(bytes, n)) << link_.error(); }
  void send_low(const Go1LowState& s) {
    std::array<uint8_t, kLowStateLength> b{};
    encode_low_state(s, b.data());
    send(b.data(), b.size());
  }
  void send_high(const Go1HighState& s) {
    std::array<uint8_t, kHighStateLength> b{};
    encode_high_state(s, b.data());
    send(b.data(), b.size());
  }

  // The number of datagrams queued, dropped; the last one's bytes in `last` (when any).
  int drain(std::array<uint8_t, 2048>* last = nullptr, long* last_size = nullptr) {
    int n = 0;
    std::array<uint8_t, 2048> buf{};
    for (;;) {
      double arrival = 0.0;
      const long size = link_.receive(buf.data(), buf.size(), &arrival);
      if (size <= 0) break;
      ++n;
      if (last) *last = buf;
      if (last_size) *last_size = size;
    }
    return n;
  }
  // The newest command the backend sent since the last call (waiting up to `timeout` s for one).
  template <class Cmd, class Decode>
  bool newest(Cmd& cmd, Decode decode, double timeout = 10.0) {
    std::array<uint8_t, 2048> buf{};
    long size = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (drain(&buf, &size) == 0) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return decode(buf.data(), static_cast<std::size_t>(size), cmd) == WireStatus::Ok;
  }
  bool newest_low(Go1LowCmd& cmd, double timeout = 10.0) {
    return newest(
        cmd, [](const uint8_t* d, std::size_t n, Go1LowCmd& c) { return decode_low_cmd(d, n, c); }, timeout);
  }
  bool newest_high(Go1HighCmd& cmd, double timeout = 10.0) {
    return newest(
        cmd, [](const uint8_t* d, std::size_t n, Go1HighCmd& c) { return decode_high_cmd(d, n, c); },
        timeout);
  }

 private:
  LinkHealth stats_;
  Go1UdpLink link_{stats_};
  bool opened_ = false;
};

// Calls read(state) until it returns Ok (a new state arrived; loopback delivers at once, but the
// bound is generous for a loaded machine): false after `timeout` s.
template <class Backend, class State>
bool read_new(Backend& b, State& s, double timeout = 10.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (b.read(s) != BackendStatus::Ok) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return true;
}

}  // namespace test
}  // namespace quadctl

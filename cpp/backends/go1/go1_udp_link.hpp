// The UDP link to a Go1 board, one piece of code for the low-level (LowCmd / LowState) and the
// high-level (HighCmd / HighState) backends:
//   open()      checks the robot's IPv4 address (refused unless loopback when QUADCTL_TEST or CI
//               is set: these machines never talk to a robot), opens a non-blocking socket with
//               kernel receive times (SO_TIMESTAMPNS), binds local_port (on loopback when the
//               robot is there, as against the emulator; the SDK binds any address) and connects
//               it to the robot: send() goes to the robot, only its datagrams are received.
//   send()      one datagram, counted in LinkHealth (sent, send_errors).
//   receive()   one queued datagram and its kernel arrival time, counted (datagrams); an earlier
//               send refused by a closed port counts as a send error.
//   note_latency()  arrival - the last send into the latency statistics.
// Per tick calls never allocate, lock or block. The counters live in the backend's LinkHealth.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "robot/robot_io.hpp"  // LinkHealth

namespace quadctl {

// Whether `ip` is a loopback address (127.0.0.0/8); false when not an IPv4 address.
bool is_loopback_ipv4(const std::string& ip);
// Whether QUADCTL_TEST or CI is set (non-empty): then only loopback robot addresses are accepted.
bool test_environment();

class Go1UdpLink {
 public:
  explicit Go1UdpLink(LinkHealth& stats) : stats_(stats) {}
  ~Go1UdpLink();
  Go1UdpLink(const Go1UdpLink&) = delete;
  Go1UdpLink& operator=(const Go1UdpLink&) = delete;

  // false with the reason in error().
  bool open(const std::string& robot_ip, int robot_port, int local_port);
  bool is_open() const { return fd_ >= 0; }
  void close();
  // false only on a fatal socket error (reason in error()); a datagram not sent is counted.
  bool send(const uint8_t* data, std::size_t size);
  // The size of the datagram written into buf, 0 when none is queued, -1 on a socket error
  // (reason in error()). *arrival: its kernel receive time (CLOCK_REALTIME) [s], 0 if unknown.
  long receive(uint8_t* buf, std::size_t capacity, double* arrival);
  // arrival - the last send, when both are known and the difference is plausible (0 to 1 s).
  void note_latency(double arrival);
  const char* error() const { return error_; }

 private:
  LinkHealth& stats_;
  int fd_ = -1;
  double last_send_time_ = 0.0;  // CLOCK_REALTIME, as the kernel's receive times
  char error_[200] = "";
};

}  // namespace quadctl

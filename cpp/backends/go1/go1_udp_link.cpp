#include "backends/go1/go1_udp_link.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "common/clock.hpp"

namespace quadctl {

namespace {

double realtime_now() { return realtime_seconds(); }

}  // namespace

bool test_environment() {
  const char* t = std::getenv("QUADCTL_TEST");
  const char* ci = std::getenv("CI");
  return (t && *t) || (ci && *ci);
}

bool is_loopback_ipv4(const std::string& ip) {
  in_addr a{};
  if (inet_pton(AF_INET, ip.c_str(), &a) != 1) return false;
  return (ntohl(a.s_addr) >> 24) == 127;
}

Go1UdpLink::~Go1UdpLink() { close(); }

void Go1UdpLink::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool Go1UdpLink::open(const std::string& robot_ip, int robot_port, int local_port) {
  close();
  in_addr robot{};
  if (inet_pton(AF_INET, robot_ip.c_str(), &robot) != 1) {
    std::snprintf(error_, sizeof(error_), "robot address '%s' is not an IPv4 address", robot_ip.c_str());
    return false;
  }
  const bool loopback = is_loopback_ipv4(robot_ip);
  if (!loopback && test_environment()) {
    std::snprintf(error_, sizeof(error_),
                  "robot address %s refused: QUADCTL_TEST or CI is set, and tests only ever talk to an "
                  "emulator on 127.0.0.1",
                  robot_ip.c_str());
    return false;
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    std::snprintf(error_, sizeof(error_), "socket: %s", std::strerror(errno));
    return false;
  }
  const int on = 1;
  setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on));  // kernel receive times (latency)
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_port = htons(static_cast<uint16_t>(local_port));
  local.sin_addr.s_addr = loopback ? htonl(INADDR_LOOPBACK) : htonl(INADDR_ANY);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof(local)) != 0) {
    std::snprintf(error_, sizeof(error_),
                  "bind to local port %d: %s (another quadctl or SDK program running?)", local_port,
                  std::strerror(errno));
    close();
    return false;
  }
  sockaddr_in peer{};
  peer.sin_family = AF_INET;
  peer.sin_port = htons(static_cast<uint16_t>(robot_port));
  peer.sin_addr = robot;
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&peer), sizeof(peer)) != 0) {
    std::snprintf(error_, sizeof(error_), "connect to %s:%d: %s", robot_ip.c_str(), robot_port,
                  std::strerror(errno));
    close();
    return false;
  }
  return true;
}

bool Go1UdpLink::send(const uint8_t* data, std::size_t size) {
  last_send_time_ = realtime_now();
  const ssize_t n = ::send(fd_, data, size, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(size)) {
    ++stats_.sent;
    return true;
  }
  ++stats_.send_errors;  // buffer full, no route, port unreachable: the link watchdog decides
  if (n < 0 && (errno == EBADF || errno == ENOTSOCK)) {
    std::snprintf(error_, sizeof(error_), "send: %s", std::strerror(errno));
    return false;
  }
  return true;
}

long Go1UdpLink::receive(uint8_t* buf, std::size_t capacity, double* arrival) {
  *arrival = 0.0;
  for (;;) {
    iovec iov{buf, capacity};
    alignas(cmsghdr) char control[128];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
      if (errno == EINTR) continue;
      if (errno == ECONNREFUSED) {  // an earlier send met a closed port: the robot is not there
        ++stats_.send_errors;
        continue;
      }
      std::snprintf(error_, sizeof(error_), "receive: %s", std::strerror(errno));
      return -1;
    }
    ++stats_.datagrams;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        *arrival = ts.tv_sec + 1e-9 * ts.tv_nsec;
      }
    return static_cast<long>(n);
  }
}

void Go1UdpLink::note_latency(double arrival) {
  if (!(arrival > 0.0 && last_send_time_ > 0.0)) return;
  const double latency = arrival - last_send_time_;
  if (latency >= 0.0 && latency < 1.0) {
    stats_.latency_sum += latency;
    stats_.latency_max = std::max(stats_.latency_max, latency);
    ++stats_.latency_n;
  }
}

}  // namespace quadctl

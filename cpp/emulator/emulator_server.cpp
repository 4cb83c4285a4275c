#include "emulator/emulator_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "common/clock.hpp"
#include "emulator/go1_emulator.hpp"
#include "emulator/go1_sport_mode_stand_in.hpp"
#include "emulator/truth_publisher.hpp"

namespace quadctl {

std::string bind_address_problem(const std::string& ip, bool allow_network) {
  in_addr addr{};
  if (inet_pton(AF_INET, ip.c_str(), &addr) != 1) return "--bind-ip: '" + ip + "' is not an IPv4 address";
  if (allow_network) {
    for (const char* var : {"QUADCTL_TEST", "CI"})
      if (std::getenv(var) != nullptr)
        return std::string("--allow-network is refused when ") + var +
               " is set: tests and CI run on loopback only";
  } else if ((ntohl(addr.s_addr) >> 24) != 127) {
    return "--bind-ip " + ip +
           " is not a loopback address (127.0.0.0/8); the emulator answers on loopback only unless "
           "--allow-network is given";
  }
  return "";
}

int open_udp_socket(const std::string& ip, int port) {
  in_addr addr{};
  if (inet_pton(AF_INET, ip.c_str(), &addr) != 1)
    throw std::runtime_error("'" + ip + "' is not an IPv4 address");
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<uint16_t>(port));
  sa.sin_addr = addr;
  if (bind(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof(sa)) != 0) {
    const std::string why = std::strerror(errno);
    close(fd);
    throw std::runtime_error("cannot bind " + ip + ":" + std::to_string(port) + ": " + why);
  }
  return fd;
}

namespace {

template <class Emulator>
void send_outgoing(int fd, Emulator& emu, const sockaddr_in& to, ServeStats& rs) {
  uint8_t out[Emulator::kReplyLength];
  while (emu.pop_outgoing(out)) {
    const ssize_t n = sendto(fd, out, sizeof(out), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
    if (n == static_cast<ssize_t>(sizeof(out))) ++rs.replies_sent;
    else ++rs.send_errors;
  }
}

template <class Emulator>
bool reached(const ServeOptions& o, const Emulator& emu) {
  return o.duration > 0.0 && emu.time() >= o.duration - 1e-9;
}

void mark_command(ServeStats& rs) {
  if (rs.started) return;
  rs.started = true;
  rs.first_command = monotonic_seconds();
}

template <class Emulator>
bool step_failed(Emulator& emu) {
  if (emu.step() != BackendStatus::Error) return false;
  std::fprintf(stderr, "quadctl emulate-go1: %s\n", emu.backend().error_message());
  return true;
}

template <class Emulator>
void run_lockstep(int fd, Emulator& emu, const ServeOptions& o, TruthPublisher* truth,
                  const std::atomic<bool>& stop, ServeStats& rs) {
  uint8_t buf[2048];
  while (!stop.load() && !reached(o, emu)) {
    pollfd p{fd, POLLIN, 0};
    const int r = poll(&p, 1, 100);
    if (r <= 0) continue;  // timeout or EINTR: check the stop flag
    sockaddr_in from{};
    socklen_t len = sizeof(from);
    const ssize_t n = recvfrom(fd, buf, sizeof(buf), 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      ++rs.recv_errors;
      continue;
    }
    if (emu.receive(buf, static_cast<std::size_t>(n)) != WireStatus::Ok) continue;
    mark_command(rs);
    bool failed = false;
    for (int k = 0; k < o.steps_per_command && !failed; ++k) {  // the robot's 1 kHz ticks per command
      failed = step_failed(emu);
      if (!failed && truth) truth->push(emu.robot_state());
    }
    if (failed) break;
    emu.reply();
    send_outgoing(fd, emu, from, rs);
    rs.last_step = monotonic_seconds();
  }
}

template <class Emulator>
void run_realtime(int fd, Emulator& emu, const ServeOptions& o, TruthPublisher* truth,
                  const std::atomic<bool>& stop, ServeStats& rs) {
  constexpr double kPeriod = 1e-3;  // [s]
  uint8_t buf[2048];
  sockaddr_in last_sender{};
  bool has_sender = false;
  timespec next = monotonic_now();
  while (!stop.load() && !reached(o, emu)) {
    add_period(next, kPeriod);
    sleep_until(next, stop);
    const timespec now = monotonic_now();
    const double late = seconds_between(now, next);
    rs.worst_period_error = std::max(rs.worst_period_error, std::abs(late));
    rs.sum_period_error += std::abs(late);
    ++rs.period_samples;
    if (late > kPeriod) {  // more than a period behind: resynchronise (emulated time lags the wall)
      rs.missed_ticks += static_cast<uint64_t>(late / kPeriod);
      next = now;
    }
    // every queued datagram; the emulator keeps the newest valid one
    for (;;) {
      sockaddr_in from{};
      socklen_t len = sizeof(from);
      const ssize_t n =
          recvfrom(fd, buf, sizeof(buf), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++rs.recv_errors;
        break;
      }
      if (emu.receive(buf, static_cast<std::size_t>(n)) == WireStatus::Ok) {
        last_sender = from;
        has_sender = true;
        mark_command(rs);
      }
    }
    if (step_failed(emu)) break;
    ++rs.ticks;
    rs.last_step = monotonic_seconds();
    if (truth) truth->push(emu.robot_state());
    if (has_sender) {
      emu.reply();
      send_outgoing(fd, emu, last_sender, rs);
    }
  }
}

}  // namespace

template <class Emulator>
void serve(int fd, Emulator& emu, const ServeOptions& o, TruthPublisher* truth, const std::atomic<bool>& stop,
           ServeStats& stats) {
  const double t0 = monotonic_seconds();
  if (o.realtime) run_realtime(fd, emu, o, truth, stop, stats);
  else run_lockstep(fd, emu, o, truth, stop, stats);
  stats.wall_time = monotonic_seconds() - t0;
}

template void serve<Go1Emulator>(int, Go1Emulator&, const ServeOptions&, TruthPublisher*,
                                 const std::atomic<bool>&, ServeStats&);
template void serve<Go1SportModeStandIn>(int, Go1SportModeStandIn&, const ServeOptions&, TruthPublisher*,
                                         const std::atomic<bool>&, ServeStats&);

}  // namespace quadctl

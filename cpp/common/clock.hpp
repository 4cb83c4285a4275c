// The monotonic clock and absolute-time sleeps, in one place for every layer: the control loop's
// pacer, the backends' start-up and shut-down loops, the emulator's real-time loop and
// go1-low --check-offsets all pace on CLOCK_MONOTONIC through these.
#pragma once

#include <time.h>

#include <atomic>
#include <cerrno>
#include <cmath>

namespace quadctl {

// Seconds on CLOCK_MONOTONIC (an arbitrary origin; for intervals).
inline double monotonic_seconds() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// Seconds on CLOCK_REALTIME (the wall clock: time stamps compared across hosts).
inline double realtime_seconds() {
  timespec t;
  clock_gettime(CLOCK_REALTIME, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

inline timespec monotonic_now() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t;
}

inline double to_seconds(const timespec& t) { return t.tv_sec + 1e-9 * t.tv_nsec; }

// `t` advanced by `period` seconds, rounded to the nanosecond.
inline void add_period(timespec& t, double period) {
  t.tv_nsec += static_cast<long>(std::llround(period * 1e9));
  while (t.tv_nsec >= 1000000000L) {
    t.tv_nsec -= 1000000000L;
    ++t.tv_sec;
  }
}

// a - b [s]
inline double seconds_between(const timespec& a, const timespec& b) {
  return static_cast<double>(a.tv_sec - b.tv_sec) + 1e-9 * static_cast<double>(a.tv_nsec - b.tv_nsec);
}

// Sleeps until the absolute monotonic time `t`; a signal ends the sleep early only once `stop`
// is set (a signal handler that sets it: the caller sees the stop without waiting out the period).
inline void sleep_until(const timespec& t, const std::atomic<bool>& stop) {
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR && !stop.load()) {
  }
}

// Sleeps until `t`, through signals.
inline void sleep_until(const timespec& t) {
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

}  // namespace quadctl

// comm/: LcmBridge's commands in over memq://: velocity, mode, path and parameter commands are
// checked, accepted or rejected (each rejection reported once and counted), and the bridge refuses
// exactly what the shared checks refuse at each limit (BoundaryTest).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "comm/channels.hpp"
#include "comm/lcm_bridge.hpp"

#include "bridge_rig.hpp"

using namespace quadctl;
using namespace quadctl::test;

TEST_F(BridgeTest, ValidVelocityCommandUpdatesCommandState) {
  CommandState c;
  EXPECT_FALSE(bridge_->latest_commands(c));
  EXPECT_EQ(c.velocity_seq, 0u);
  send(channels::kCmdVel, velocity(0.3, -0.1, 0.5));
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.velocity_seq, 1u);
  EXPECT_EQ(c.velocity, Eigen::Vector3d(0.3, -0.1, 0.5));
  EXPECT_EQ(c.mode_seq, 0u);
  send(channels::kCmdVel, velocity(0.2, 0.0, 0.0));
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.velocity_seq, 2u);
  EXPECT_EQ(c.velocity.x(), 0.2);
  EXPECT_EQ(bridge_->stats().accepted, 2u);
  EXPECT_EQ(bridge_->stats().rejected, 0u);
}

TEST_F(BridgeTest, BadVelocityCommandsAreRejected) {
  send(channels::kCmdVel, velocity(0.3, 0.0, 0.0));
  CommandState c;
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  expect_rejected([&] { send(channels::kCmdVel, velocity(NAN, 0.0, 0.0)); }, "vx = nan is not finite");
  expect_rejected([&] { send(channels::kCmdVel, velocity(0.0, 0.0, INFINITY)); }, "wz = inf is not finite");
  expect_rejected([&] { send(channels::kCmdVel, velocity(1.5, 0.0, 0.0)); },
                  "vx = 1.5 m/s exceeds the limit 1 m/s");
  std::vector<uint8_t> bytes = encode(velocity(0.1, 0.0, 0.0));
  std::vector<uint8_t> truncated(bytes.begin(), bytes.end() - 3);
  expect_rejected([&] { send_raw(channels::kCmdVel, truncated); },
                  "cannot decode a velocity_command_t from 45 bytes (truncated");
  bytes.push_back(0);
  expect_rejected([&] { send_raw(channels::kCmdVel, bytes); }, "trailing data");
  // Another type on the channel: the fingerprint does not match.
  lcmt::mode_command_t m{};
  m.mode = lcmt::mode_command_t::STAND;
  expect_rejected([&] { send_raw(channels::kCmdVel, encode(m)); }, "cannot decode");
  bridge_->latest_commands(c);
  EXPECT_EQ(c.velocity, Eigen::Vector3d(0.3, 0.0, 0.0));
}

TEST_F(BridgeTest, AFloodOfIdenticalBadCommandsIsReportedOnceAndCounted) {
  // Issue 13 item 6: every rejected command had its own status event (50,045 in a flood). Now
  // identical rejections within a second are one event verbatim and one with their count.
  const int n = 2000;
  const LcmBridgeStats s0 = bridge_->stats();
  for (int i = 0; i < n; ++i) send(channels::kCmdVel, velocity(NAN, 0, 0));
  send(channels::kCmdVel, velocity(5.0, 0, 0));  // a different reason still gets its own event
  wait_handled(commands_decided(s0) + n + 1);
  std::vector<lcmt::status_t> events;
  uint64_t verbatim = 0, counted = 0;
  bool other = false;
  auto tally = [&] {  // the bad_command events so far: verbatim ones, counted ones, the other reason
    events.clear();
    verbatim = counted = 0;
    other = false;
    std::lock_guard<std::mutex> l(sink_.m);
    for (const auto& e : sink_.status) {
      if (e.code != "bad_command") continue;
      events.push_back(e);
      unsigned long long more = 0;
      if (std::sscanf(e.text.c_str(), "%llu more in", &more) == 1) {
        EXPECT_NE(e.text.find("as QUADCTL_CMD_VEL: "), std::string::npos) << e.text;
        counted += more;
      } else if (e.text.find("exceeds") != std::string::npos) {
        other = true;
      } else {
        ++verbatim;
      }
    }
    return verbatim + counted == uint64_t(n);
  };
  EXPECT_TRUE(wait_for(tally)) << "the count comes once the second is over";  // within wait_for's bound
  const LcmBridgeStats st = bridge_->stats();
  EXPECT_EQ(st.rejected - s0.rejected, uint64_t(n + 1));
  EXPECT_TRUE(other);
  EXPECT_GE(verbatim, 1u);
  EXPECT_LE(events.size(), 10u) << "one verbatim and one count a second, not one event per command";
  EXPECT_EQ(verbatim + counted, uint64_t(n)) << "every rejection reported or counted";
  EXPECT_EQ(st.suppressed_status, counted);
}

TEST_F(BridgeTest, ModeCommands) {
  lcmt::mode_command_t m{};
  m.mode = lcmt::mode_command_t::TROT;
  send(channels::kCmdMode, m);
  CommandState c;
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.mode, ModeRequest::Trot);
  EXPECT_EQ(c.mode_seq, 1u);
  m.mode = 0;
  expect_rejected([&] { send(channels::kCmdMode, m); }, "unknown mode 0");
  m.mode = 7;
  expect_rejected([&] { send(channels::kCmdMode, m); }, "unknown mode 7");
  m.mode = lcmt::mode_command_t::ESTOP;
  send(channels::kCmdMode, m);
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.mode, ModeRequest::EStop);
  EXPECT_EQ(c.mode_seq, 2u);
}

TEST_F(BridgeTest, PathCommands) {
  lcmt::path_command_t p{};
  p.type = lcmt::path_command_t::LEMNISCATE;
  p.p0 = 2.0;
  p.p1 = 15.0 * M_PI / 180.0;
  p.origin[0] = 1.0;
  send(channels::kCmdPath, p);
  CommandState c;
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.path_seq, 1u);
  EXPECT_EQ(c.path.type, PathType::Lemniscate);
  EXPECT_EQ(c.path.p0, 2.0);
  EXPECT_EQ(c.path.origin, Eigen::Vector2d(1.0, 0.0));

  lcmt::path_command_t w{};
  w.type = lcmt::path_command_t::WAYPOINTS;
  w.p0 = 0.2;
  w.num_waypoints = 3;
  w.waypoints_x = {0.0, 1.0, 1.0};
  w.waypoints_y = {0.0, 0.0, 1.0};
  send(channels::kCmdPath, w);
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.path_seq, 2u);
  EXPECT_EQ(c.path.type, PathType::Waypoints);
  EXPECT_EQ(c.path.num_waypoints, 3);
  EXPECT_EQ(c.path.waypoints[2], Eigen::Vector2d(1.0, 1.0));

  lcmt::path_command_t bad = w;
  bad.waypoints_y[1] = NAN;
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "waypoint 1 is not finite");
  bad = w;
  bad.waypoints_x[1] = 0.0;  // coincides with waypoint 0: the core's WaypointPath refuses it
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "coincide");
  bad = w;
  bad.num_waypoints = 1;
  bad.waypoints_x.resize(1);
  bad.waypoints_y.resize(1);
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "at least two waypoints");
  bad = w;
  bad.num_waypoints = kMaxWaypoints + 1;
  bad.waypoints_x.assign(kMaxWaypoints + 1, 0.0);
  bad.waypoints_y.assign(kMaxWaypoints + 1, 0.0);
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "num_waypoints = 65 is outside [0, 64]");
  bad = p;
  bad.type = 9;
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "unknown path type 9");
  bad = p;
  bad.p2 = NAN;  // unused fields must be finite too
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "p2 = nan is not finite");
  bad = p;
  bad.p1 = 3.0;  // a |omega| = 3 m/s at the tips
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "peak speed 3 m/s exceeds");
  bad = p;
  bad.type = lcmt::path_command_t::CIRCLE;
  bad.p0 = -1.0;
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "circle radius must be > 0");
  bad = p;
  bad.type = lcmt::path_command_t::LINE;
  bad.p0 = 0.2;
  bad.num_waypoints = 2;
  bad.waypoints_x = {0.0, 1.0};
  bad.waypoints_y = {0.0, 0.0};
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "takes no waypoints");

  // A forged waypoint count must not make the decoder allocate: it is read from the raw bytes.
  std::vector<uint8_t> bytes = encode(p);  // no waypoints: the count is the last 4 bytes
  const uint32_t forged = 1000000000u;
  for (int i = 0; i < 4; ++i) bytes[bytes.size() - 4 + i] = uint8_t(forged >> (24 - 8 * i));
  expect_rejected([&] { send_raw(channels::kCmdPath, bytes); }, "num_waypoints = 1000000000");
  std::vector<uint8_t> wbytes = encode(w);
  wbytes.resize(wbytes.size() - 8);
  expect_rejected([&] { send_raw(channels::kCmdPath, wbytes); }, "(truncated)");
  expect_rejected([&] { send_raw(channels::kCmdPath, encode(velocity(0, 0, 0))); }, "not a path_command_t");
}

TEST_F(BridgeTest, ParameterCommandsMerge) {
  lcmt::parameter_command_t p = no_parameters();
  p.step_height = 0.08;
  send(channels::kCmdParams, p);
  CommandState c;
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.params_seq, 1u);
  EXPECT_EQ(c.params.step_height, 0.08);
  EXPECT_TRUE(std::isnan(c.params.occupancy));
  p = no_parameters();
  p.occupancy = 0.7;
  send(channels::kCmdParams, p);
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.params_seq, 2u);
  EXPECT_EQ(c.params.step_height, 0.08);  // kept: NaN = unchanged
  EXPECT_EQ(c.params.occupancy, 0.7);

  expect_rejected([&] { send(channels::kCmdParams, no_parameters()); }, "nothing to change");
  p = no_parameters();
  p.occupancy = 1.0;
  expect_rejected([&] { send(channels::kCmdParams, p); }, "occupancy = 1 is outside (0, 1)");
  p = no_parameters();
  p.stiffness = INFINITY;
  expect_rejected([&] { send(channels::kCmdParams, p); }, "stiffness = inf is not finite");
  p = no_parameters();
  p.damping = -1.0;
  expect_rejected([&] { send(channels::kCmdParams, p); }, "damping = -1 N s/m is outside [0, 1000]");
  p = no_parameters();
  p.k_theta = 0.0;
  expect_rejected([&] { send(channels::kCmdParams, p); }, "k_theta = 0 1/s is outside (0, 20]");
  p = no_parameters();
  p.k_x = 0.8;
  p.k_y = 0.9;
  send(channels::kCmdParams, p);
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c) && c.params_seq == 3u; }));
  EXPECT_EQ(c.params.k_x, 0.8);
  EXPECT_EQ(c.params.k_y, 0.9);
  EXPECT_TRUE(std::isnan(c.params.k_theta));
  EXPECT_EQ(c.params.occupancy, 0.7);
}

// The bridge with the limits quadctl sim builds from the default configuration's
// safety.max_velocity (models/go1/quadctl.yaml: 0.4 m/s, 0.3 m/s, 1 rad/s).
class BoundaryTest : public BridgeTest {
 protected:
  void SetUp() override {
    LcmBridgeOptions opt;
    opt.url = "memq://";
    opt.limits = limits_;
    bridge_ = std::make_unique<LcmBridge>(opt);
    sink_.subscribe(bridge_->lcm());
    bridge_->start();
  }
  // Sends one message; "" if the bridge accepted it, else the text of its bad_command event. A
  // rejection identical to one reported within the last second is only counted (suppressed_status):
  // its text is then `expected` if an earlier event said exactly that.
  template <class Msg>
  std::string verdict(const char* channel, const Msg& msg, const std::string& expected) {
    const LcmBridgeStats s0 = bridge_->stats();
    const std::size_t n0 = sink_.num_status();
    send(channel, msg);
    wait_handled(commands_decided(s0) + 1);
    if (bridge_->stats().accepted == s0.accepted + 1) return {};
    if (bridge_->stats().suppressed_status > s0.suppressed_status) {
      std::lock_guard<std::mutex> l(sink_.m);
      for (const lcmt::status_t& st : sink_.status)
        if (st.text == expected) return expected;
      return "(suppressed, but no earlier event said so)";
    }
    EXPECT_TRUE(wait_for([&] { return sink_.num_status() > n0; })) << "no status event";
    return sink_.last_status().text;
  }
  // The bridge refuses `msg` exactly when `inside` is false, with the text of the check the
  // bindings expose (`check`, on the message's fields).
  template <class Msg>
  void expect_verdict(const char* channel, const Msg& msg, bool inside, const std::string& check,
                      const std::string& what) {
    const std::string expected = check.empty() ? std::string() : std::string(channel) + ": " + check;
    const std::string got = verdict(channel, msg, expected);
    EXPECT_EQ(got.empty(), inside) << what << ": " << got;
    EXPECT_EQ(check.empty(), inside) << what << ": " << check;
    EXPECT_EQ(got, expected) << what;
  }
  const CommandLimits limits_ = command_limits(Eigen::Vector3d(0.4, 0.3, 1.0));
};

double above(double v) { return std::nextafter(v, INFINITY); }
double below(double v) { return std::nextafter(v, -INFINITY); }

TEST_F(BoundaryTest, TheBridgeRefusesExactlyWhatTheChecksRefuseAtEachLimit) {
  const CommandLimits& L = limits_;
  EXPECT_EQ(L.max_path_speed, 0.4);  // v_x: the robot faces the way it walks (Eq. 46)
  // velocity: closed ranges [-max, max] on each axis: both ends, and the next double beyond each
  const struct {
    const char* axis;
    double max;
  } axes[] = {{"vx", L.max_vx}, {"vy", L.max_vy}, {"wz", L.max_wz}};
  for (int i = 0; i < 3; ++i)
    for (const double end : {axes[i].max, -axes[i].max})
      for (const bool inside : {true, false}) {
        double v[3] = {0.0, 0.0, 0.0};
        v[i] = inside ? end : std::nextafter(end, end > 0 ? INFINITY : -INFINITY);
        char what[64];
        std::snprintf(what, sizeof what, "%s = %.17g", axes[i].axis, v[i]);
        expect_verdict(channels::kCmdVel, velocity(v[0], v[1], v[2]), inside,
                       check_velocity_command(v[0], v[1], v[2], L), what);
      }
  // push (simulation only): each force component within [-kMaxPushForce, kMaxPushForce], the
  // duration in (0, kMaxPushDuration]
  auto push = [](double fx, double fy, double fz, double duration) {
    lcmt::push_command_t m{};
    m.force[0] = fx;
    m.force[1] = fy;
    m.force[2] = fz;
    m.duration = duration;
    return m;
  };
  const double F = kMaxPushForce, D = kMaxPushDuration;
  const struct {
    lcmt::push_command_t m;
    bool inside;
    const char* what;
  } pushes[] = {
      {push(F, 0, 0, 0.1), true, "fx at the limit"},
      {push(above(F), 0, 0, 0.1), false, "fx beyond"},
      {push(0, -F, 0, 0.1), true, "fy at minus the limit"},
      {push(0, below(-F), 0, 0.1), false, "fy beyond"},
      {push(0, 0, F, 0.1), true, "fz at the limit"},
      {push(0, 0, above(F), 0.1), false, "fz beyond"},
      {push(0, 0, -F, 0.1), true, "fz at minus the limit"},
      {push(0, 0, below(-F), 0.1), false, "fz beyond"},
      {push(10, 0, 0, D), true, "the longest push"},
      {push(10, 0, 0, above(D)), false, "longer"},
      {push(10, 0, 0, above(0.0)), true, "the shortest push"},
      {push(10, 0, 0, 0.0), false, "no duration"},
  };
  for (const auto& c : pushes) {
    expect_verdict(channels::kCmdPush, c.m, c.inside,
                   check_push_command(c.m.force[0], c.m.force[1], c.m.force[2], c.m.duration), c.what);
    PushRequest taken;
    while (bridge_->next_push(taken)) {  // (as the loop would: the queue holds 16)
    }
  }
  // mode: 1 (stand) .. 6 (resume)
  for (int v = -1; v <= 8; ++v) {
    lcmt::mode_command_t m{};
    m.mode = static_cast<int8_t>(v);
    expect_verdict(channels::kCmdMode, m, v >= 1 && v <= 6, check_mode_request(v),
                   "mode " + std::to_string(v));
  }
  // paths: peak speed, radius, half length, waypoint distance and origin, each at its limit and
  // the next double beyond
  auto path = [](int8_t type, double p0, double p1) {
    lcmt::path_command_t m{};
    m.type = type;
    m.p0 = p0;
    m.p1 = p1;
    return m;
  };
  auto two_points = [](double x) {
    lcmt::path_command_t m{};
    m.type = lcmt::path_command_t::WAYPOINTS;
    m.p0 = 0.2;
    m.num_waypoints = 2;
    m.waypoints_x = {0.0, x};
    m.waypoints_y = {0.0, 0.0};
    return m;
  };
  auto points = [](int n) {  // n waypoints 0.1 m apart along x
    lcmt::path_command_t m{};
    m.type = lcmt::path_command_t::WAYPOINTS;
    m.p0 = 0.2;
    m.num_waypoints = n;
    for (int i = 0; i < n; ++i) {
      m.waypoints_x.push_back(0.1 * i);
      m.waypoints_y.push_back(0.0);
    }
    return m;
  };
  auto placed = [](double x) {
    lcmt::path_command_t m{};
    m.type = lcmt::path_command_t::LINE;
    m.p0 = 0.2;
    m.origin[0] = x;
    return m;
  };
  const struct {
    lcmt::path_command_t m;
    bool inside;
    const char* what;
  } paths[] = {
      {path(lcmt::path_command_t::LINE, L.max_path_speed, 0), true, "line at the peak speed"},
      {path(lcmt::path_command_t::LINE, above(L.max_path_speed), 0), false, "line beyond it"},
      {path(lcmt::path_command_t::CIRCLE, 1.0, -L.max_path_speed), true, "circle at the peak speed"},
      {path(lcmt::path_command_t::CIRCLE, 1.0, below(-L.max_path_speed)), false, "circle beyond it"},
      {path(lcmt::path_command_t::CIRCLE, L.max_path_extent, 0.2), true, "circle of the largest radius"},
      {path(lcmt::path_command_t::CIRCLE, above(L.max_path_extent), 0.2), false, "circle beyond it"},
      // half length 2 m: the peak speed is 2 omega, the turn rate about 3 omega (within 1 rad/s)
      {path(lcmt::path_command_t::LEMNISCATE, 4.0, L.max_path_speed / 2), true,
       "lemniscate at the peak speed"},
      {path(lcmt::path_command_t::LEMNISCATE, 4.0, above(L.max_path_speed / 2)), false,
       "lemniscate beyond it"},
      {path(lcmt::path_command_t::CIRCLE, 0.2, 0.2 * L.max_wz), true, "circle at the turn rate"},
      {path(lcmt::path_command_t::CIRCLE, below(0.2), 0.2 * L.max_wz), false, "circle turning faster"},
      {path(lcmt::path_command_t::LEMNISCATE, 0.5, 0.5), false, "lemniscate turning faster"},
      {path(lcmt::path_command_t::LEMNISCATE, 2.0 * L.max_path_extent, 0.001), true, "longest lemniscate"},
      {path(lcmt::path_command_t::LEMNISCATE, above(2.0 * L.max_path_extent), 0.001), false, "beyond it"},
      {two_points(L.max_path_extent), true, "waypoint at the largest distance"},
      {two_points(above(L.max_path_extent)), false, "waypoint beyond it"},
      {points(kMaxWaypoints), true, "the most waypoints"},
      {points(kMaxWaypoints + 1), false, "one waypoint more"},
      {points(2), true, "the fewest waypoints"},
      {points(1), false, "one waypoint"},
      {placed(L.max_path_extent), true, "origin at the largest distance"},
      {placed(above(L.max_path_extent)), false, "origin beyond it"},
  };
  for (const auto& c : paths) {
    PathCommand pc;
    pc.type = c.m.type;
    pc.p0 = c.m.p0;
    pc.p1 = c.m.p1;
    pc.p2 = c.m.p2;
    pc.origin << c.m.origin[0], c.m.origin[1];
    pc.rotation = c.m.rotation;
    pc.num_waypoints = c.m.num_waypoints;
    pc.waypoints_x = c.m.waypoints_x;
    pc.waypoints_y = c.m.waypoints_y;
    expect_verdict(channels::kCmdPath, c.m, c.inside, check_path_command(pc, L), c.what);
  }
  // parameters: every range parameter_ranges() gives (the one list the checks, the bindings and
  // the tools' help read), each end: at the end itself (inside when closed) and the next double
  // past it (outside when closed; inside when open)
  const struct {
    const char* name;
    double lcmt::parameter_command_t::*field;
    double ParameterUpdate::*update;
  } fields[] = {
      {"step_height", &lcmt::parameter_command_t::step_height, &ParameterUpdate::step_height},
      {"occupancy", &lcmt::parameter_command_t::occupancy, &ParameterUpdate::occupancy},
      {"stiffness", &lcmt::parameter_command_t::stiffness, &ParameterUpdate::stiffness},
      {"damping", &lcmt::parameter_command_t::damping, &ParameterUpdate::damping},
      {"k_x", &lcmt::parameter_command_t::k_x, &ParameterUpdate::k_x},
      {"k_y", &lcmt::parameter_command_t::k_y, &ParameterUpdate::k_y},
      {"k_theta", &lcmt::parameter_command_t::k_theta, &ParameterUpdate::k_theta},
  };
  const auto ranges = parameter_ranges(L);
  ASSERT_EQ(std::size(fields), ranges.size()) << "a parameter without its row here";
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const ParameterRange& r = ranges[i];
    ASSERT_STREQ(fields[i].name, r.name);
    const struct {
      double v;
      bool inside;
    } cases[] = {{r.lo, !r.lo_open},
                 {r.lo_open ? above(r.lo) : below(r.lo), r.lo_open},
                 {r.hi, !r.hi_open},
                 {r.hi_open ? below(r.hi) : above(r.hi), r.hi_open}};
    for (const auto& c : cases) {
      lcmt::parameter_command_t m = no_parameters();
      m.*fields[i].field = c.v;
      ParameterUpdate u;
      u.*fields[i].update = c.v;
      char what[80];
      std::snprintf(what, sizeof what, "%s = %.17g in %s", r.name, c.v, interval_text(r).c_str());
      expect_verdict(channels::kCmdParams, m, c.inside, check_parameter_update(u, L), what);
    }
  }
}

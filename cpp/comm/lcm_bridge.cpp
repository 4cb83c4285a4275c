#include "comm/lcm_bridge.hpp"

#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>

namespace quadctl {

namespace lcmt = quadctl_lcm;

// The wire values are the plain data's enum values.
static_assert(lcmt::mode_command_t::STAND == int(ModeRequest::Stand));
static_assert(lcmt::mode_command_t::WALK == int(ModeRequest::Walk));
static_assert(lcmt::mode_command_t::TROT == int(ModeRequest::Trot));
static_assert(lcmt::mode_command_t::LIE_DOWN == int(ModeRequest::LieDown));
static_assert(lcmt::mode_command_t::ESTOP == int(ModeRequest::EStop));
static_assert(lcmt::mode_command_t::RESUME == int(ModeRequest::Resume));
static_assert(lcmt::path_command_t::NONE == int(PathType::None));
static_assert(lcmt::path_command_t::LEMNISCATE == int(PathType::Lemniscate));
static_assert(lcmt::path_command_t::CIRCLE == int(PathType::Circle));
static_assert(lcmt::path_command_t::LINE == int(PathType::Line));
static_assert(lcmt::path_command_t::WAYPOINTS == int(PathType::Waypoints));
static_assert(lcmt::path_command_t::MAX_WAYPOINTS == kMaxWaypoints);
static_assert(lcmt::controller_state_t::MODE_PASSIVE == int(ControlMode::Passive));
static_assert(lcmt::controller_state_t::MODE_STAND_UP == int(ControlMode::StandUp));
static_assert(lcmt::controller_state_t::MODE_STAND == int(ControlMode::Stand));
static_assert(lcmt::controller_state_t::MODE_WALK == int(ControlMode::Walk));
static_assert(lcmt::controller_state_t::MODE_TROT == int(ControlMode::Trot));
static_assert(lcmt::controller_state_t::MODE_LIE_DOWN == int(ControlMode::LieDown));
static_assert(lcmt::controller_state_t::MODE_DAMPING == int(ControlMode::Damping));
static_assert(lcmt::controller_state_t::GAIT_STATIC_WALK == int(GaitType::StaticWalk));
static_assert(lcmt::controller_state_t::GAIT_TROT == int(GaitType::Trot));
static_assert(lcmt::controller_state_t::SOURCE_PATH == int(VelocitySource::Path));
static_assert(lcmt::controller_state_t::SOURCE_COMMAND == int(VelocitySource::Command));
static_assert(lcmt::controller_state_t::SOURCE_CONSTANT == int(VelocitySource::Constant));
static_assert(lcmt::controller_state_t::SOURCE_FIXED_STEP == int(VelocitySource::FixedStep));
static_assert(lcmt::body_estimate_t::STATUS_OK == int(EstimateStatus::Ok));
static_assert(lcmt::body_estimate_t::STATUS_NO_GROUND_TRUTH == int(EstimateStatus::NoGroundTruth));
static_assert(lcmt::body_estimate_t::STATUS_BAD_INPUT == int(EstimateStatus::BadInput));
static_assert(lcmt::body_estimate_t::STATUS_NO_CONTACT == int(EstimateStatus::NoContact));
static_assert(lcmt::body_estimate_t::STATUS_INCONSISTENT_KINEMATICS ==
              int(EstimateStatus::InconsistentKinematics));
static_assert(lcmt::body_estimate_t::STATUS_IMPLAUSIBLE_VELOCITY == int(EstimateStatus::ImplausibleVelocity));
static_assert(lcmt::status_t::INFO == int(Severity::Info));
static_assert(lcmt::status_t::WARNING == int(Severity::Warning));
static_assert(lcmt::status_t::FAULT == int(Severity::Fault));

namespace {

enum CommandChannel : int { kVel = 0, kMode = 1, kPath = 2, kParams = 3, kPush = 4, kNumCommandChannels };
const char* const kCommandChannels[kNumCommandChannels] = {
    channels::kCmdVel, channels::kCmdMode, channels::kCmdPath, channels::kCmdParams, channels::kCmdPush};

// Largest command on the wire: a path with kMaxWaypoints waypoints.
int path_fixed_size() {
  lcmt::path_command_t m{};
  return m.getEncodedSize();  // num_waypoints = 0
}
constexpr int kMaxRawCommandBytes = 2048;

int64_t utime_of(double t) { return static_cast<int64_t>(std::llround(t * 1e6)); }

int64_t wall_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

template <class Msg>
std::string decode(const lcm::ReceiveBuffer* rbuf, Msg& m) {
  const int n = static_cast<int>(rbuf->data_size);
  int used = -1;
  try {
    used = m.decode(rbuf->data, 0, n);
  } catch (const std::exception& e) {
    return std::string("cannot decode a ") + Msg::getTypeName() + ": " + e.what();
  }
  if (used < 0)
    return std::string("cannot decode a ") + Msg::getTypeName() + " from " + std::to_string(n) +
           " bytes (truncated, or another type)";
  if (used != n)
    return std::to_string(n) + " bytes but the " + Msg::getTypeName() + " in it has " + std::to_string(used) +
           " (trailing data)";
  return {};
}

uint64_t read_be64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}

// Before decoding a path_command_t: its waypoint count, read from the raw bytes, bounds the
// vectors the generated decoder would allocate (a forged count could ask for gigabytes).
std::string precheck_path(const lcm::ReceiveBuffer* rbuf) {
  static const int fixed = path_fixed_size();
  const int n = static_cast<int>(rbuf->data_size);
  const auto* p = static_cast<const uint8_t*>(rbuf->data);
  if (n < 8 || read_be64(p) != static_cast<uint64_t>(lcmt::path_command_t::getHash()))
    return "not a path_command_t (fingerprint mismatch or truncated, " + std::to_string(n) + " bytes)";
  if (n < fixed) return "cannot decode a path_command_t from " + std::to_string(n) + " bytes (truncated)";
  // num_waypoints: the last fixed-size field, big-endian int32 (lcm_types/path_command_t.lcm).
  const uint8_t* c = p + fixed - 4;
  const int32_t count = static_cast<int32_t>((uint32_t(c[0]) << 24) | (uint32_t(c[1]) << 16) |
                                             (uint32_t(c[2]) << 8) | uint32_t(c[3]));
  if (count < 0 || count > kMaxWaypoints)
    return "num_waypoints = " + std::to_string(count) + " is outside [0, " + std::to_string(kMaxWaypoints) +
           "]";
  const long expected = fixed + 16L * count;
  if (n != expected)
    return std::to_string(n) + " bytes but a path_command_t with " + std::to_string(count) +
           " waypoints has " + std::to_string(expected) + (n < expected ? " (truncated)" : "");
  return {};
}

void copy_text(char* dst, std::size_t size, const std::string& src) {
  std::snprintf(dst, size, "%s", src.c_str());
}

template <std::size_t N>
std::string text_of(const char (&a)[N]) {
  return std::string(a, strnlen(a, N));
}

}  // namespace

// ---- checks (control/command_checks.hpp, on the decoded fields) ---------------------------------

std::string check_command(const lcmt::push_command_t& m) {
  return check_push_command(m.force[0], m.force[1], m.force[2], m.duration);
}

std::string check_command(const lcmt::velocity_command_t& m, const CommandLimits& lim) {
  return check_velocity_command(m.vx, m.vy, m.wz, lim);
}

std::string check_command(const lcmt::mode_command_t& m) { return check_mode_request(m.mode); }

std::string check_command(const lcmt::path_command_t& m, const CommandLimits& lim) {
  PathCommand c;
  c.type = m.type;
  c.p0 = m.p0;
  c.p1 = m.p1;
  c.p2 = m.p2;
  c.origin << m.origin[0], m.origin[1];
  c.rotation = m.rotation;
  c.num_waypoints = m.num_waypoints;
  c.waypoints_x = m.waypoints_x;
  c.waypoints_y = m.waypoints_y;
  return check_path_command(c, lim);
}

std::string check_command(const lcmt::parameter_command_t& m, const CommandLimits& lim) {
  ParameterUpdate p;
  merge_parameters(m, p);
  return check_parameter_update(p, lim);
}

PathSpec to_path_spec(const lcmt::path_command_t& m) {
  PathSpec s;
  s.type = static_cast<PathType>(m.type);
  s.p0 = m.p0;
  s.p1 = m.p1;
  s.p2 = m.p2;
  s.origin << m.origin[0], m.origin[1];
  s.rotation = m.rotation;
  s.num_waypoints = std::clamp(m.num_waypoints, 0, kMaxWaypoints);
  for (int i = 0; i < s.num_waypoints; ++i) s.waypoints[i] << m.waypoints_x[i], m.waypoints_y[i];
  return s;
}

void merge_parameters(const lcmt::parameter_command_t& m, ParameterUpdate& p) {
  if (!std::isnan(m.step_height)) p.step_height = m.step_height;
  if (!std::isnan(m.occupancy)) p.occupancy = m.occupancy;
  if (!std::isnan(m.stiffness)) p.stiffness = m.stiffness;
  if (!std::isnan(m.damping)) p.damping = m.damping;
  if (!std::isnan(m.k_x)) p.k_x = m.k_x;
  if (!std::isnan(m.k_y)) p.k_y = m.k_y;
  if (!std::isnan(m.k_theta)) p.k_theta = m.k_theta;
}

// ---- conversions ----------------------------------------------------------------------------------

void to_message(const Telemetry& t, lcmt::controller_state_t& m) {
  m.utime = utime_of(t.time);
  m.tick = static_cast<int64_t>(t.tick);
  m.mode = static_cast<int8_t>(t.mode);
  m.gait = static_cast<int8_t>(t.gait);
  m.velocity_source = static_cast<int8_t>(t.velocity_source);
  m.x = t.x;
  m.y = t.y;
  m.yaw = t.yaw;
  for (int i = 0; i < 2; ++i) {
    m.ref_position[i] = t.ref_position[i];
    m.ref_velocity[i] = t.ref_velocity[i];
  }
  for (int i = 0; i < 3; ++i) {
    m.twist_cmd[i] = t.twist_cmd[i];
    m.twist_planned[i] = t.twist_planned[i];
    m.auxiliary[i] = t.auxiliary[i];
  }
  m.heading_ref = t.heading_ref;
  m.step_frequency = t.step_frequency;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const LegTelemetry& l = t.legs[leg];
    m.leg_speed[leg] = t.leg_speed[leg];
    m.leg_direction[leg] = t.leg_direction[leg];
    m.phase[leg] = l.phase;
    m.support[leg] = l.support;
    m.contact[leg] = l.contact;
    m.step_length[leg] = l.step_length;
    m.step_direction[leg] = l.step_direction;
    for (int a = 0; a < 3; ++a) {
      m.foot_des[leg][a] = l.foot_des[a];
      m.foot_vel_des[leg][a] = l.foot_vel_des[a];
      m.foot[leg][a] = l.foot[a];
      m.foot_vel[leg][a] = l.foot_vel[a];
      m.foot_error[leg][a] = l.error[a];
      const int j = 3 * leg + a;
      m.tau_ff[j] = l.tau_ff[a];
      m.tau_fb[j] = l.tau_fb[a];
      m.q_des[j] = l.q_des[a];
      m.qd_des[j] = l.qd_des[a];
      m.kp[j] = l.kp[a];
      m.kd[j] = l.kd[a];
    }
  }
  for (int j = 0; j < kNumJoints; ++j) {
    m.q[j] = t.q[j];
    m.dq[j] = t.dq[j];
    m.tau[j] = t.tau[j];
    m.tau_cmd[j] = t.tau_cmd[j];
    m.saturated[j] = t.saturated[j];
  }
  for (int i = 0; i < 3; ++i) {
    m.base_position[i] = t.base_position[i];
    m.base_velocity[i] = t.base_velocity[i];
  }
  m.roll = t.roll;
  m.pitch = t.pitch;
  m.compute_time = t.compute_time;
  m.period_error = t.period_error;
  m.overruns = static_cast<int64_t>(t.overruns);
}

void to_message(const Telemetry& t, lcmt::timing_t& m) {
  m.utime = utime_of(t.time);
  m.tick = static_cast<int64_t>(t.tick);
  m.compute_time = t.compute_time;
  m.period_error = t.period_error;
  m.overruns = static_cast<int64_t>(t.overruns);
}

void to_message(const Telemetry& t, lcmt::body_estimate_t& m) {
  const EstimateTelemetry& e = t.estimate;
  m.utime = utime_of(t.time);
  m.tick = static_cast<int64_t>(t.tick);
  m.valid = e.valid;
  m.status = static_cast<int8_t>(e.status);
  m.orientation[0] = e.orientation.w();
  m.orientation[1] = e.orientation.x();
  m.orientation[2] = e.orientation.y();
  m.orientation[3] = e.orientation.z();
  for (int i = 0; i < 3; ++i) {
    m.position[i] = e.position[i];
    m.velocity[i] = e.velocity[i];
    m.rpy[i] = e.rpy[i];
    m.angular_velocity[i] = e.angular_velocity[i];
    m.position_std[i] = e.position_std[i];
    m.velocity_std[i] = e.velocity_std[i];
    m.gyro_bias[i] = e.gyro_bias[i];
    m.position_error[i] = e.position_error[i];
    m.velocity_error[i] = e.velocity_error[i];
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    m.contact_probability[leg] = e.contact_probability[leg];
    m.force_threshold[leg] = e.force_threshold[leg];
    m.planned_weight[leg] = e.planned_weight[leg];
  }
  m.updated = e.updated;
  m.dt = e.dt;
  m.standing = e.standing;
  m.motors_off = e.motors_off;
  m.has_ground_truth = e.has_ground_truth;
  m.yaw_error = e.yaw_error;
}

void to_message(double time, const char* backend, const LinkHealth& h, lcmt::link_health_t& m) {
  m.utime = utime_of(time);
  m.backend = backend;
  m.sent = static_cast<int64_t>(h.sent);
  m.send_errors = static_cast<int64_t>(h.send_errors);
  m.datagrams = static_cast<int64_t>(h.datagrams);
  m.valid = static_cast<int64_t>(h.valid);
  m.crc_errors = static_cast<int64_t>(h.crc_errors);
  m.short_packets = static_cast<int64_t>(h.short_packets);
  m.bad_packets = static_cast<int64_t>(h.bad_packets);
  m.old_states = static_cast<int64_t>(h.old_states);
  m.stale_ticks = static_cast<int64_t>(h.stale_ticks);
  m.tick_gaps = static_cast<int64_t>(h.tick_gaps);
  m.max_tick_gap = static_cast<int64_t>(h.max_tick_gap);
  m.link_lost = static_cast<int64_t>(h.link_lost);
  m.damping_forced = static_cast<int64_t>(h.damping_forced);
  m.power_trips = static_cast<int64_t>(h.power_trips);
  m.position_trips = static_cast<int64_t>(h.position_trips);
  m.clamped = static_cast<int64_t>(h.clamped);
  m.latency_mean = h.mean_latency();
  m.latency_max = h.latency_max;
  m.last_state_age = h.last_state_age;
}

void to_message(const RobotState& s, lcmt::robot_state_t& m) {
  m.utime = utime_of(s.time);
  for (int j = 0; j < kNumJoints; ++j) {
    m.q[j] = s.q[j];
    m.dq[j] = s.dq[j];
    m.tau[j] = s.tau[j];
  }
  const Eigen::Quaterniond& qi = s.imu.orientation;
  m.imu_quaternion[0] = qi.w();
  m.imu_quaternion[1] = qi.x();
  m.imu_quaternion[2] = qi.y();
  m.imu_quaternion[3] = qi.z();
  for (int i = 0; i < 3; ++i) {
    m.imu_gyro[i] = s.imu.gyro[i];
    m.imu_accelerometer[i] = s.imu.accelerometer[i];
    m.base_position[i] = s.base_position[i];
    m.base_linear_velocity[i] = s.base_linear_velocity[i];
    m.base_angular_velocity[i] = s.base_angular_velocity[i];
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    m.foot_contact[leg] = s.foot_contact[leg];
    m.foot_force[leg] = s.foot_force[leg];
  }
  m.has_ground_truth = s.has_ground_truth;
  const Eigen::Quaterniond& qb = s.base_orientation;
  m.base_orientation[0] = qb.w();
  m.base_orientation[1] = qb.x();
  m.base_orientation[2] = qb.y();
  m.base_orientation[3] = qb.z();
}

void to_message(const StatusEvent& e, lcmt::status_t& m) {
  m.utime = utime_of(e.time);
  m.severity = static_cast<int8_t>(e.severity);
  m.mode = static_cast<int8_t>(e.mode);
  m.code = text_of(e.code);
  m.text = text_of(e.text);
}

// ---- the bridge -----------------------------------------------------------------------------------

// A received command as it came off the wire, for the log (receive thread -> publish thread).
struct LcmBridge::RawCommand {
  int channel = 0;
  int64_t timestamp = 0;
  int size = 0;
  uint8_t data[kMaxRawCommandBytes];
};

LcmBridge::LcmBridge(const LcmBridgeOptions& options)
    : options_(options),
      pushes_(kPushCapacity),
      telemetry_(options.telemetry_capacity),
      robot_states_(options.robot_state_capacity),
      status_(options.status_capacity),
      link_(kLinkCapacity),
      // Never full: a tag is pushed after its element and popped before it, so there are never
      // more tags than elements in the four rings.
      push_order_(options.telemetry_capacity + options.robot_state_capacity + options.status_capacity +
                  kLinkCapacity),
      rx_status_(options.status_capacity) {
  if (options_.log_every_controller_state < 1 || options_.log_every_robot_state < 1 ||
      options_.log_every_timing < 1 || options_.log_every_estimate < 1)
    throw std::invalid_argument("LcmBridge: log decimation must be >= 1");
  if (options_.publish_decimation < 1)
    throw std::invalid_argument("LcmBridge: publish_decimation must be >= 1, got " +
                                std::to_string(options_.publish_decimation));
  lcm_ = std::make_unique<lcm::LCM>(options_.url);
  if (!lcm_->good())
    throw std::runtime_error("LcmBridge: cannot open LCM URL '" + options_.url +
                             "' (udpm:// needs a multicast route: run inside a private network "
                             "namespace, python/quadctl/netns.py)");
  if (!options_.log_path.empty()) {
    log_ = std::make_unique<lcm::LogFile>(options_.log_path, "w");
    if (!log_->good())
      throw std::runtime_error("LcmBridge: cannot open LCM log '" + options_.log_path + "' for writing");
    if (options_.log_commands) {
      if (options_.command_log_capacity < 1)
        throw std::invalid_argument("LcmBridge: command_log_capacity must be >= 1");
      rx_raw_ = std::make_unique<SpscRing<RawCommand>>(options_.command_log_capacity);
      rx_scratch_ = std::make_unique<RawCommand>();
    }
  }
  if (options_.instance_id <= 0)
    throw std::invalid_argument("LcmBridge: instance_id must be > 0, got " +
                                std::to_string(options_.instance_id));
  for (const char* ch : kCommandChannels) lcm_->subscribe(ch, &LcmBridge::on_message, this);
  encode_buffer_.resize(4096);
}

namespace {
const char* const kTelemetryChannels[] = {channels::kControllerState, channels::kRobotState,
                                          channels::kEstimate,        channels::kTiming,
                                          channels::kStatus,          channels::kLink};

template <class Msg>
int64_t instance_in(const lcm::ReceiveBuffer* rbuf) {
  Msg m{};
  const int n = static_cast<int>(rbuf->data_size);
  try {
    if (m.decode(rbuf->data, 0, n) == n) return m.instance;
  } catch (const std::exception&) {
  }
  return SeenInstance::kUnknownInstance;
}
}  // namespace

namespace {
struct InstanceListener {
  std::vector<SeenInstance> seen;
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    const int64_t id = channel == channels::kControllerState ? instance_in<lcmt::controller_state_t>(rbuf)
                       : channel == channels::kRobotState    ? instance_in<lcmt::robot_state_t>(rbuf)
                       : channel == channels::kEstimate      ? instance_in<lcmt::body_estimate_t>(rbuf)
                       : channel == channels::kTiming        ? instance_in<lcmt::timing_t>(rbuf)
                       : channel == channels::kStatus        ? instance_in<lcmt::status_t>(rbuf)
                                                             : instance_in<lcmt::link_health_t>(rbuf);
    for (SeenInstance& s : seen)
      if (s.id == id) {
        ++s.messages;
        return;
      }
    seen.push_back({id, 1});
  }
};
}  // namespace

std::vector<SeenInstance> listen_for_instances(const std::string& url, double seconds) {
  lcm::LCM lc(url);
  if (!lc.good()) throw std::runtime_error("cannot open LCM URL '" + url + "' to listen for other instances");
  InstanceListener listener;
  for (const char* ch : kTelemetryChannels) lc.subscribe(ch, &InstanceListener::on_message, &listener);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (auto now = std::chrono::steady_clock::now(); now < end; now = std::chrono::steady_clock::now()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - now).count();
    if (lc.handleTimeout(static_cast<int>(left) + 1) < 0) break;
  }
  return listener.seen;
}

LcmBridge::~LcmBridge() { stop(); }

void LcmBridge::start() {
  if (running_.load()) return;
  if (stop_publish_.load()) throw std::logic_error("LcmBridge: cannot start again after stop()");
  running_ = true;
  receive_thread_ = std::thread(&LcmBridge::receive_loop, this);
  publish_thread_ = std::thread(&LcmBridge::publish_loop, this);
}

void LcmBridge::stop() {
  if (running_.exchange(false)) {
    stop_receive_ = true;  // first: its last status events still get published
    if (receive_thread_.joinable()) receive_thread_.join();
    stop_publish_ = true;
    if (publish_thread_.joinable()) publish_thread_.join();
  }
  stop_publish_ = true;
  if (log_) {
    flush_log();
    if (!log_failed_ && fsync(fileno(log_->getFilePtr())) != 0 && errno != EINVAL && errno != EROFS)
      fail_log(errno);
    if (!log_failed_) {  // confirmed on disk
      logged_.fetch_add(log_pending_);
      log_pending_ = 0;
    }
    log_.reset();  // closes the file
  }
}

void LcmBridge::flush_log() {
  if (!log_ || log_failed_) return;
  std::FILE* f = log_->getFilePtr();
  if (std::fflush(f) != 0 || std::ferror(f)) {
    fail_log(errno);
    return;
  }
  logged_.fetch_add(log_pending_);
  log_pending_ = 0;
}

void LcmBridge::fail_log(int error) {
  if (log_failed_) return;
  log_failed_ = true;
  log_errors_.fetch_add(log_pending_);  // written into the buffer, never reached the file
  log_pending_ = 0;
  std::snprintf(log_error_, sizeof(log_error_), "log '%s': %s (logging stopped; %llu events written)",
                options_.log_path.c_str(), std::strerror(error),
                static_cast<unsigned long long>(logged_.load()));
  std::fprintf(stderr, "quadctl: %s\n", log_error_);
  quadctl_lcm::status_t st{};  // on the network only: the log is what failed
  to_message(bridge_event(Severity::Fault, "log_error", log_error_), st);
  send(channels::kStatus, st, true, false);
}

bool LcmBridge::latest_commands(CommandState& out) { return commands_.read(out); }
bool LcmBridge::next_push(PushRequest& out) { return pushes_.try_pop(out); }
// The element first, then its tag: once the publish thread sees the tag, the element is there.
bool LcmBridge::push_telemetry(const Telemetry& t, bool retry) {
  return telemetry_.try_push(t, !retry) && push_order_.try_push(Pushed::Telemetry);
}
bool LcmBridge::push_robot_state(const RobotState& s, bool retry) {
  return robot_states_.try_push(s, !retry) && push_order_.try_push(Pushed::RobotState);
}
bool LcmBridge::push_status(const StatusEvent& e, bool retry) {
  return status_.try_push(e, !retry) && push_order_.try_push(Pushed::Status);
}
bool LcmBridge::push_link_health(double time, const char* backend, const LinkHealth& h) {
  LinkReport r;
  r.time = time;
  std::snprintf(r.backend, sizeof(r.backend), "%s", backend);
  r.health = h;
  return link_.try_push(r) && push_order_.try_push(Pushed::Link);
}

LcmBridgeStats LcmBridge::stats() const {
  LcmBridgeStats s;
  s.received = received_.load();
  s.accepted = accepted_.load();
  s.rejected = rejected_.load();
  s.suppressed_status = suppressed_status_.load();
  s.dropped_telemetry = telemetry_.dropped();
  s.dropped_robot_state = robot_states_.dropped();
  s.dropped_status = status_.dropped() + rx_status_.dropped();
  s.published = published_.load();
  s.publish_errors = publish_errors_.load();
  s.logged = logged_.load();
  s.log_errors = log_errors_.load();
  s.unlogged_oversize = unlogged_oversize_.load();
  s.unlogged_ring_full = unlogged_ring_full_.load();
  s.log_size_limited = log_size_limited_.load();
  s.log_skipped = log_skipped_.load();
  s.log_bytes = log_bytes_.load();
  s.other_instance_commands = other_instance_.load();
  return s;
}

void LcmBridge::receive_loop() {
  while (!stop_receive_.load()) {
    if (lcm_->handleTimeout(20) < 0) {  // error: do not spin
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    report_suppressed(false);  // a window that ended with no new message
  }
  report_suppressed(true);
}

void LcmBridge::queue_raw(const lcm::ReceiveBuffer* rbuf, int channel_index) {
  if (!rx_raw_) return;
  if (rbuf->data_size > static_cast<uint32_t>(kMaxRawCommandBytes)) {  // no legal command is this big
    unlogged_oversize_.fetch_add(1);
    return;
  }
  RawCommand& raw = *rx_scratch_;
  raw.channel = channel_index;
  raw.timestamp = rbuf->recv_utime;
  raw.size = static_cast<int>(rbuf->data_size);
  std::memcpy(raw.data, rbuf->data, rbuf->data_size);
  if (!rx_raw_->try_push(raw)) unlogged_ring_full_.fetch_add(1);
}

StatusEvent LcmBridge::bridge_event(Severity severity, const char* code, const std::string& text) const {
  StatusEvent e;
  e.time = last_time_.load();  // the controller's last time and mode the publish thread saw
  e.severity = severity;
  e.mode = static_cast<ControlMode>(last_mode_.load());
  copy_text(e.code, sizeof e.code, code);
  copy_text(e.text, sizeof e.text, text);
  return e;
}

namespace {
constexpr auto kRejectWindow = std::chrono::seconds(1);
constexpr std::size_t kMaxRepeatedKinds = 16;  // distinct reasons tracked at once
}  // namespace

void LcmBridge::reject(const std::string& channel, const std::string& why) {
  rejected_.fetch_add(1);
  const std::string text = channel + ": " + why;
  const auto now = std::chrono::steady_clock::now();
  report_suppressed(false);
  for (RepeatedRejection& r : repeated_)
    if (r.text == text) {  // seen within the window: count it
      ++r.more;
      suppressed_status_.fetch_add(1);
      return;
    }
  if (repeated_.size() < kMaxRepeatedKinds) repeated_.push_back({text, now, 0});
  rx_status_.try_push(bridge_event(Severity::Warning, "bad_command", text));
}

// Received commands the log missed since the last report: one warning status event (published
// and logged), at most once a second, and a last one at stop.
void LcmBridge::report_unlogged() {
  const uint64_t oversize = unlogged_oversize_.load(), ring = unlogged_ring_full_.load();
  const uint64_t total = oversize + ring;
  if (total == unlogged_reported_) return;
  const uint64_t now = total - unlogged_reported_;
  unlogged_reported_ = total;
  const StatusEvent e =
      bridge_event(Severity::Warning, "command_log_drop",
                   std::to_string(now) + " received commands not in the log (" + std::to_string(total) +
                       " so far: " + std::to_string(oversize) + " over 2048 bytes, " + std::to_string(ring) +
                       " while the log writer was behind)");
  lcmt::status_t st{};
  to_message(e, st);
  send(channels::kStatus, st, true);
}

void LcmBridge::report_suppressed(bool all) {
  const auto now = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < repeated_.size();) {
    RepeatedRejection& r = repeated_[i];
    if (!all && now - r.since < kRejectWindow) {
      ++i;
      continue;
    }
    if (r.more > 0) {
      const double seconds = std::chrono::duration<double>(now - r.since).count();
      char head[64];
      std::snprintf(head, sizeof head, "%llu more in %.1f s, as ", static_cast<unsigned long long>(r.more),
                    seconds);
      rx_status_.try_push(bridge_event(Severity::Warning, "bad_command", head + r.text));
    }
    repeated_.erase(repeated_.begin() + static_cast<long>(i));
  }
}

bool LcmBridge::for_another_instance(int64_t target) {
  if (target == 0 || target == options_.instance_id) return false;
  other_instance_.fetch_add(1);
  return true;
}

void LcmBridge::on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  received_.fetch_add(1);
  int index = -1;
  for (int i = 0; i < kNumCommandChannels; ++i)
    if (channel == kCommandChannels[i]) index = i;
  if (index < 0) return;  // not subscribed
  queue_raw(rbuf, index);

  std::string why;
  switch (index) {
    case kVel: {
      lcmt::velocity_command_t m{};
      why = decode(rbuf, m);
      if (why.empty() && for_another_instance(m.target)) return;
      if (why.empty()) why = check_command(m, options_.limits);
      if (why.empty()) {
        merged_.velocity << m.vx, m.vy, m.wz;
        ++merged_.velocity_seq;
      }
      break;
    }
    case kMode: {
      lcmt::mode_command_t m{};
      why = decode(rbuf, m);
      if (why.empty() && for_another_instance(m.target)) return;
      if (why.empty()) why = check_command(m);
      if (why.empty()) {
        merged_.mode = static_cast<ModeRequest>(m.mode);
        ++merged_.mode_seq;
        if (merged_.mode == ModeRequest::EStop) ++merged_.estop_seq;  // latched for the controller
      }
      break;
    }
    case kPath: {
      lcmt::path_command_t m{};
      why = precheck_path(rbuf);
      if (why.empty()) why = decode(rbuf, m);
      if (why.empty() && for_another_instance(m.target)) return;
      if (why.empty()) why = check_command(m, options_.limits);
      if (why.empty()) {
        merged_.path = to_path_spec(m);
        ++merged_.path_seq;
      }
      break;
    }
    case kPush: {  // not a state: each accepted push is queued once for the loop
      lcmt::push_command_t m{};
      why = decode(rbuf, m);
      if (why.empty() && for_another_instance(m.target)) return;
      if (why.empty()) why = check_command(m);
      if (why.empty()) {
        PushRequest p;
        for (int k = 0; k < 3; ++k) p.force[k] = m.force[k];
        p.duration = m.duration;
        if (!pushes_.try_push(p, false))
          why =
              "push command: " + std::to_string(kPushCapacity) + " pushes already wait for the control loop";
      }
      if (why.empty()) {
        accepted_.fetch_add(1);
        return;
      }
      break;
    }
    case kParams: {
      lcmt::parameter_command_t m{};
      why = decode(rbuf, m);
      if (why.empty() && for_another_instance(m.target)) return;
      if (why.empty()) why = check_command(m, options_.limits);
      if (why.empty()) {
        merge_parameters(m, merged_.params);
        ++merged_.params_seq;
      }
      break;
    }
  }
  if (!why.empty()) {
    reject(channel, why);
    return;
  }
  accepted_.fetch_add(1);
  commands_.write(merged_);
}

void LcmBridge::write_log(const char* channel, const void* data, int size, int64_t timestamp) {
  if (!log_) return;
  lcm::LogEvent& ev = log_event_;  // reused: keeps its channel string's storage
  ev.eventnum = 0;                 // set by LogFile
  ev.timestamp = timestamp;
  ev.channel = channel;
  ev.datalen = size;
  ev.data = const_cast<void*>(data);
  if (log_failed_) {
    log_errors_.fetch_add(1);
    return;
  }
  if (log_size_limited_.load()) {
    log_skipped_.fetch_add(1);
    return;
  }
  // An LCM log event: 28 bytes of header (sync word, event number, time stamp, the two lengths),
  // the channel name, the data.
  const uint64_t bytes = 28 + std::strlen(channel) + static_cast<uint64_t>(size);
  constexpr uint64_t kReserve = 512;  // room for the last status event
  if (options_.log_max_bytes > 0 && log_bytes_.load() + bytes + kReserve > options_.log_max_bytes) {
    log_size_limited_.store(true);
    log_skipped_.fetch_add(1);
    char text[kStatusTextSize];
    std::snprintf(text, sizeof text,
                  "log '%s' reached --log-max-size (%llu bytes): logging stopped, the run goes on",
                  options_.log_path.c_str(), static_cast<unsigned long long>(options_.log_max_bytes));
    std::fprintf(stderr, "quadctl: %s\n", text);
    lcmt::status_t st{};
    to_message(bridge_event(Severity::Warning, "log_size_limit", text), st);
    st.instance = options_.instance_id;
    const int n = st.getEncodedSize();
    std::vector<uint8_t> buf(n);  // the publish thread, once
    st.encode(buf.data(), 0, n);
    lcm_->publish(channels::kStatus, buf.data(), n);
    ev.channel = channels::kStatus;
    ev.datalen = n;
    ev.data = buf.data();
    ev.timestamp = options_.log_message_time ? st.utime : wall_utime();
    if (log_->writeEvent(&ev) == 0) {
      ++log_pending_;
      log_bytes_.fetch_add(28 + std::strlen(channels::kStatus) + n);
    } else {
      log_errors_.fetch_add(1);
      fail_log(errno);
    }
    return;
  }
  if (log_->writeEvent(&ev) == 0) {
    log_bytes_.fetch_add(bytes);
    ++log_pending_;  // counted as logged once flushed
  } else {
    log_errors_.fetch_add(1);
    fail_log(errno);
  }
}

template <class Msg>
void LcmBridge::send(const char* channel, Msg& msg, bool to_network, bool to_log) {
  msg.instance = options_.instance_id;
  const int n = msg.getEncodedSize();
  if (encode_buffer_.size() < std::size_t(n)) encode_buffer_.resize(n);
  if (msg.encode(encode_buffer_.data(), 0, n) != n) {
    publish_errors_.fetch_add(1);
    return;
  }
  if (to_network) {
    if (lcm_->publish(channel, encode_buffer_.data(), n) == 0) published_.fetch_add(1);
    else publish_errors_.fetch_add(1);
  }
  if (to_log)
    write_log(channel, encode_buffer_.data(), n, options_.log_message_time ? msg.utime : wall_utime());
}

void LcmBridge::publish_loop() {
  auto t = std::make_unique<Telemetry>();
  auto s = std::make_unique<RobotState>();
  auto raw = std::make_unique<RawCommand>();
  StatusEvent e;
  Pushed which{};
  lcmt::controller_state_t cs{};
  lcmt::timing_t tm{};
  lcmt::body_estimate_t be{};
  lcmt::robot_state_t rs{};
  lcmt::status_t st{};
  lcmt::link_health_t lh{};
  LinkReport link;
  const int decimation = options_.publish_decimation;
  auto last_flush = std::chrono::steady_clock::now();

  for (;;) {
    // Read the flag first: whatever was queued before stop() is still sent.
    const bool stopping = stop_publish_.load();
    bool any = false;
    while (rx_raw_ && rx_raw_->try_pop(*raw)) {
      any = true;
      // With message time stamps (simulated runs) a received command is stamped with the
      // controller time it arrived at, so the log's clock stays one clock.
      write_log(kCommandChannels[raw->channel], raw->data, raw->size,
                options_.log_message_time ? static_cast<int64_t>(std::llround(last_time_.load() * 1e6))
                                          : raw->timestamp);
    }
    // The control thread's messages in the order it pushed them (a simulated run gives the
    // same log every time).
    while (push_order_.try_pop(which)) {
      any = true;
      switch (which) {
        case Pushed::Status:
          status_.try_pop(e);
          to_message(e, st);
          send(channels::kStatus, st, true);
          break;
        case Pushed::Link:
          link_.try_pop(link);
          to_message(link.time, link.backend, link.health, lh);
          send(channels::kLink, lh, true);
          break;
        case Pushed::RobotState:
          robot_states_.try_pop(*s);
          to_message(*s, rs);
          send(channels::kRobotState, rs, robot_state_count_++ % decimation == 0,
               log_robot_count_++ % options_.log_every_robot_state == 0);
          break;
        case Pushed::Telemetry: {
          telemetry_.try_pop(*t);
          last_time_.store(t->time);
          last_mode_.store(static_cast<uint8_t>(t->mode));
          to_message(*t, cs);
          const bool cs_to_network = telemetry_count_++ % decimation == 0;
          const bool cs_to_log = log_controller_count_++ % options_.log_every_controller_state == 0;
          if (options_.log_timing) {
            send(channels::kControllerState, cs, cs_to_network, cs_to_log);
          } else {  // measured timing to the network, zeros to the log (deterministic logs)
            if (cs_to_network) send(channels::kControllerState, cs, true, false);
            cs.compute_time = 0.0;
            cs.period_error = 0.0;
            if (cs_to_log) send(channels::kControllerState, cs, false, true);
          }
          if (t->has_estimate) {  // the estimator's tick, right after the controller's
            to_message(*t, be);
            send(channels::kEstimate, be, estimate_count_++ % decimation == 0,
                 log_estimate_count_++ % options_.log_every_estimate == 0);
          }
          to_message(*t, tm);
          send(channels::kTiming, tm, true,
               options_.log_timing && log_timing_count_++ % options_.log_every_timing == 0);
          break;
        }
      }
    }
    while (rx_status_.try_pop(e)) {  // the receive thread's events (rejected commands)
      any = true;
      to_message(e, st);
      send(channels::kStatus, st, true);
    }
    const auto now = std::chrono::steady_clock::now();
    if (log_ && now - last_flush > std::chrono::seconds(1)) {
      report_unlogged();
      flush_log();
      last_flush = now;
    }
    if (stopping) {
      report_unlogged();
      break;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

}  // namespace quadctl

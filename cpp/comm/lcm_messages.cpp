#include "comm/lcm_messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>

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

template <class Msg>
std::string decode_whole(const lcm::ReceiveBuffer* rbuf, Msg& m) {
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
  static const int fixed = lcmt::path_command_t{}.getEncodedSize();  // num_waypoints = 0
  const int n = static_cast<int>(rbuf->data_size);
  const auto* p = static_cast<const uint8_t*>(rbuf->data);
  if (n < 8 || read_be64(p) != static_cast<uint64_t>(lcmt::path_command_t::getHash()))
    return "not a path_command_t (fingerprint mismatch or truncated, " + std::to_string(n) + " bytes)";
  if (n < fixed) return "cannot decode a path_command_t from " + std::to_string(n) + " bytes (truncated)";
  // num_waypoints: the last fixed-size field, big-endian int32 (lcm_types/path_command_t.lcm).
  const uint8_t* c = p + fixed - 4;
  const int32_t count = static_cast<int32_t>((uint32_t(c[0]) << 24) | (uint32_t(c[1]) << 16) |
                                             (uint32_t(c[2]) << 8) | uint32_t(c[3]));
  if (count < 0 || count > kMaxWaypoints)  // in the words of check_path_command
    return "path command: num_waypoints = " + std::to_string(count) + " is outside [0, " +
           std::to_string(kMaxWaypoints) + "]";
  const long expected = fixed + 16L * count;
  if (n != expected)
    return std::to_string(n) + " bytes but a path_command_t with " + std::to_string(count) +
           " waypoints has " + std::to_string(expected) + (n < expected ? " (truncated)" : "");
  return {};
}

template <std::size_t N>
std::string text_of(const char (&a)[N]) {
  return std::string(a, strnlen(a, N));
}

}  // namespace

int64_t utime_of(double t) { return static_cast<int64_t>(std::llround(t * 1e6)); }

// ---- decoding -------------------------------------------------------------------------------------

std::string decode(const lcm::ReceiveBuffer* rbuf, lcmt::velocity_command_t& m) {
  return decode_whole(rbuf, m);
}
std::string decode(const lcm::ReceiveBuffer* rbuf, lcmt::mode_command_t& m) { return decode_whole(rbuf, m); }
std::string decode(const lcm::ReceiveBuffer* rbuf, lcmt::parameter_command_t& m) {
  return decode_whole(rbuf, m);
}
std::string decode(const lcm::ReceiveBuffer* rbuf, lcmt::push_command_t& m) { return decode_whole(rbuf, m); }
std::string decode(const lcm::ReceiveBuffer* rbuf, lcmt::path_command_t& m) {
  std::string why = precheck_path(rbuf);
  if (why.empty()) why = decode_whole(rbuf, m);
  return why;
}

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

RobotState robot_state_from_message(const lcmt::robot_state_t& m) {
  RobotState s;
  s.time = static_cast<double>(m.utime) * 1e-6;
  for (int j = 0; j < kNumJoints; ++j) {
    s.q[j] = m.q[j];
    s.dq[j] = m.dq[j];
    s.tau[j] = m.tau[j];
    s.tau_peak[j] = std::abs(m.tau[j]);
  }
  s.imu.orientation =
      Eigen::Quaterniond(m.imu_quaternion[0], m.imu_quaternion[1], m.imu_quaternion[2], m.imu_quaternion[3]);
  for (int i = 0; i < 3; ++i) {
    s.imu.gyro[i] = m.imu_gyro[i];
    s.imu.accelerometer[i] = m.imu_accelerometer[i];
    s.base_position[i] = m.base_position[i];
    s.base_linear_velocity[i] = m.base_linear_velocity[i];
    s.base_angular_velocity[i] = m.base_angular_velocity[i];
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    s.foot_contact[leg] = m.foot_contact[leg];
    s.foot_force[leg] = m.foot_force[leg];
  }
  s.has_ground_truth = m.has_ground_truth;
  s.base_orientation = Eigen::Quaterniond(m.base_orientation[0], m.base_orientation[1], m.base_orientation[2],
                                          m.base_orientation[3]);
  return s;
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

}  // namespace quadctl

#include "control/command_checks.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/reference_paths.hpp"

namespace quadctl {

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// "" if finite, else "<name> = nan is not finite".
std::string finite(const char* name, double v) {
  return std::isfinite(v) ? std::string() : std::string(name) + " = " + num(v) + " is not finite";
}

std::string within(const char* name, double v, double max_abs, const char* unit) {
  if (std::string f = finite(name, v); !f.empty()) return f;
  if (std::abs(v) > max_abs)
    return std::string(name) + " = " + num(v) + " " + unit + " exceeds the limit " + num(max_abs) + " " +
           unit;
  return {};
}

}  // namespace

CommandLimits command_limits(const Eigen::Vector3d& max_velocity) {
  if (!max_velocity.allFinite() || (max_velocity.array() < 0.0).any())
    throw std::invalid_argument("command limits: max_velocity must be finite and >= 0");
  CommandLimits l;
  l.max_vx = max_velocity[0];
  l.max_vy = max_velocity[1];
  l.max_wz = max_velocity[2];
  // The robot faces the way it walks (Eq. 46): it follows a path at v_x, so a path may not ask for
  // more than max_vx (hypot(vx, vy) let a 0.45 m/s line through, trailed by 0.78 m).
  l.max_path_speed = max_velocity[0];
  return l;
}

std::array<ParameterRange, kNumParameters> parameter_ranges(const CommandLimits& lim) {
  return {{
      {"step_height", lim.min_step_height, lim.max_step_height, false, false, "m"},
      {"occupancy", lim.min_occupancy, lim.max_occupancy, true, true, ""},
      {"stiffness", 0.0, lim.max_stiffness, true, false, "N/m"},
      {"damping", 0.0, lim.max_damping, false, false, "N s/m"},
      {"k_x", 0.0, lim.max_body_gain, true, false, "1/s"},
      {"k_y", 0.0, lim.max_body_gain, true, false, "1/s"},
      {"k_theta", 0.0, lim.max_body_gain, true, false, "1/s"},
  }};
}

std::string interval_text(const ParameterRange& r) {
  return std::string(r.lo_open ? "(" : "[") + num(r.lo) + ", " + num(r.hi) + (r.hi_open ? ")" : "]");
}

std::string check_velocity_command(double vx, double vy, double wz, const CommandLimits& lim) {
  for (const std::string& e : {within("vx", vx, lim.max_vx, "m/s"), within("vy", vy, lim.max_vy, "m/s"),
                               within("wz", wz, lim.max_wz, "rad/s")})
    if (!e.empty()) return "velocity command: " + e;
  return {};
}

std::string check_push_command(double fx, double fy, double fz, double duration) {
  for (const std::string& e : {within("fx", fx, kMaxPushForce, "N"), within("fy", fy, kMaxPushForce, "N"),
                               within("fz", fz, kMaxPushForce, "N")})
    if (!e.empty()) return "push command: " + e;
  if (std::string f = finite("duration", duration); !f.empty()) return "push command: " + f;
  if (!(duration > 0.0 && duration <= kMaxPushDuration))
    return "push command: duration = " + num(duration) + " s is outside (0, " + num(kMaxPushDuration) + "] s";
  return {};
}

std::string check_mode_request(int mode) {
  if (mode < static_cast<int>(ModeRequest::Stand) || mode > static_cast<int>(ModeRequest::Resume))
    return "mode command: unknown mode " + std::to_string(mode) +
           " (1 stand, 2 walk, 3 trot, 4 lie down, 5 e-stop, 6 resume)";
  return {};
}

std::string check_path_command(const PathCommand& m, const CommandLimits& lim) {
  const std::string what = "path command: ";
  if (m.num_waypoints < 0 || m.num_waypoints > kMaxWaypoints ||
      m.waypoints_x.size() != std::size_t(m.num_waypoints) ||
      m.waypoints_y.size() != std::size_t(m.num_waypoints))
    return what + "num_waypoints = " + std::to_string(m.num_waypoints) + " is outside [0, " +
           std::to_string(kMaxWaypoints) + "]";
  for (const std::string& e :
       {finite("p0", m.p0), finite("p1", m.p1), finite("p2", m.p2), finite("origin[0]", m.origin[0]),
        finite("origin[1]", m.origin[1]), finite("rotation", m.rotation)})
    if (!e.empty()) return what + e;
  for (int i = 0; i < m.num_waypoints; ++i) {
    const Eigen::Vector2d w(m.waypoints_x[i], m.waypoints_y[i]);
    if (!w.allFinite()) return what + "waypoint " + std::to_string(i) + " is not finite";
    if (w.norm() > lim.max_path_extent)
      return what + "waypoint " + std::to_string(i) + " is " + num(w.norm()) +
             " m from the origin, more than the limit " + num(lim.max_path_extent) + " m";
  }
  if (m.origin.norm() > lim.max_path_extent)
    return what + "origin is " + num(m.origin.norm()) + " m away, more than the limit " +
           num(lim.max_path_extent) + " m";
  if (m.type != static_cast<int>(PathType::Waypoints) && m.num_waypoints != 0)
    return what + "path type " + std::to_string(m.type) + " takes no waypoints, got " +
           std::to_string(m.num_waypoints);
  auto too_fast = [&](double peak) {
    return std::abs(peak) > lim.max_path_speed
               ? what + "peak speed " + num(std::abs(peak)) + " m/s exceeds the limit " +
                     num(lim.max_path_speed) + " m/s"
               : std::string();
  };
  auto too_big = [&](const char* name, double size) {
    return std::abs(size) > lim.max_path_extent
               ? what + name + " " + num(size) + " m exceeds the limit " + num(lim.max_path_extent) + " m"
               : std::string();
  };
  // The robot turns with the path's tangent: its peak rate within |omega_z| (the designer's check).
  auto too_sharp = [&](double peak_rate) {
    return peak_rate > lim.max_wz ? what + "peak turn rate " + num(peak_rate) + " rad/s exceeds the limit " +
                                        num(lim.max_wz) + " rad/s"
                                  : std::string();
  };
  // The core's constructors check their own parameters.
  try {
    const PathPlacement place{m.origin, m.rotation};
    switch (m.type) {
      case static_cast<int>(PathType::None): return what + "type NONE is not a path";
      case static_cast<int>(PathType::Lemniscate): {
        LemniscatePath path(m.p0, m.p1, m.p2, place);
        if (std::string e = too_big("half length", m.p0 / 2.0); !e.empty()) return e;
        if (std::string e = too_fast(m.p0 / 2.0 * m.p1); !e.empty())
          return e;  // |dp/dt| peaks at the tips: a |omega|
        // The tangent's rate over one loop, sampled (it peaks near the lobes' tips).
        constexpr int kSamples = 4000;
        const double dt = path.duration() / kSamples;
        double peak = 0.0, last = NAN;
        for (int i = 0; i <= kSamples; ++i) {
          const Eigen::Vector2d v = path.sample(i * dt).velocity;
          const double heading = std::atan2(v.y(), v.x());
          if (std::isfinite(last))
            peak = std::max(peak, std::abs(std::remainder(heading - last, 2.0 * M_PI)) / dt);
          last = heading;
        }
        return too_sharp(peak);
      }
      case static_cast<int>(PathType::Circle): {
        CirclePath path(m.p0, m.p1, m.p2, place);
        if (std::string e = too_big("radius", m.p0); !e.empty()) return e;
        if (std::string e = too_fast(m.p1); !e.empty()) return e;
        return too_sharp(std::abs(m.p1) / m.p0);  // |v| / r
      }
      case static_cast<int>(PathType::Line): {
        LinePath path(m.p0, place);
        return too_fast(m.p0);
      }
      case static_cast<int>(PathType::Waypoints): {
        std::array<Eigen::Vector2d, kMaxWaypoints> w;
        for (int i = 0; i < m.num_waypoints; ++i) w[i] << m.waypoints_x[i], m.waypoints_y[i];
        WaypointPath path(w.data(), m.num_waypoints, m.p0);
        return too_fast(m.p0);
      }
      default:
        return what + "unknown path type " + std::to_string(m.type) +
               " (0 none, 1 lemniscate, 2 circle, 3 line, 4 waypoints)";
    }
  } catch (const std::invalid_argument& e) {
    return what + e.what();
  }
}

std::string check_parameter_update(const ParameterUpdate& p, const CommandLimits& lim) {
  const std::string what = "parameter command: ";
  const double values[kNumParameters] = {p.step_height, p.occupancy, p.stiffness, p.damping,
                                         p.k_x,         p.k_y,       p.k_theta};
  const auto ranges = parameter_ranges(lim);
  int set = 0;
  for (int i = 0; i < kNumParameters; ++i) {
    const ParameterRange& f = ranges[i];
    const double v = values[i];
    if (std::isnan(v)) continue;  // unchanged
    ++set;
    if (!std::isfinite(v)) return what + f.name + " = " + num(v) + " is not finite";
    const bool below = f.lo_open ? !(v > f.lo) : !(v >= f.lo);
    const bool above = f.hi_open ? !(v < f.hi) : !(v <= f.hi);
    if (below || above)
      return what + f.name + " = " + num(v) + (*f.unit ? " " : "") + f.unit + " is outside " +
             interval_text(f);
  }
  if (set == 0) return what + "every field is NaN (nothing to change)";
  return {};
}

std::string check_path_spec(const PathSpec& spec, const CommandLimits& lim) {
  PathCommand c;
  c.type = static_cast<int>(spec.type);
  c.p0 = spec.p0;
  c.p1 = spec.p1;
  c.p2 = spec.p2;
  c.origin = spec.origin;
  c.rotation = spec.rotation;
  c.num_waypoints = spec.num_waypoints;
  for (int i = 0; i < spec.num_waypoints && i < kMaxWaypoints; ++i) {
    c.waypoints_x.push_back(spec.waypoints[i].x());
    c.waypoints_y.push_back(spec.waypoints[i].y());
  }
  return check_path_command(c, lim);
}

}  // namespace quadctl

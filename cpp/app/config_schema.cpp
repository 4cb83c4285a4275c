#include "app/config_schema.hpp"

#include <string>

namespace quadctl {

const schema::Section<QuadctlConfig>& model_schema() {
  using Q = QuadctlConfig;
  static const schema::Section<Q> section{
      "model",
      {
          schema::plain<&Q::urdf_path>("urdf", "the controller's model, relative to the config file"),
          schema::plain<&Q::mjcf_path>("mjcf", "MuJoCo's scene, relative to the config file"),
          schema::number<&Q::rotor_armature>(
              "rotor_armature", closed(0.0, 1.0), "kg m^2",
              "reflected rotor inertia N^2 I_rotor (hip, thigh, calf) added to M(q); the MJCF's armature"),
      }};
  return section;
}

static_assert(kMaxWaypoints == 64, "the help of path.points names it");

const std::vector<PathVariant>& path_schema() {
  using P = PathConfig;
  using schema::number;
  const auto from_start = schema::plain<&P::from_start>(
      "from_start", "ours: placed at the robot, tangent to its heading, when walking starts");
  static const std::vector<PathVariant> variants{
      {PathType::Lemniscate,
       "lemniscate",
       {"path",
        {from_start,
         number<&P::spec, &PathSpec::p0>("length", open_closed(0.0, 100.0), "m", "tip to tip (paper: 2 m)"),
         number<&P::spec, &PathSpec::p1>("angular_speed", closed(-10.0, 10.0), "rad/s",
                                         "rate of its angle parameter, not 0 (paper: 15 deg/s)"),
         number<&P::spec, &PathSpec::p2>("start_phase", closed(-100.0, 100.0), "rad",
                                         "ours: its angle at t = 0; pi/2 = the centre crossing")}}},
      {PathType::Circle,
       "circle",
       {"path",
        {from_start,
         number<&P::spec, &PathSpec::p0>("radius", open_closed(0.0, 100.0), "m", "the circle's radius"),
         number<&P::spec, &PathSpec::p1>("speed", closed(-5.0, 5.0), "m/s",
                                         "along it, not 0 (negative: clockwise)"),
         number<&P::spec, &PathSpec::p2>("start_angle", closed(-100.0, 100.0), "rad",
                                         "the angle at t = 0")}}},
      {PathType::Line,
       "line",
       {"path",
        {from_start, number<&P::spec, &PathSpec::p0>("speed", closed(0.0, 5.0), "m/s", "straight ahead")}}},
      {PathType::Waypoints,
       "waypoints",
       {"path",
        {from_start,
         number<&P::spec, &PathSpec::p0>("speed", open_closed(0.0, 5.0), "m/s", "along the polyline")}},
       {{"points", "list of [x, y]", kWaypointRange, "m", "2 to 64 points of the polyline, in order"}}},
  };
  return variants;
}

const char* path_type_names() { return "lemniscate | circle | line | waypoints"; }

}  // namespace quadctl

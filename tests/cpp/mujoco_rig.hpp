// The MuJoCo backend tests' rig, shared by test_mujoco_backend.cpp (the motor law on a tiny model,
// load errors) and test_mujoco_backend_go1.cpp (the real Go1 scene): the scene's path, a tiny
// inline MJCF with the Go1's names, joint addresses by name, the Go1 motor law written out, and a
// test state of every joint.
#pragma once

#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/source_dir.hpp"
#include "backends/mujoco/mujoco_backend.hpp"

namespace quadctl {
namespace test {

inline const std::string kRepo = quadctl::source_dir();
inline const std::string kScene = kRepo + "/models/go1/scene.xml";
inline constexpr double kTinyLimit[3] = {5.0, 7.0, 9.0};  // tiny model forcerange: hip, thigh, calf [Nm]

inline std::string sdk_name(int i, const char* suffix = "") {
  return std::string(leg_name(i / 3)) + "_" + joint_suffix(i % 3) + suffix;
}

inline std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// A minimal MJCF with the Go1's names: a free trunk, four legs of three hinges (one point mass
// each), torque motors with forcerange 5 / 7 / 9 Nm (no ctrlrange), the IMU and touch sensors.
// No contacts. `body_order` = the order the legs' bodies are declared in (so qpos order differs
// from the SDK order); the actuators follow `actuator_order` (the SDK order unless a test breaks it).
inline std::string tiny_mjcf(const std::vector<int>& body_order = {0, 1, 2, 3},
                             std::vector<int> actuator_order = {}, double gravity_z = 0.0) {
  if (actuator_order.empty())
    for (int i = 0; i < kNumJoints; ++i) actuator_order.push_back(i);
  std::ostringstream x;
  x << "<mujoco model=\"tiny_go1\">\n"
       "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
       "  <option timestep=\"0.0005\" gravity=\"0 0 "
    << gravity_z
    << "\"/>\n"
       "  <default><geom type=\"sphere\" size=\"0.02\" contype=\"0\" conaffinity=\"0\"/>"
       "<joint armature=\"0.01\"/></default>\n"
       "  <worldbody>\n    <body name=\"trunk\" pos=\"0 0 1\">\n      <freejoint/>\n"
       "      <geom type=\"box\" size=\"0.2 0.05 0.05\" mass=\"5\"/>\n      <site name=\"imu\"/>\n";
  for (int leg : body_order) {
    const std::string L = leg_name(leg);
    const double sx = (leg < 2) ? 0.2 : -0.2, sy = (leg % 2 == 0) ? -1.0 : 1.0;
    x << "      <body name=\"" << L << "_hip\" pos=\"" << sx << " " << 0.05 * sy << " 0\">\n"
      << "        <joint name=\"" << L << "_hip_joint\" axis=\"1 0 0\"/>\n"
      << "        <geom pos=\"0 " << 0.08 * sy << " 0\" mass=\"0.5\"/>\n"
      << "        <body name=\"" << L << "_thigh\" pos=\"0 " << 0.08 * sy << " 0\">\n"
      << "          <joint name=\"" << L << "_thigh_joint\" axis=\"0 1 0\"/>\n"
      << "          <geom pos=\"0 0 -0.1\" mass=\"0.6\"/>\n"
      << "          <body name=\"" << L << "_calf\" pos=\"0 0 -0.2\">\n"
      << "            <joint name=\"" << L << "_calf_joint\" axis=\"0 1 0\"/>\n"
      << "            <geom pos=\"0 0 -0.1\" mass=\"0.2\"/>\n"
      << "            <site name=\"" << L << "_foot\" pos=\"0 0 -0.2\" size=\"0.025\"/>\n"
      << "          </body>\n        </body>\n      </body>\n";
  }
  x << "    </body>\n  </worldbody>\n  <actuator>\n";
  for (int i : actuator_order)
    x << "    <motor name=\"" << sdk_name(i) << "\" joint=\"" << sdk_name(i, "_joint")
      << "\" gear=\"1\" forcerange=\"" << -kTinyLimit[i % 3] << " " << kTinyLimit[i % 3] << "\"/>\n";
  x << "  </actuator>\n  <sensor>\n"
       "    <framequat name=\"imu_quat\" objtype=\"site\" objname=\"imu\"/>\n"
       "    <gyro name=\"imu_gyro\" site=\"imu\"/>\n    <accelerometer name=\"imu_acc\" site=\"imu\"/>\n";
  for (int leg = 0; leg < kNumLegs; ++leg)
    x << "    <touch name=\"" << leg_name(leg) << "_touch\" site=\"" << leg_name(leg) << "_foot\"/>\n";
  x << "  </sensor>\n</mujoco>\n";
  return x.str();
}

inline int qadr(const mjModel* m, const std::string& joint) {
  const int j = mj_name2id(m, mjOBJ_JOINT, joint.c_str());
  return j < 0 ? -1 : m->jnt_qposadr[j];
}
inline int dadr(const mjModel* m, const std::string& joint) {
  const int j = mj_name2id(m, mjOBJ_JOINT, joint.c_str());
  return j < 0 ? -1 : m->jnt_dofadr[j];
}

// Joint state set by joint name (SDK index i -> name), then the derived quantities recomputed.
inline void set_joints(MujocoBackend& b, const std::array<double, kNumJoints>& q,
                       const std::array<double, kNumJoints>& dq) {
  const mjModel* m = b.model();
  mjData* d = b.data();
  for (int i = 0; i < kNumJoints; ++i) {
    d->qpos[qadr(m, sdk_name(i, "_joint"))] = q[i];
    d->qvel[dadr(m, sdk_name(i, "_joint"))] = dq[i];
  }
  mj_forward(m, d);
}

// The Go1 motor law written out independently: sentinels switch a term off, then the torque limit.
inline double go1_law(const MotorCommand& c, double q, double dq, double limit) {
  double tau = c.tau;
  if (c.q != kPosStopF) tau += c.kp * (c.q - q);
  if (c.dq != kVelStopF) tau += c.kd * (c.dq - dq);
  return std::max(-limit, std::min(limit, tau));
}

// A test state of the tiny model: every joint at its own angle and speed.
inline std::array<double, kNumJoints> test_q() {
  std::array<double, kNumJoints> q{};
  for (int i = 0; i < kNumJoints; ++i) q[i] = -0.4 + 0.07 * i;
  return q;
}
inline std::array<double, kNumJoints> test_dq() {
  std::array<double, kNumJoints> dq{};
  for (int i = 0; i < kNumJoints; ++i) dq[i] = 0.25 - 0.045 * i;
  return dq;
}

}  // namespace test
}  // namespace quadctl

// The simulated world (backends/mujoco/sim_world.hpp, docs/terrain-and-pushes.md) on the shipped Go1
// scenes: the terrains are where their settings put them (MuJoCo's own ray cast finds their
// surface), the foot-ground friction and the payload act, and a push gives the impulse F dt.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <cmath>
#include <string>

#include "app/allocation_counter.hpp"
#include "app/source_dir.hpp"
#include "backends/mujoco/mujoco_backend.hpp"

using namespace quadctl;

namespace {

const std::string kModels = std::string(quadctl::source_dir()) + "/models/go1/";

MujocoBackendOptions world_options(const TerrainSettings& t, InitialPose pose = InitialPose::Lying) {
  MujocoBackendOptions o;
  o.apply_world = true;
  o.world.terrain = t;
  o.scene_path = terrain_scene_path(kModels + "scene.xml", t.type);
  o.initial_pose = pose;
  return o;
}

// Height of the ground (any world geom) under (x, y), by a ray from 1 m up.
double ground_height(MujocoBackend& b, double x, double y) {
  const mjtNum from[3] = {x, y, 1.0}, down[3] = {0.0, 0.0, -1.0};
  const mjtByte groups[6] = {1, 1, 1, 1, 1, 1};
  int geom = -1;
  const mjtNum dist = mj_ray(b.model(), b.data(), from, down, groups, 1, b.trunk_body(), &geom);
  // Only the world's geoms: a hit on the robot would be a test error.
  EXPECT_TRUE(geom < 0 || b.model()->geom_bodyid[geom] == 0) << "ray hit the robot at x = " << x;
  return dist < 0 ? NAN : 1.0 - dist;
}

// The robot's lowest geom out of the way of the rays: moved far aside.
void move_robot_aside(MujocoBackend& b) {
  b.data()->qpos[1] = 30.0;
  mj_forward(b.model(), b.data());
}

TEST(SimWorld, StepIsThereAtItsHeight) {
  TerrainSettings t;
  t.type = TerrainType::Step;
  t.start = 1.2;
  t.length = 0.8;
  t.step_height = 0.035;
  MujocoBackend b(world_options(t));
  move_robot_aside(b);
  EXPECT_NEAR(ground_height(b, 1.0, 0.0), 0.0, 1e-9);
  EXPECT_NEAR(ground_height(b, 1.25, 0.3), 0.035, 1e-9);
  EXPECT_NEAR(ground_height(b, 1.95, -0.3), 0.035, 1e-9);
  EXPECT_NEAR(ground_height(b, 2.05, 0.0), 0.0, 1e-9);
}

TEST(SimWorld, RampFollowsItsSlopeThenPlateau) {
  TerrainSettings t;
  t.type = TerrainType::Ramp;
  t.start = 1.0;
  t.length = 1.0;
  t.ramp_angle = 12.0 * M_PI / 180.0;
  MujocoBackend b(world_options(t));
  move_robot_aside(b);
  EXPECT_NEAR(ground_height(b, 0.9, 0.0), 0.0, 1e-9);
  for (double x : {1.1, 1.5, 1.9})
    EXPECT_NEAR(ground_height(b, x, 0.2), (x - 1.0) * std::tan(t.ramp_angle), 1e-9);
  EXPECT_NEAR(ground_height(b, 3.0, 0.0), std::tan(t.ramp_angle), 1e-9);  // the plateau
}

TEST(SimWorld, RoughGroundIsSeededAndWithinItsAmplitude) {
  TerrainSettings t;
  t.type = TerrainType::Rough;
  t.rough_amplitude = 0.015;
  const auto profile = [&](uint64_t seed) {
    t.rough_seed = seed;
    MujocoBackend b(world_options(t));
    move_robot_aside(b);
    std::vector<double> h;
    for (double x = t.start + 0.05; x < t.start + t.length; x += 0.037)
      h.push_back(ground_height(b, x, 0.13));
    return h;
  };
  const std::vector<double> a = profile(1), a2 = profile(1), c = profile(2);
  ASSERT_EQ(a, a2);  // the same seed, the same ground, bit for bit
  double lo = 1.0, hi = -1.0, diff = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    lo = std::min(lo, a[i]);
    hi = std::max(hi, a[i]);
    diff = std::max(diff, std::abs(a[i] - c[i]));
  }
  EXPECT_GE(lo, -1e-6);
  EXPECT_LE(hi, 0.015 + 1e-6);
  EXPECT_GT(hi - lo, 0.005);  // really rough
  EXPECT_GT(diff, 0.003);     // another seed, another ground
}

// The friction of the contacts between a standing robot's feet and what it stands on.
double foot_contact_friction(MujocoBackend& b, double x) {
  b.data()->qpos[0] = x;
  b.data()->qpos[2] -= 0.01;  // the feet 1 cm into the ground: in contact
  mj_forward(b.model(), b.data());
  double mu = NAN;
  for (int i = 0; i < b.data()->ncon; ++i) {
    const mjContact& c = b.data()->contact[i];
    for (int g : {c.geom1, c.geom2}) {
      const char* name = mj_id2name(b.model(), mjOBJ_GEOM, g);
      if (name && std::string(name).find("_foot") != std::string::npos) {
        EXPECT_TRUE(std::isnan(mu) || mu == c.friction[0]) << "feet on different grounds";
        mu = c.friction[0];
      }
    }
  }
  b.data()->qpos[2] += 0.01;
  return mu;
}

TEST(SimWorld, FloorFrictionKeyIsWhatTheFeetGet) {
  TerrainSettings t;  // flat
  MujocoBackendOptions o = world_options(t, InitialPose::Standing);
  o.world.floor_friction = {0.45, 0.02, 0.01};
  MujocoBackend b(o);
  EXPECT_DOUBLE_EQ(foot_contact_friction(b, 0.0), 0.45);
  o.apply_world = false;  // the scene as it is: go1.xml's feet
  MujocoBackend plain(o);
  EXPECT_DOUBLE_EQ(foot_contact_friction(plain, 0.0), 0.8);
}

TEST(SimWorld, SlipperyPatchHasItsFriction) {
  TerrainSettings t;
  t.type = TerrainType::Slippery;
  t.start = 1.0;
  t.length = 1.5;
  t.patch_friction = 0.2;
  MujocoBackend b(world_options(t, InitialPose::Standing));
  EXPECT_DOUBLE_EQ(foot_contact_friction(b, 0.0), 0.8);   // on the ground before it: the feet's
  EXPECT_DOUBLE_EQ(foot_contact_friction(b, 1.75), 0.2);  // all four feet on the patch
  EXPECT_DOUBLE_EQ(foot_contact_friction(b, 3.5), 0.8);   // after it
}

TEST(SimWorld, PayloadAddsMassWhereItIs) {
  TerrainSettings t;
  MujocoBackendOptions o = world_options(t);
  MujocoBackend plain(o);
  o.world.payload_mass = 2.5;
  o.world.payload_position = {0.1, 0.0, 0.05};
  MujocoBackend loaded(o);
  const mjModel* m0 = plain.model();
  const mjModel* m1 = loaded.model();
  EXPECT_NEAR(mj_getTotalmass(m1) - mj_getTotalmass(m0), 2.5, 1e-9);
  const int tr = plain.trunk_body();
  const double M = m0->body_mass[tr];
  for (int k = 0; k < 3; ++k)  // the trunk's centre of mass moves toward the payload
    EXPECT_NEAR(m1->body_ipos[3 * tr + k],
                (M * m0->body_ipos[3 * tr + k] + 2.5 * o.world.payload_position[k]) / (M + 2.5), 1e-12);
  EXPECT_GT(m1->body_inertia[3 * tr] + m1->body_inertia[3 * tr + 1] + m1->body_inertia[3 * tr + 2],
            m0->body_inertia[3 * tr] + m0->body_inertia[3 * tr + 1] + m0->body_inertia[3 * tr + 2]);
}

// The whole robot in the air (no contact): a push of F for dt changes its centre of mass velocity
// by F dt / M (MuJoCo's own total mass and subtree velocity), and nothing else does.
TEST(SimWorld, PushGivesTheImpulse) {
  TerrainSettings t;
  const auto com_velocity_after = [&](bool push) {
    MujocoBackend b(world_options(t));
    b.data()->qpos[2] += 1.5;  // free fall from 1.6 m: 0.25 s in the air
    mj_forward(b.model(), b.data());
    MotorCommands zero;
    b.write(zero);
    const double f[3] = {0.0, 60.0, -10.0};
    if (push) {
      const long before = thread_allocations();
      EXPECT_TRUE(b.push_trunk(f, 0.1));
      EXPECT_EQ(thread_allocations() - before, 0);
    }
    for (int i = 0; i < 150; ++i) EXPECT_EQ(b.wait_next_tick(), BackendStatus::Ok);
    EXPECT_EQ(b.data()->ncon, 0);
    EXPECT_EQ(b.pushes_under_way(), 0);
    for (int k = 0; k < 6; ++k) EXPECT_EQ(b.data()->xfrc_applied[6 * b.trunk_body() + k], 0.0);  // over
    mj_subtreeVel(b.model(), b.data());
    return std::array<double, 4>{b.data()->subtree_linvel[0], b.data()->subtree_linvel[1],
                                 b.data()->subtree_linvel[2], mj_getTotalmass(b.model())};
  };
  const auto free = com_velocity_after(false), pushed = com_velocity_after(true);
  const double M = free[3];
  // Within 0.2 %: the free joint's momentum rows couple to the legs through the configuration.
  EXPECT_NEAR(pushed[0] - free[0], 0.0, 1e-3);
  EXPECT_NEAR(pushed[1] - free[1], 60.0 * 0.1 / M, 1e-3);
  EXPECT_NEAR(pushed[2] - free[2], -10.0 * 0.1 / M, 1e-3);
}

TEST(SimWorld, BadPushesAreRefused) {
  MujocoBackend b(world_options(TerrainSettings{}));
  const double nan3[3] = {NAN, 0.0, 0.0}, ok[3] = {1.0, 0.0, 0.0};
  EXPECT_FALSE(b.push_trunk(nan3, 0.1));
  EXPECT_FALSE(b.push_trunk(ok, 0.0));
  EXPECT_FALSE(b.push_trunk(ok, 11.0));
  for (int i = 0; i < MujocoBackend::kMaxPushes; ++i) EXPECT_TRUE(b.push_trunk(ok, 1.0));
  EXPECT_FALSE(b.push_trunk(ok, 1.0));  // the fixed storage is full
}

TEST(SimWorld, BadSettingsNameTheKey) {
  const auto error = [](const SimWorldSettings& s) {
    try {
      validate(s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SimWorldSettings s;
  EXPECT_EQ(error(s), "");
  s.terrain.step_height = -0.01;
  EXPECT_NE(error(s).find("terrain.step_height"), std::string::npos);
  s = SimWorldSettings{};
  s.terrain.ramp_angle = 60.0 * M_PI / 180.0;
  EXPECT_NE(error(s).find("terrain.ramp_angle"), std::string::npos);
  s = SimWorldSettings{};
  s.floor_friction[0] = 0.0;
  EXPECT_NE(error(s).find("sim.floor_friction[0]"), std::string::npos);
  s = SimWorldSettings{};
  s.payload_mass = -1.0;
  EXPECT_NE(error(s).find("sim.payload_mass"), std::string::npos);
  EXPECT_THROW(terrain_type_from_name("stairs"), std::invalid_argument);
}

}  // namespace

// The simulated world of MujocoBackend (the config's sim and terrain sections): floor friction,
// the terrain's geoms (step, ramp, rough heightfield, slippery patch), the payload, and the
// pushes on the trunk (docs/terrain-and-pushes.md).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>

#include "backends/mujoco/mujoco_backend.hpp"

namespace quadctl {

namespace {

// Bounding sphere of a box of half sizes s (MuJoCo's geom_rbound).
double box_rbound(const mjtNum* s) { return std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]); }

void set_box(mjModel* m, int g, double hx, double hy, double hz, double x, double z) {
  mjtNum* s = m->geom_size + 3 * g;
  s[0] = hx;
  s[1] = hy;
  s[2] = hz;
  m->geom_rbound[g] = box_rbound(s);
  m->geom_pos[3 * g] = x;
  m->geom_pos[3 * g + 1] = 0.0;
  m->geom_pos[3 * g + 2] = z;
}

// A smooth random surface in [0, 1]: uniform random heights on a lattice of `cell` [m], joined by
// smoothstep interpolation, faded to 0 over the outer `cell` so the edges meet the floor. Row r
// is y, column c is x (MuJoCo's hfield layout).
void rough_heights(float* data, int nrow, int ncol, double size_x, double size_y, uint64_t seed) {
  constexpr double kCell = 0.1;  // [m] bump spacing, about a foot's step length / 2
  const int nx = static_cast<int>(std::ceil(2.0 * size_x / kCell)) + 1;
  const int ny = static_cast<int>(std::ceil(2.0 * size_y / kCell)) + 1;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> lattice(static_cast<std::size_t>(nx) * ny);
  for (double& v : lattice) v = uniform(rng);
  const auto smooth = [](double u) { return u * u * (3.0 - 2.0 * u); };
  for (int r = 0; r < nrow; ++r) {
    const double y = (nrow > 1 ? 2.0 * size_y * r / (nrow - 1) : 0.0);  // from the -y edge
    for (int c = 0; c < ncol; ++c) {
      const double x = (ncol > 1 ? 2.0 * size_x * c / (ncol - 1) : 0.0);
      const int i = std::min(static_cast<int>(x / kCell), nx - 2),
                j = std::min(static_cast<int>(y / kCell), ny - 2);
      const double u = smooth(std::min(1.0, x / kCell - i)), v = smooth(std::min(1.0, y / kCell - j));
      const auto at = [&](int a, int b) { return lattice[static_cast<std::size_t>(b) * nx + a]; };
      const double h = (1 - v) * ((1 - u) * at(i, j) + u * at(i + 1, j)) +
                       v * ((1 - u) * at(i, j + 1) + u * at(i + 1, j + 1));
      const double edge = std::min({x, y, 2.0 * size_x - x, 2.0 * size_y - y}) / kCell;
      data[r * ncol + c] = static_cast<float>(h * smooth(std::clamp(edge, 0.0, 1.0)));
    }
  }
}

}  // namespace

// The world of options.world on the loaded model (before mj_makeData): the feet's friction, the
// terrain's geoms placed and sized. Throws (scene_error) for a missing part.
void MujocoBackend::apply_world() {
  const std::string& path = options_.scene_path;
  const SimWorldSettings& w = options_.world;
  int foot_priority = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const std::string name = std::string(leg_name(leg)) + "_foot";
    const int g = mj_name2id(m_, mjOBJ_GEOM, name.c_str());
    if (g < 0) scene_error(path, "geom '" + name + "' not found (sim.floor_friction is the feet's friction)");
    for (int k = 0; k < 3; ++k) m_->geom_friction[3 * g + k] = w.floor_friction[k];
    foot_priority = std::max(foot_priority, m_->geom_priority[g]);
  }
  apply_terrain();
  if (w.terrain.type == TerrainType::Slippery) {
    const int patch = mj_name2id(m_, mjOBJ_GEOM, "terrain_patch");
    if (m_->geom_priority[patch] <= foot_priority)
      scene_error(path, "geom 'terrain_patch' must have a higher priority than the feet (" +
                            std::to_string(foot_priority) + ") for its friction to act");
  }
}

void MujocoBackend::apply_terrain() {
  const std::string& path = options_.scene_path;
  const TerrainSettings& t = options_.world.terrain;
  const auto geom = [&](const char* name) {
    const int g = mj_name2id(m_, mjOBJ_GEOM, name);
    if (g < 0)
      scene_error(path, std::string("geom '") + name + "' not found (terrain " + terrain_type_name(t.type) +
                            ": model.mjcf's folder must hold its terrain_" + terrain_type_name(t.type) +
                            ".xml)");
    if (m_->geom_bodyid[g] != 0)
      scene_error(path, std::string("geom '") + name + "' must belong to the world body");
    return g;
  };
  const auto need_box = [&](int g, const char* name) {
    if (m_->geom_type[g] != mjGEOM_BOX) scene_error(path, std::string("geom '") + name + "' must be a box");
  };
  const double half_w = 0.5 * t.width;
  switch (t.type) {
    case TerrainType::Flat: return;
    case TerrainType::Step: {  // a box across the path, its top step_height above the floor
      const int g = geom("terrain_step");
      need_box(g, "terrain_step");
      set_box(m_, g, 0.5 * t.length, half_w, 0.5 * t.step_height, t.start + 0.5 * t.length,
              0.5 * t.step_height);
      return;
    }
    case TerrainType::Ramp: {  // an inclined box whose top face rises from (start, 0), then a plateau
      const int g = geom("terrain_ramp"), top = geom("terrain_ramp_top");
      need_box(g, "terrain_ramp");
      need_box(top, "terrain_ramp_top");
      constexpr double kHalfThickness = 0.1, kPlateau = 3.0;  // [m]
      const double th = t.ramp_angle, a = 0.5 * t.length / std::cos(th), rise = t.length * std::tan(th);
      set_box(m_, g, a, half_w, kHalfThickness, t.start + a * std::cos(th) + kHalfThickness * std::sin(th),
              a * std::sin(th) - kHalfThickness * std::cos(th));
      mjtNum* q = m_->geom_quat + 4 * g;  // about y by -angle: the box's x axis rises along world +x
      q[0] = std::cos(0.5 * th);
      q[1] = 0.0;
      q[2] = -std::sin(0.5 * th);
      q[3] = 0.0;
      set_box(m_, top, 0.5 * kPlateau, half_w, 0.5 * rise, t.start + t.length + 0.5 * kPlateau, 0.5 * rise);
      return;
    }
    case TerrainType::Rough: {
      const int g = geom("terrain_rough");
      if (m_->geom_type[g] != mjGEOM_HFIELD || m_->geom_dataid[g] < 0)
        scene_error(path, "geom 'terrain_rough' must be a heightfield (type hfield)");
      const int h = m_->geom_dataid[g];
      mjtNum* hs = m_->hfield_size + 4 * h;
      hs[0] = 0.5 * t.length;
      hs[1] = half_w;
      hs[2] = t.rough_amplitude;  // elevation = data (in [0, 1]) x this
      m_->geom_size[3 * g] = hs[0];
      m_->geom_size[3 * g + 1] = hs[1];
      m_->geom_rbound[g] = std::sqrt(hs[0] * hs[0] + hs[1] * hs[1] + (hs[2] + hs[3]) * (hs[2] + hs[3]));
      m_->geom_pos[3 * g] = t.start + 0.5 * t.length;
      m_->geom_pos[3 * g + 1] = 0.0;
      m_->geom_pos[3 * g + 2] = 0.0;
      rough_heights(m_->hfield_data + m_->hfield_adr[h], m_->hfield_nrow[h], m_->hfield_ncol[h], hs[0], hs[1],
                    t.rough_seed);
      return;
    }
    case TerrainType::Slippery: {  // the floor plane replaced by boxes flush with it: near, patch, far
      const int floor = geom("floor");
      m_->geom_contype[floor] = 0;
      m_->geom_conaffinity[floor] = 0;
      const int near = geom("terrain_ground_near"), patch = geom("terrain_patch"),
                far = geom("terrain_ground_far");
      for (int g : {near, patch, far})
        need_box(g, "terrain_ground_near, terrain_patch and terrain_ground_far");
      constexpr double kHalfDepth = 0.5, kBack = 20.0, kAhead = 40.0, kHalfWidth = 20.0;  // [m]
      set_box(m_, near, 0.5 * (t.start + kBack), kHalfWidth, kHalfDepth, 0.5 * (t.start - kBack),
              -kHalfDepth);
      set_box(m_, patch, 0.5 * t.length, kHalfWidth, kHalfDepth, t.start + 0.5 * t.length, -kHalfDepth);
      set_box(m_, far, 0.5 * kAhead, kHalfWidth, kHalfDepth, t.start + t.length + 0.5 * kAhead, -kHalfDepth);
      m_->geom_friction[3 * patch] = t.patch_friction;
      m_->geom_friction[3 * patch + 1] = options_.world.floor_friction[1];
      m_->geom_friction[3 * patch + 2] = options_.world.floor_friction[2];
      return;
    }
  }
}

// A point mass fixed to the trunk: the trunk's mass, centre of mass and inertia (about the new
// centre, re-diagonalised) change; the model's derived constants are recomputed (mj_setConst).
void MujocoBackend::apply_payload() {
  const SimWorldSettings& w = options_.world;
  const int b = trunk_body_;
  const double M = m_->body_mass[b], mp = w.payload_mass, total = M + mp;
  const Eigen::Vector3d c(m_->body_ipos[3 * b], m_->body_ipos[3 * b + 1], m_->body_ipos[3 * b + 2]);
  const Eigen::Vector3d p(w.payload_position[0], w.payload_position[1], w.payload_position[2]);
  const mjtNum* iq = m_->body_iquat + 4 * b;
  const Eigen::Matrix3d R = Eigen::Quaterniond(iq[0], iq[1], iq[2], iq[3]).toRotationMatrix();
  const Eigen::Vector3d diag(m_->body_inertia[3 * b], m_->body_inertia[3 * b + 1],
                             m_->body_inertia[3 * b + 2]);
  const Eigen::Vector3d cn = (M * c + mp * p) / total;
  const auto shift = [](double mass, const Eigen::Vector3d& d) {  // parallel axis theorem
    return (mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose())).eval();
  };
  const Eigen::Matrix3d I = R * diag.asDiagonal() * R.transpose() + shift(M, c - cn) + shift(mp, p - cn);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  Eigen::Matrix3d V = eig.eigenvectors();
  if (V.determinant() < 0) V.col(2) = -V.col(2);
  const Eigen::Quaterniond qn(V);
  m_->body_mass[b] = total;
  for (int k = 0; k < 3; ++k) {
    m_->body_ipos[3 * b + k] = cn[k];
    m_->body_inertia[3 * b + k] = eig.eigenvalues()[k];
  }
  m_->body_iquat[4 * b] = qn.w();
  m_->body_iquat[4 * b + 1] = qn.x();
  m_->body_iquat[4 * b + 2] = qn.y();
  m_->body_iquat[4 * b + 3] = qn.z();
  for (int a = b;; a = m_->body_parentid[a]) {
    m_->body_subtreemass[a] += mp;
    if (a == 0) break;
  }
  mj_setConst(m_, d_);
}

bool MujocoBackend::push_trunk(const double force[3], double duration) {
  if (!(std::isfinite(force[0]) && std::isfinite(force[1]) && std::isfinite(force[2])) ||
      !(duration > 0.0 && duration <= 10.0) || num_pushes_ >= kMaxPushes)
    return false;
  Push& p = pushes_[num_pushes_++];
  for (int k = 0; k < 3; ++k) p.force[k] = force[k];
  p.steps_left = std::max(1L, std::lround(duration / m_->opt.timestep));
  return true;
}

// Before a physics step with pushes under way: their sum (plus the suspended trunk's weight
// compensation) at the trunk's centre of mass; a push that has acted its steps is removed.
void MujocoBackend::apply_pushes() {
  double f[3] = {0.0, 0.0, 0.0};
  if (options_.suspended)
    for (int k = 0; k < 3; ++k) f[k] = -m_->body_mass[trunk_body_] * m_->opt.gravity[k];
  int kept = 0;
  for (int i = 0; i < num_pushes_; ++i) {
    Push& p = pushes_[i];
    if (p.steps_left <= 0) continue;
    for (int k = 0; k < 3; ++k) f[k] += p.force[k];
    --p.steps_left;
    pushes_[kept++] = p;
  }
  num_pushes_ = kept;
  for (int k = 0; k < 3; ++k) d_->xfrc_applied[6 * trunk_body_ + k] = f[k];
}

}  // namespace quadctl

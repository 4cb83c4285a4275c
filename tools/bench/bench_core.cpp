// Benchmark of the core's hot paths. Prints nanoseconds per call (median of batches) and ratios
// against baselines measured in the same run. Not a test: this machine is shared and noisy.
//   build/bench_core [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "app/model_file.hpp"
#include "app/source_dir.hpp"
#include "core/bezier.hpp"
#include "core/body_controller.hpp"
#include "core/body_kinematics.hpp"
#include "core/gait.hpp"
#include "core/impedance.hpp"
#include "core/leg_model.hpp"
#include "core/reference_paths.hpp"
#include "core/step_curve.hpp"

#include "bench_timing.hpp"

using namespace quadctl;

static volatile double g_sink = 0.0;

using bench::ns_per_call;

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int n = quick ? 20000 : 200000;
  const int batches = quick ? 5 : 15;

  StepCurve curve(0.6);
  curve.set_shape({Eigen::Vector3d(0.0, -0.085, -0.3), 0.12, 0.08, 0.3});
  FootReference ref;

  const double eval = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          curve.evaluate((i % 1000) * 1e-3, 1.5, 0.8, ref);
          g_sink = g_sink + ref.acceleration.z();
        }
      },
      n, batches);

  const double refit = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          curve.set_shape({Eigen::Vector3d(0.0, -0.085, -0.3), 0.1 + (i % 7) * 1e-3, 0.08, 0.3});
          g_sink = g_sink + curve.weights()(3, 0);
        }
      },
      n, batches);

  // Baseline: the fit as Eq. 15 prints it, with explicit inverses, built from scratch each time.
  const auto u_fit = step_fit_parameters(0.6);
  const double fit_paper = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          const StepPoints P =
              step_fit_points({Eigen::Vector3d(0.0, -0.085, -0.3), 0.1 + (i % 7) * 1e-3, 0.08, 0.3});
          Eigen::Matrix<double, 7, 7> T, M = Eigen::Matrix<double, 7, 7>::Zero();
          for (int r = 0; r < 7; ++r)
            for (int j = 0; j < 7; ++j) T(r, j) = std::pow(u_fit[r], j);
          for (int a = 0; a < 7; ++a)
            for (int b = 0; b <= a; ++b)
              M(a, b) = binomial(6, a) * binomial(a, b) * (((a - b) % 2) ? -1.0 : 1.0);
          const Eigen::Matrix<double, 7, 3> W =
              M.inverse() * (T.transpose() * T).inverse() * T.transpose() * P;
          g_sink = g_sink + W(3, 0);
        }
      },
      n / 4, batches);

  // Baseline: a new least-squares fit (QR of the collocation matrix) per call.
  Eigen::VectorXd uvec(7);
  for (int i = 0; i < 7; ++i) uvec[i] = u_fit[i];
  const double fit_qr_each = ns_per_call(
      [&](int k) {
        Eigen::Matrix<double, 7, 3> W;
        for (int i = 0; i < k; ++i) {
          const StepPoints P =
              step_fit_points({Eigen::Vector3d(0.0, -0.085, -0.3), 0.1 + (i % 7) * 1e-3, 0.08, 0.3});
          BezierFit f(6, uvec);
          f.fit(P, W);
          g_sink = g_sink + W(3, 0);
        }
      },
      n / 4, batches);

  BodyControllerGains gains;
  LemniscatePath path(2.0, 15.0 * M_PI / 180.0);
  const BodyGeometry geom{0.2535, 0.3762};
  const StepLimits limits;
  const double body = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          const PathSample s = path.sample(i * 1e-3);
          const BodyControlOutput o =
              body_control(gains, {0.01 * (i % 10), 0.0, 0.1}, s.position, s.velocity);
          g_sink = g_sink + o.twist[0];
        }
      },
      n, batches);

  const double chain = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          const PathSample s = path.sample(i * 1e-3);
          const BodyControlOutput o =
              body_control(gains, {0.01 * (i % 10), 0.0, 0.1}, s.position, s.velocity);
          const Eigen::Vector4d sides = body_inverse_kinematics(BodyFrame::FrontShoulders, geom, o.twist);
          const LegVelocities lv = leg_velocities(sides);
          const StepPlan plan = plan_steps(lv.speed, limits);
          g_sink = g_sink + plan.frequency + lv.direction[2];
        }
      },
      n, batches);

  const double alg1_closed = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i)
          g_sink = g_sink + step_length_frequency((i % 400) * 1e-3, limits).frequency;
      },
      n, batches);
  const double alg1_literal = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i)
          g_sink = g_sink + step_length_frequency_algorithm1((i % 400) * 1e-3, limits).frequency;
      },
      quick ? 400 : 4000, batches);

  const QuadrupedModel model =
      load_quadruped_model(std::string(quadctl::source_dir()) + "/models/go1/go1.urdf");
  std::array<LegWorkspace, kNumLegs> ws;
  const LegVector qd(0.3, -0.2, 0.5);
  const double leg_all = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          const int leg = i % kNumLegs;
          const LegVector q(0.05, 0.9 + (i % 100) * 1e-3, -1.8);
          leg_compute_all(model.legs[leg], model.gravity, q, qd, ws[leg]);
          g_sink = g_sink + ws[leg].M(0, 0) + ws[leg].nonlinear[1];
        }
      },
      n, batches);
  const double leg_separate = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          const int leg = i % kNumLegs;
          const LegModel& lm = model.legs[leg];
          const LegVector q(0.05, 0.9 + (i % 100) * 1e-3, -1.8);
          leg_jacobian(lm, q, ws[leg]);
          leg_jdot_qdot(lm, q, qd, ws[leg]);
          leg_mass_matrix(lm, q, ws[leg]);
          leg_nonlinear_effects(lm, model.gravity, q, qd, ws[leg]);
          leg_gravity(lm, model.gravity, q, ws[leg]);
          g_sink = g_sink + ws[leg].M(0, 0) + ws[leg].nonlinear[1];
        }
      },
      n, batches);
  // Baseline for M: one inverse-dynamics call per column (what an RNEA-only library does).
  const double leg_rnea_columns = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          const LegModel& lm = model.legs[i % kNumLegs];
          const LegVector q(0.05, 0.9 + (i % 100) * 1e-3, -1.8);
          const LegVector g =
              leg_inverse_dynamics(lm, model.gravity, q, LegVector::Zero(), LegVector::Zero());
          for (int c = 0; c < 3; ++c)
            g_sink =
                g_sink +
                (leg_inverse_dynamics(lm, model.gravity, q, LegVector::Zero(), LegVector::Unit(c)) - g)[0];
        }
      },
      n, batches);
  ImpedanceSettings imp;
  ImpedanceOutput imp_out;
  const double impedance4 = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          for (int leg = 0; leg < kNumLegs; ++leg) {
            const LegModel& lm = model.legs[leg];
            const LegVector q(0.05, 0.9 + (i % 100) * 1e-3, -1.8);
            impedance_control(lm, model.gravity, imp, q, qd, nominal_foot_position(lm, 0.27),
                              Vector3(0.1, 0, 0), Vector3(0, 0, 1), ws[leg], imp_out);
            g_sink = g_sink + imp_out.command.kp[0];
          }
        }
      },
      n / 4, batches);

  std::printf("quadctl core benchmark (median of %d batches, ns per call)\n", batches);
  std::printf("  %-58s %10.1f\n", "step curve evaluate (x, x', x'' at a phase)", eval);
  std::printf("  %-58s %10.1f\n", "step curve refit (Eq. 19 + Eq. 15 + Eq. 17/18 weights)", refit);
  std::printf("  %-58s %10.1f\n", "  baseline: Eq. 15 as printed, explicit inverses", fit_paper);
  std::printf("  %-58s %10.1f\n", "  baseline: new QR least-squares fit per call", fit_qr_each);
  std::printf("  %-58s %10.1f\n", "body controller step (path sample + Eq. 44-46)", body);
  std::printf("  %-58s %10.1f\n", "  + body kinematics, leg velocities, step plan", chain);
  std::printf("  %-58s %10.1f\n", "Algorithm 1 closed form", alg1_closed);
  std::printf("  %-58s %10.1f\n", "Algorithm 1 as printed (0.001 Hz scan)", alg1_literal);
  std::printf("  %-58s %10.1f\n", "leg FK + J + J'q' + M + Cq'+g (one pass, per leg)", leg_all);
  std::printf("  %-58s %10.1f\n", "  baseline: the same by separate calls", leg_separate);
  std::printf("  %-58s %10.1f\n", "  baseline: M by RNEA columns + g (4 RNEA calls)", leg_rnea_columns);
  std::printf("  %-58s %10.1f\n", "impedance law Eq. 48-50, four legs (incl. IK)", impedance4);
  std::printf("ratios\n");
  std::printf("  %-58s %10.1fx\n", "separate calls / one pass", leg_separate / leg_all);
  std::printf("  %-58s %10.1fx\n", "printed Eq. 15 / our refit", fit_paper / refit);
  std::printf("  %-58s %10.1fx\n", "QR per call / our refit (prepared A^+)", fit_qr_each / refit);
  std::printf("  %-58s %10.1fx\n", "Algorithm 1 printed / closed form", alg1_literal / alg1_closed);
  std::printf("(sink %g)\n", static_cast<double>(g_sink) * 0.0);
  return 0;
}

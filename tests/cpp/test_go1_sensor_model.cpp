// The simulated Go1 sensors (backends/go1/go1_sensor_model.hpp): ideal changes nothing; a seed gives
// one sequence; the noise, bias walks, encoder steps, latency, foot counts, contact detector and
// attitude filter error have the configured statistics; no allocation per tick.
#include <gtest/gtest.h>

#include "app/allocation_counter.hpp"
#include "backends/go1/go1_sensor_model.hpp"

#include <cmath>
#include <cstring>
#include <set>
#include <stdexcept>
#include <vector>

using namespace quadctl;

namespace {

constexpr double kDt = 0.001;

// A state with every field set to something non-trivial (tick k moves it a little).
RobotState truth_at(int k) {
  RobotState s;
  s.time = k * kDt;
  s.fault = RobotFault::None;
  for (int j = 0; j < kNumJoints; ++j) {
    s.q[j] = 0.3 * std::sin(0.001 * k + j);
    s.dq[j] = 0.3 * std::cos(0.001 * k + j);
    s.tau[j] = 1.0 + j;
    s.tau_peak[j] = 2.0 + j;
  }
  s.imu.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2 + 1e-4 * k, Eigen::Vector3d(1, 2, 3).normalized()));
  s.imu.gyro = Eigen::Vector3d(0.1, -0.2, 0.3);
  s.imu.accelerometer = Eigen::Vector3d(0.5, -0.4, 9.81);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    s.foot_force[leg] = 30.0 + leg;
    s.foot_contact[leg] = true;
  }
  s.has_ground_truth = true;
  s.base_position = Eigen::Vector3d(1, 2, 0.3);
  s.base_orientation = s.imu.orientation;
  s.base_linear_velocity = Eigen::Vector3d(0.1, 0.2, 0.0);
  s.base_angular_velocity = s.imu.gyro;
  return s;
}

template <typename T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

bool same_state_bits(const RobotState& a, const RobotState& b) {
  return same_bits(a.time, b.time) && a.fresh == b.fresh && a.fault == b.fault &&
         a.fault_joint == b.fault_joint && same_bits(a.q, b.q) && same_bits(a.dq, b.dq) &&
         same_bits(a.tau, b.tau) && same_bits(a.tau_peak, b.tau_peak) &&
         same_bits(a.imu.orientation.coeffs(), b.imu.orientation.coeffs()) &&
         same_bits(a.imu.gyro, b.imu.gyro) && same_bits(a.imu.accelerometer, b.imu.accelerometer) &&
         a.foot_contact == b.foot_contact && same_bits(a.foot_force, b.foot_force) &&
         a.has_ground_truth == b.has_ground_truth && same_bits(a.base_position, b.base_position) &&
         same_bits(a.base_orientation.coeffs(), b.base_orientation.coeffs()) &&
         same_bits(a.base_linear_velocity, b.base_linear_velocity) &&
         same_bits(a.base_angular_velocity, b.base_angular_velocity);
}

SensorSettings go1() {
  SensorSettings s;
  s.model = SensorModelKind::Go1;
  return s;
}

// Only white noise: no biases, no attitude error, no latency, no quantisation, no drift.
SensorSettings white_only() {
  SensorSettings s = go1();
  s.latency_ticks = 0;
  s.gyro_bias_initial = s.gyro_bias_random_walk = 0.0;
  s.accelerometer_bias_initial = s.accelerometer_bias_random_walk = 0.0;
  s.attitude_tilt_error = s.attitude_yaw_drift_rate = s.attitude_yaw_random_walk = 0.0;
  s.joint_encoder_resolution = {0.0, 0.0, 0.0};
  s.foot_force_drift = 0.0;
  return s;
}

// Roll, pitch, yaw (ZYX) of a rotation.
Eigen::Vector3d rpy(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), -std::asin(std::clamp(R(2, 0), -1.0, 1.0)),
                         std::atan2(R(1, 0), R(0, 0)));
}

double stddev(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m += v;
  m /= x.size();
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / (x.size() - 1));
}

}  // namespace

TEST(SensorRandom, DeterministicUniformAndGaussian) {
  SensorRandom a(42), b(42), c(43);
  bool differ = false;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t x = a.next();
    EXPECT_EQ(x, b.next());
    differ = differ || x != c.next();
  }
  EXPECT_TRUE(differ);
  // N(0, 1): mean and variance over 1e6 draws (standard errors 1e-3 and 1.4e-3).
  double m = 0, v = 0;
  const int n = 1000000;
  for (int i = 0; i < n; ++i) {
    const double g = a.gaussian();
    m += g;
    v += g * g;
  }
  EXPECT_NEAR(m / n, 0.0, 0.005);
  EXPECT_NEAR(v / n, 1.0, 0.007);
}

TEST(Go1SensorModel, IdealLeavesTheStateBitIdentical) {
  SensorSettings s;  // model ideal, every other figure as the Go1's
  ASSERT_EQ(s.model, SensorModelKind::Ideal);
  Go1SensorModel model(s, kDt);
  for (int k = 0; k < 100; ++k) {
    const RobotState truth = truth_at(k);
    RobotState st = truth;
    model.apply(st);
    ASSERT_TRUE(same_state_bits(st, truth)) << "tick " << k;
  }
  EXPECT_EQ(model.gyro_bias(), Eigen::Vector3d::Zero());  // nothing drawn
}

TEST(Go1SensorModel, SameSeedSameSequenceOtherSeedDifferent) {
  auto run = [](uint64_t seed, bool reset_first) {
    SensorSettings s = go1();
    s.seed = seed;
    Go1SensorModel m(s, kDt);
    if (reset_first) {  // reset(seed) starts the same sequence again
      for (int k = 0; k < 50; ++k) {
        RobotState st = truth_at(k);
        m.apply(st);
      }
      m.reset(seed);
    }
    std::vector<RobotState> out;
    for (int k = 0; k < 500; ++k) {
      RobotState st = truth_at(k);
      m.apply(st);
      out.push_back(st);
    }
    return out;
  };
  const auto a = run(7, false), b = run(7, true), c = run(8, false);
  int same_c = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_TRUE(same_state_bits(a[k], b[k])) << "tick " << k;
    same_c += same_bits(a[k].imu.gyro, c[k].imu.gyro);
  }
  EXPECT_EQ(same_c, 0);
}

TEST(Go1SensorModel, MeasuredFieldsOnlyAreReplaced) {
  Go1SensorModel m(go1(), kDt);
  for (int k = 0; k < 10; ++k) {
    const RobotState truth = truth_at(k);
    RobotState st = truth;
    m.apply(st);
    EXPECT_TRUE(same_bits(st.time, truth.time) && same_bits(st.tau, truth.tau) &&
                same_bits(st.tau_peak, truth.tau_peak) && st.has_ground_truth &&
                same_bits(st.base_position, truth.base_position) &&
                same_bits(st.base_orientation.coeffs(), truth.base_orientation.coeffs()) &&
                same_bits(st.base_linear_velocity, truth.base_linear_velocity) &&
                same_bits(st.base_angular_velocity, truth.base_angular_velocity));
    EXPECT_FALSE(same_bits(st.imu.gyro, truth.imu.gyro));
    EXPECT_FALSE(same_bits(st.dq, truth.dq));
  }
}

TEST(Go1SensorModel, WhiteNoiseSigmaIsThePerSampleSigma) {
  const SensorSettings s = white_only();
  Go1SensorModel m(s, kDt);
  const int n = 200000;
  std::vector<std::vector<double>> gyro(3), acc(3), dq(kNumJoints), foot(kNumLegs);
  for (int k = 0; k < n; ++k) {
    const RobotState truth = truth_at(0);
    RobotState st = truth;
    m.apply(st);
    for (int i = 0; i < 3; ++i) {
      gyro[i].push_back(st.imu.gyro[i] - truth.imu.gyro[i]);
      acc[i].push_back(st.imu.accelerometer[i] - truth.imu.accelerometer[i]);
    }
    for (int j = 0; j < kNumJoints; ++j) dq[j].push_back(st.dq[j] - truth.dq[j]);
    for (int leg = 0; leg < kNumLegs; ++leg) foot[leg].push_back(st.foot_force[leg]);
  }
  // Kalibr: sigma_d = density / sqrt(dt). 2e5 samples: the standard error of a sigma is 0.16 %.
  const double g_sigma = s.gyro_noise_density / std::sqrt(kDt),
               a_sigma = s.accelerometer_noise_density / std::sqrt(kDt);
  EXPECT_NEAR(g_sigma, 7.59e-3, 1e-5);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(stddev(gyro[i]) / g_sigma, 1.0, 0.02) << i;
    EXPECT_NEAR(stddev(acc[i]) / a_sigma, 1.0, 0.02) << i;
  }
  for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(stddev(dq[j]) / s.joint_velocity_noise, 1.0, 0.02) << j;
  // Foot counts: white noise plus the whole-count rounding (variance 1/12).
  const double f_sigma = std::sqrt(s.foot_force_noise * s.foot_force_noise + 1.0 / 12.0);
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_NEAR(stddev(foot[leg]) / f_sigma, 1.0, 0.02) << leg;
}

TEST(Go1SensorModel, BiasRandomWalkVarianceGrowsLinearly) {
  SensorSettings s = white_only();
  s.gyro_noise_density = s.accelerometer_noise_density = 0.0;  // the measurement error is the bias
  s.gyro_bias_random_walk = 2e-5;
  s.accelerometer_bias_random_walk = 3e-4;
  const int seeds = 300, t1 = 1000, t2 = 4000;  // 1 s and 4 s
  double g1 = 0, g2 = 0, a1 = 0, a2 = 0;
  const RobotState truth = truth_at(0);
  for (int seed = 0; seed < seeds; ++seed) {
    s.seed = 1000 + seed;
    Go1SensorModel m(s, kDt);
    for (int k = 1; k <= t2; ++k) {
      RobotState st = truth;
      m.apply(st);
      if (k == t1 || k == t2) {
        const double g = (st.imu.gyro - truth.imu.gyro).squaredNorm() / 3;
        const double a = (st.imu.accelerometer - truth.imu.accelerometer).squaredNorm() / 3;
        (k == t1 ? g1 : g2) += g / seeds;
        (k == t1 ? a1 : a2) += a / seeds;
      }
    }
  }
  // E[b^2] = density^2 t. 900 samples: the standard error of a variance is ~5 %.
  const auto expect = [](double density, int ticks) { return density * density * ticks * kDt; };
  EXPECT_NEAR(g1 / expect(2e-5, t1), 1.0, 0.2);
  EXPECT_NEAR(g2 / expect(2e-5, t2), 1.0, 0.2);
  EXPECT_NEAR(a1 / expect(3e-4, t1), 1.0, 0.2);
  EXPECT_NEAR(a2 / expect(3e-4, t2), 1.0, 0.2);
  EXPECT_NEAR(g2 / g1, 4.0, 1.0);  // linear in time, not constant and not quadratic
  EXPECT_NEAR(a2 / a1, 4.0, 1.0);
}

TEST(Go1SensorModel, InitialBiasIsAConstantPerRun) {
  SensorSettings s = white_only();
  s.gyro_noise_density = 0.0;
  s.gyro_bias_initial = 3.5e-3;
  double sum2 = 0;
  const int seeds = 400;
  for (int seed = 0; seed < seeds; ++seed) {
    s.seed = seed;
    Go1SensorModel m(s, kDt);
    const RobotState truth = truth_at(0);
    RobotState first = truth;
    m.apply(first);
    for (int k = 0; k < 100; ++k) {
      RobotState st = truth;
      m.apply(st);
      ASSERT_EQ(st.imu.gyro, first.imu.gyro);  // no walk, no noise: constant
    }
    sum2 += (first.imu.gyro - truth.imu.gyro).squaredNorm() / 3;
  }
  EXPECT_NEAR(std::sqrt(sum2 / seeds) / 3.5e-3, 1.0, 0.1);
}

TEST(Go1SensorModel, EncoderStepIsTheResolution) {
  SensorSettings s = white_only();
  s.joint_encoder_resolution = {3.2e-5, 3.2e-5, 2.1e-5};
  Go1SensorModel m(s, kDt);
  std::vector<std::set<double>> seen(3);
  for (int k = 0; k < 20000; ++k) {
    RobotState st = truth_at(0);
    for (int j = 0; j < kNumJoints; ++j) st.q[j] = 0.5 + 1.37e-7 * k;  // a slow sweep over ~85 steps
    const auto truth_q = st.q;
    m.apply(st);
    for (int j = 0; j < kNumJoints; ++j) {
      const double res = s.joint_encoder_resolution[j % 3];
      ASSERT_LE(std::abs(st.q[j] - truth_q[j]), res / 2 + 1e-15);
      seen[j % 3].insert(st.q[j]);
    }
  }
  for (int i = 0; i < 3; ++i) {
    ASSERT_GT(seen[i].size(), 50u);
    double prev = *seen[i].begin();
    for (auto it = std::next(seen[i].begin()); it != seen[i].end(); ++it) {
      EXPECT_NEAR(*it - prev, s.joint_encoder_resolution[i], 1e-12);
      prev = *it;
    }
  }
}

TEST(Go1SensorModel, LatencyIsExactlyNTicks) {
  for (int latency : {0, 1, 3, kMaxSensorLatencyTicks}) {
    SensorSettings s = white_only();
    s.latency_ticks = latency;
    s.joint_velocity_noise = 0.0;
    s.gyro_noise_density = 0.0;
    s.foot_force_noise = 0.0;
    Go1SensorModel m(s, kDt);
    for (int k = 0; k < 40; ++k) {
      RobotState st = truth_at(k);
      m.apply(st);
      const RobotState then = truth_at(std::max(0, k - latency));  // the oldest reading until filled
      for (int j = 0; j < kNumJoints; ++j) {
        ASSERT_EQ(st.q[j], then.q[j]) << "latency " << latency << " tick " << k;
        ASSERT_EQ(st.dq[j], then.dq[j]);
      }
      ASSERT_TRUE(st.imu.orientation.isApprox(then.imu.orientation, 1e-14))
          << "latency " << latency << " tick " << k;
      ASSERT_EQ(st.time, truth_at(k).time);  // the backend's time is not delayed
    }
  }
}

TEST(Go1SensorModel, FootCountsAreOffsetPlusGainTimesForce) {
  SensorSettings s = white_only();
  s.foot_force_offset = {18, 24, 12, 21};
  s.foot_force_gain = {10, 11, 9, 10};
  Go1SensorModel m(s, kDt);
  const int n = 20000;
  std::array<double, kNumLegs> mean{};
  for (int k = 0; k < n; ++k) {
    RobotState st = truth_at(0);
    m.apply(st);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      ASSERT_EQ(st.foot_force[leg], std::round(st.foot_force[leg]));  // whole counts
      mean[leg] += st.foot_force[leg] / n;
    }
  }
  for (int leg = 0; leg < kNumLegs; ++leg)  // the mean's standard error: 2 / sqrt(2e4) = 0.014
    EXPECT_NEAR(mean[leg], s.foot_force_offset[leg] + s.foot_force_gain[leg] * (30.0 + leg), 0.08) << leg;
}

TEST(Go1SensorModel, FootForceOffsetsDrift) {
  SensorSettings s = white_only();
  s.foot_force_noise = 0.0;
  s.foot_force_drift = 0.5;
  double sum2 = 0;
  const int seeds = 200;
  for (int seed = 0; seed < seeds; ++seed) {
    s.seed = seed;
    Go1SensorModel m(s, 0.01);
    for (int k = 0; k < 10000; ++k) {  // 100 s
      RobotState st = truth_at(0);
      m.apply(st);
    }
    for (double d : m.foot_force_drift()) sum2 += d * d / (seeds * kNumLegs);
  }
  EXPECT_NEAR(sum2 / (0.25 * 100.0), 1.0, 0.2);  // drift^2 t
}

TEST(Go1SensorModel, ContactDetectorIsRawAboveTheRunningMinimum) {
  SensorSettings s = white_only();
  s.foot_force_noise = 0.0;
  Go1SensorModel m(s, kDt);
  auto step = [&](double force) {
    RobotState st = truth_at(0);
    st.foot_force.fill(force);
    m.apply(st);
    return st;
  };
  // Loaded from the start: the detector's floor is the loaded reading, no contact.
  EXPECT_FALSE(step(30.0).foot_contact[0]);
  // Lifted: the floor drops to the offset.
  RobotState st = step(0.0);
  EXPECT_EQ(st.foot_force[0], 18.0);
  EXPECT_FALSE(st.foot_contact[0]);
  EXPECT_FALSE(step(3.9).foot_contact[0]);  // 39 counts above the floor
  EXPECT_TRUE(step(4.1).foot_contact[0]);   // 41
  EXPECT_TRUE(step(30.0).foot_contact[1]);
}

TEST(Go1SensorModel, NoFootSensorsReadZeroAndNoContact) {
  SensorSettings s = go1();
  s.foot_force_sensors = false;
  Go1SensorModel m(s, kDt);
  for (int k = 0; k < 100; ++k) {
    RobotState st = truth_at(k);
    st.foot_force.fill(k % 2 ? 60.0 : 0.0);
    m.apply(st);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      ASSERT_EQ(st.foot_force[leg], 0.0);
      ASSERT_FALSE(st.foot_contact[leg]);
    }
  }
}

TEST(Go1SensorModel, QuaternionStaysUnit) {
  SensorSettings s = go1();
  s.attitude_tilt_error = 0.2;  // large errors, a rotating truth
  s.attitude_yaw_drift_rate = 0.05;
  Go1SensorModel m(s, kDt);
  double worst = 0;
  for (int k = 0; k < 100000; ++k) {
    RobotState st = truth_at(k);
    m.apply(st);
    worst = std::max(worst, std::abs(st.imu.orientation.norm() - 1.0));
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(Go1SensorModel, YawErrorDriftsTiltErrorStaysBounded) {
  SensorSettings s = go1();  // the shipped tilt figures; a yaw drift 10x the shipped one
  s.latency_ticks = 0;
  s.attitude_yaw_drift_rate = 1e-3;
  s.attitude_yaw_random_walk = 1e-3;
  const double dt = 0.01;
  const int seeds = 20, ticks = 30000;  // 300 s
  double tilt2 = 0, tilt_max = 0, yaw2_30 = 0, yaw2_300 = 0;
  long n_tilt = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    s.seed = 500 + seed;
    Go1SensorModel m(s, dt);
    for (int k = 1; k <= ticks; ++k) {
      RobotState st;  // truth: level, heading 0
      m.apply(st);
      const Eigen::Vector3d e = rpy(st.imu.orientation);
      ASSERT_LT((e - m.attitude_error()).norm(), 1e-9);  // the filter's error is what is reported
      for (int i = 0; i < 2; ++i) {
        tilt2 += e[i] * e[i];
        tilt_max = std::max(tilt_max, std::abs(e[i]));
        ++n_tilt;
      }
      if (k == 3000) yaw2_30 += e.z() * e.z() / seeds;
      if (k == ticks) yaw2_300 += e.z() * e.z() / seeds;
    }
  }
  const double tilt_rms = std::sqrt(tilt2 / n_tilt);
  EXPECT_NEAR(tilt_rms / s.attitude_tilt_error, 1.0, 0.25);  // stationary at its sigma
  EXPECT_LT(tilt_max, 6 * s.attitude_tilt_error);
  // Yaw: E[e^2] = (rate sigma t)^2 + walk^2 t; 300 s: 0.09 + 3e-4 rad^2, 30 s: 9e-4 + 3e-5.
  const double expect_300 =
      std::pow(s.attitude_yaw_drift_rate * 300, 2) + std::pow(s.attitude_yaw_random_walk, 2) * 300;
  EXPECT_NEAR(yaw2_300 / expect_300, 1.0, 0.6);
  EXPECT_GT(yaw2_300, 30 * yaw2_30);              // grows with t^2 (the constant rate) + t (the walk)
  EXPECT_GT(std::sqrt(yaw2_300), 10 * tilt_rms);  // the yaw wanders off, the tilt does not
}

TEST(Go1SensorModel, Validate) {
  SensorSettings s = go1();
  EXPECT_NO_THROW(validate(s));
  s.latency_ticks = kMaxSensorLatencyTicks + 1;
  EXPECT_THROW(
      {
        try {
          validate(s);
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(), "sensors.latency_ticks: value 9 is out of range [0, 8]");
          throw;
        }
      },
      std::invalid_argument);
  s = go1();
  s.foot_force_gain[2] = 0.0;
  try {
    validate(s);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "sensors.foot_force_gain[2]: value 0 is out of range (0, 1000]");
  }
  s = go1();
  s.gyro_noise_density = NAN;
  EXPECT_THROW(validate(s), std::invalid_argument);
  EXPECT_THROW({ Go1SensorModel bad(go1(), 0.0); }, std::invalid_argument);
  EXPECT_THROW(sensor_model_from_name("perfect"), std::invalid_argument);
}

TEST(Go1SensorModel, ApplyDoesNotAllocate) {
  Go1SensorModel m(go1(), kDt);
  RobotState st = truth_at(0);
  const long before = thread_allocations();
  for (int k = 0; k < 5000; ++k) {
    st = truth_at(k);
    m.apply(st);
  }
  m.reset(3);
  EXPECT_EQ(thread_allocations() - before, 0);
}

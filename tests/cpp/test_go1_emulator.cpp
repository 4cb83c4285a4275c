// The Go1 emulator (cpp/emulator/go1_emulator.hpp) driven through its per-datagram calls with bytes
// from encode_low_cmd(), no network: the applied torques against MujocoBackend driven directly
// (bit-equal), bad packets, the reply as decode_low_state() reads it, and every fault.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "app/source_dir.hpp"
#include "backends/go1/go1_wire.hpp"
#include "emulator/go1_emulator.hpp"

using namespace quadctl;

namespace {

std::string scene() { return std::string(quadctl::source_dir()) + "/models/go1/scene.xml"; }

Go1EmulatorOptions base_options() {
  Go1EmulatorOptions o;
  o.backend.scene_path = scene();
  return o;
}

MujocoBackendOptions reference_options(const Go1EmulatorOptions& o) {
  MujocoBackendOptions b = o.backend;
  b.quantize_wire = true;  // the reference quantises the doubles itself (go1_wire.hpp as_received)
  return b;
}

std::vector<uint8_t> bytes_of(const Go1LowCmd& c) {
  std::vector<uint8_t> b(kLowCmdLength);
  encode_low_cmd(c, b.data());
  return b;
}

// A servo command of every joint near the lying pose, with values that the wire quantises.
Go1LowCmd servo_command(MotorCommands* as_doubles = nullptr) {
  Go1LowCmd c;
  for (int i = 0; i < kNumJoints; ++i) {
    Go1MotorCmd& m = c.motorCmd[i];
    m.mode = kMotorServo;
    m.q = static_cast<float>(kLyingJoints[i % 3] + 0.05 * (i % 4) - 0.07);
    m.dq = static_cast<float>(0.1 * ((i % 3) - 1));
    m.Kp = 20.03f + static_cast<float>(i);
    m.Kd = 0.51f + 0.1f * static_cast<float>(i);
    m.tau = (i % 2 ? 0.65f : -0.65f) + 0.013f * static_cast<float>(i);
    if (as_doubles) {
      MotorCommand& d = as_doubles->joint[i];
      d.q = m.q;
      d.dq = m.dq;
      d.kp = m.Kp;
      d.kd = m.Kd;
      d.tau = m.tau;
    }
  }
  return c;
}

struct Reply {
  WireStatus status;
  Go1LowState state;
};

std::vector<Reply> replies(Go1Emulator& emu) {
  std::vector<Reply> out;
  uint8_t buf[kLowStateLength];
  while (emu.pop_outgoing(buf)) {
    Reply r{};
    r.status = decode_low_state(buf, sizeof(buf), r.state);
    out.push_back(r);
  }
  return out;
}

// One command in, one step, one reply: the lockstep cycle.
std::vector<Reply> cycle(Go1Emulator& emu, const std::vector<uint8_t>& cmd) {
  EXPECT_EQ(emu.receive(cmd.data(), cmd.size()), WireStatus::Ok);
  EXPECT_EQ(emu.step(), BackendStatus::Ok);
  emu.reply();
  return replies(emu);
}

void expect_same_state(const RobotState& a, const RobotState& b, int step) {
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_EQ(a.tau[i], b.tau[i]) << "joint " << i << " step " << step;
    EXPECT_EQ(a.q[i], b.q[i]) << "joint " << i << " step " << step;
    EXPECT_EQ(a.dq[i], b.dq[i]) << "joint " << i << " step " << step;
  }
}

}  // namespace

TEST(Go1Emulator, ServoCommandGivesTheBackendsTorquesBitForBit) {
  const Go1EmulatorOptions o = base_options();
  Go1Emulator emu(o);
  MujocoBackend ref(reference_options(o));
  MotorCommands doubles;
  const auto cmd = bytes_of(servo_command(&doubles));
  RobotState rs;
  for (int k = 0; k < 50; ++k) {
    cycle(emu, cmd);
    ref.write(doubles);
    ASSERT_EQ(ref.wait_next_tick(), BackendStatus::Ok);
    ref.read(rs);
    expect_same_state(emu.robot_state(), rs, k);
  }
  // the torques are not trivially zero: the servo law acts
  double sum = 0;
  for (double t : rs.tau) sum += std::abs(t);
  EXPECT_GT(sum, 1.0);
  EXPECT_EQ(emu.stats().commands_applied, 50u);
}

TEST(Go1Emulator, DampingModeIsTheBackendsDampingLaw) {
  const Go1EmulatorOptions o = base_options();
  // every motor 0x00: MujocoBackend's own damping (MotorCommands::damping)
  {
    Go1Emulator emu(o);
    MujocoBackend ref(o.backend);
    Go1LowCmd c;
    for (int i = 0; i < kNumJoints; ++i) c.motorCmd[i].mode = kMotorDamping;
    const auto cmd = bytes_of(c);
    MotorCommands damping;
    damping.damping = true;
    RobotState rs;
    for (int k = 0; k < 30; ++k) {
      cycle(emu, cmd);
      ref.write(damping);
      ref.wait_next_tick();
      ref.read(rs);
      expect_same_state(emu.robot_state(), rs, k);
    }
  }
  // a mix: joints 0, 4, 8 damped, the others in servo; per joint Kp 0, dq 0, Kd damping_kd, tau 0
  {
    Go1Emulator emu(o);
    MujocoBackend ref(reference_options(o));
    MotorCommands doubles;
    Go1LowCmd c = servo_command(&doubles);
    for (int i : {0, 4, 8}) {
      c.motorCmd[i].mode = kMotorDamping;
      doubles.joint[i] = MotorCommand{0.0, 0.0, 0.0, o.backend.damping_kd, 0.0};
    }
    const auto cmd = bytes_of(c);
    RobotState rs;
    for (int k = 0; k < 30; ++k) {
      const auto r = cycle(emu, cmd);
      ref.write(doubles);
      ref.wait_next_tick();
      ref.read(rs);
      expect_same_state(emu.robot_state(), rs, k);
      ASSERT_EQ(r.size(), 1u);
      EXPECT_EQ(r[0].state.motorState[0].mode, kMotorDamping);
      EXPECT_EQ(r[0].state.motorState[1].mode, kMotorServo);
    }
  }
}

TEST(Go1Emulator, SentinelsSwitchTheTermsOff) {
  const Go1EmulatorOptions o = base_options();
  Go1Emulator emu(o);
  MujocoBackend ref(reference_options(o));
  MotorCommands doubles;
  Go1LowCmd c = servo_command(&doubles);
  for (int i = 0; i < kNumJoints; ++i) {  // large gains: any leak of the P or D term would show
    Go1MotorCmd& m = c.motorCmd[i];
    m.Kp = 50.0f;
    m.Kd = 5.0f;
    if (i % 3 != 2) m.q = kPosStopF32;   // hips, thighs: no position term
    if (i % 3 != 1) m.dq = kVelStopF32;  // hips, calves: no velocity term
    doubles.joint[i] = MotorCommand{m.q, m.dq, m.Kp, m.Kd, m.tau};
  }
  const auto cmd = bytes_of(c);
  RobotState rs;
  for (int k = 0; k < 20; ++k) {
    cycle(emu, cmd);
    ref.write(doubles);
    ref.wait_next_tick();
    ref.read(rs);
    expect_same_state(emu.robot_state(), rs, k);
  }
  // hips: both terms off, so the applied torque is the feed-forward as the wire carries it
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const int i = 3 * leg;
    EXPECT_EQ(emu.robot_state().tau[i], wire_quantize(c.motorCmd[i].tau, kWireTauScale)) << i;
  }
}

TEST(Go1Emulator, UnknownModeIsDampedAndCounted) {
  const Go1EmulatorOptions o = base_options();
  Go1Emulator emu(o);
  Go1LowCmd c = servo_command();
  c.motorCmd[5].mode = 0x07;
  c.motorCmd[13].mode = 0x07;  // slot 13 is not a Go1 motor: not counted
  const auto r = cycle(emu, bytes_of(c));
  EXPECT_EQ(emu.stats().unknown_mode, 1u);
  const MotorCommand& m = emu.applied_commands().joint[5];
  EXPECT_EQ(m.kp, 0.0);
  EXPECT_EQ(m.dq, 0.0);
  EXPECT_EQ(m.kd, o.backend.damping_kd);
  EXPECT_EQ(m.tau, 0.0);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].state.motorState[5].mode, kMotorDamping);
}

TEST(Go1Emulator, BadPacketsAreCountedAndNotApplied) {
  Go1EmulatorOptions o = base_options();
  o.record_capacity = 64;
  Go1Emulator emu(o);
  const Go1LowCmd good = servo_command();
  cycle(emu, bytes_of(good));
  const MotorCommands first = emu.applied_commands();

  Go1LowCmd other = servo_command();
  for (auto& m : other.motorCmd) m.Kp = 3.0f;
  std::vector<uint8_t> b = bytes_of(other);
  std::vector<uint8_t> short_packet(b.begin(), b.begin() + 100);
  std::vector<uint8_t> bad_head = b;
  bad_head[0] = 0x00;
  std::vector<uint8_t> bad_level = bytes_of([&] {
    Go1LowCmd x = other;
    x.levelFlag = kHighLevel;
    return x;
  }());
  std::vector<uint8_t> bad_crc = b;
  bad_crc[30] ^= 0x40;
  EXPECT_EQ(emu.receive(short_packet.data(), short_packet.size()), WireStatus::Short);
  EXPECT_EQ(emu.receive(bad_head.data(), bad_head.size()), WireStatus::BadHead);
  EXPECT_EQ(emu.receive(bad_level.data(), bad_level.size()), WireStatus::BadLevel);
  EXPECT_EQ(emu.receive(bad_crc.data(), bad_crc.size()), WireStatus::BadCrc);
  EXPECT_EQ(emu.receive(nullptr, 0), WireStatus::Short);
  const Go1EmulatorStats& s = emu.stats();
  EXPECT_EQ(s.bad_packets[static_cast<int>(WireStatus::Short)], 2u);
  EXPECT_EQ(s.bad_packets[static_cast<int>(WireStatus::BadHead)], 1u);
  EXPECT_EQ(s.bad_packets[static_cast<int>(WireStatus::BadLevel)], 1u);
  EXPECT_EQ(s.bad_packets[static_cast<int>(WireStatus::BadCrc)], 1u);
  EXPECT_EQ(s.commands_received, 1u);
  // the step holds the first command: none of the bad ones was applied
  emu.step();
  EXPECT_EQ(s.commands_applied, 1u);
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(emu.applied_commands().joint[i].kp, first.joint[i].kp);
  // recorded: one command, five bad packets with their reasons
  EmulatorEvent e;
  std::vector<WireStatus> reasons;
  int commands = 0;
  while (emu.events()->try_pop(e)) {
    if (e.kind == EmulatorEvent::Kind::Command) ++commands;
    if (e.kind == EmulatorEvent::Kind::BadPacket) reasons.push_back(e.reason);
  }
  EXPECT_EQ(commands, 1);
  EXPECT_EQ(reasons, (std::vector<WireStatus>{WireStatus::Short, WireStatus::BadHead, WireStatus::BadLevel,
                                              WireStatus::BadCrc, WireStatus::Short}));
}

TEST(Go1Emulator, ReplyDecodesWithTickSnAndUnloadedFootForceOffset) {
  Go1EmulatorOptions o = base_options();
  o.backend.suspended = true;  // feet in the air: unloaded sensors read their offsets
  Go1Emulator emu(o);
  const auto cmd = bytes_of(Go1LowCmd{});  // InitCmdData's zero-torque command
  std::vector<Reply> r;
  for (int k = 1; k <= 5; ++k) {
    r = cycle(emu, cmd);
    ASSERT_EQ(r.size(), 1u);
    ASSERT_EQ(r[0].status, WireStatus::Ok);
    EXPECT_EQ(r[0].state.tick, static_cast<uint32_t>(k));
  }
  const Go1LowState& s = r[0].state;
  EXPECT_EQ(s.SN[0] & 0xFF, 4u);         // Go1
  EXPECT_EQ((s.SN[0] >> 8) & 0xFF, 3u);  // EDU
  for (int leg = 0; leg < kNumLegs; ++leg)
    EXPECT_EQ(s.footForce[leg], static_cast<int16_t>(std::lround(o.foot_sensor.offset[leg]))) << leg;
  EXPECT_EQ(s.bms.bms_status, 1);  // discharge
  EXPECT_GT(s.bms.SOC, 0);
  EXPECT_LT(s.bms.current, 0);
  EXPECT_GT(s.bms.cell_vol[0], 3000);
  EXPECT_LT(s.bms.cell_vol[0], 4300);
  // q, dq as the backend measured them; tauEst the applied torque at 1/256 N m
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_EQ(s.motorState[i].q, static_cast<float>(emu.robot_state().q[i]));
    EXPECT_EQ(s.motorState[i].mode, kMotorServo);
    EXPECT_GE(s.motorState[i].temperature, 20);
    EXPECT_LE(s.motorState[i].temperature, 60);
  }
  // level trunk: the quaternion is identity and rpy zero to float precision
  EXPECT_NEAR(s.imu.quaternion[0], 1.0f, 1e-6f);
  for (float a : s.imu.rpy) EXPECT_NEAR(a, 0.0f, 1e-5f);
}

TEST(Go1Emulator, LoadedFeetReadAboveTheContactThresholds) {
  const Go1EmulatorOptions o = base_options();  // lying: each foot carries about 27 N
  Go1Emulator emu(o);
  Go1LowCmd c;
  for (auto& m : c.motorCmd) m.mode = kMotorDamping;
  std::vector<Reply> r;
  for (int k = 0; k < 100; ++k) r = cycle(emu, bytes_of(c));
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_GT(r[0].state.footForce[leg], 220) << leg;  // the 200/220 counts users take for stance
    const double expect = o.foot_sensor.offset[leg] + o.foot_sensor.gain * emu.robot_state().foot_force[leg];
    EXPECT_EQ(r[0].state.footForce[leg], static_cast<int16_t>(std::lround(expect)));
  }
}

// ---- faults -------------------------------------------------------------------------------------

namespace {
std::vector<std::vector<Reply>> run_cycles(Go1Emulator& emu, int n) {
  const auto cmd = bytes_of(Go1LowCmd{});
  std::vector<std::vector<Reply>> out;
  for (int k = 0; k < n; ++k) out.push_back(cycle(emu, cmd));
  return out;
}
std::vector<uint32_t> ticks_sent(const std::vector<std::vector<Reply>>& rs) {
  std::vector<uint32_t> t;
  for (const auto& r : rs)
    for (const auto& x : r)
      if (x.status == WireStatus::Ok) t.push_back(x.state.tick);
  return t;
}
}  // namespace

TEST(Go1EmulatorFaults, LossDropsRepliesDeterministically) {
  Go1EmulatorOptions o = base_options();
  o.faults.loss = 0.3;
  o.faults.seed = 7;
  Go1Emulator a(o), b(o);
  const auto ta = ticks_sent(run_cycles(a, 200));
  const auto tb = ticks_sent(run_cycles(b, 200));
  EXPECT_EQ(ta, tb);  // same seed, same losses
  EXPECT_EQ(a.stats().dropped_loss + ta.size(), 200u);
  EXPECT_GT(a.stats().dropped_loss, 30u);  // 60 expected; binomial sd 6.5
  EXPECT_LT(a.stats().dropped_loss, 90u);
  EXPECT_EQ(a.stats().commands_applied, 200u);  // commands are applied regardless
  o.faults.seed = 8;
  Go1Emulator c(o);
  EXPECT_NE(ticks_sent(run_cycles(c, 200)), ta);
}

TEST(Go1EmulatorFaults, BurstLossDropsConsecutiveReplies) {
  Go1EmulatorOptions o = base_options();
  o.faults.burst_loss_time = 0.005;
  o.faults.burst_loss_count = 3;
  Go1Emulator emu(o);
  EXPECT_EQ(ticks_sent(run_cycles(emu, 10)), (std::vector<uint32_t>{1, 2, 3, 4, 8, 9, 10}));
  EXPECT_EQ(emu.stats().dropped_burst, 3u);
}

TEST(Go1EmulatorFaults, ReorderSwapsAReplyWithTheNext) {
  Go1EmulatorOptions o = base_options();
  o.faults.reorder = 1.0;
  Go1Emulator emu(o);
  const auto rs = run_cycles(emu, 6);
  EXPECT_EQ(rs[0].size(), 0u);  // held for its successor
  EXPECT_EQ(ticks_sent(rs), (std::vector<uint32_t>{2, 1, 4, 3, 6, 5}));
  EXPECT_EQ(emu.stats().reordered, 3u);
}

TEST(Go1EmulatorFaults, DelaySendsRepliesKTicksLate) {
  Go1EmulatorOptions o = base_options();
  o.faults.delay_ticks = 3;
  Go1Emulator emu(o);
  const auto rs = run_cycles(emu, 8);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(rs[k].size(), 0u);
  for (int k = 3; k < 8; ++k) {
    ASSERT_EQ(rs[k].size(), 1u);
    EXPECT_EQ(rs[k][0].state.tick, static_cast<uint32_t>(k + 1 - 3));  // built 3 steps earlier
  }
}

TEST(Go1EmulatorFaults, CorruptFlipsAByteTheCrcCatches) {
  Go1EmulatorOptions o = base_options();
  o.faults.corrupt = 1.0;
  Go1Emulator emu(o);
  for (const auto& r : run_cycles(emu, 50)) {
    ASSERT_EQ(r.size(), 1u);
    // the head or level byte may be the one flipped; otherwise the CRC fails
    EXPECT_NE(r[0].status, WireStatus::Ok);
  }
  EXPECT_EQ(emu.stats().corrupted, 50u);
}

TEST(Go1EmulatorFaults, SilenceAfterStopsRepliesNotCommands) {
  Go1EmulatorOptions o = base_options();
  o.faults.silence_after = 0.003;
  Go1Emulator emu(o);
  EXPECT_EQ(ticks_sent(run_cycles(emu, 10)), (std::vector<uint32_t>{1, 2}));
  EXPECT_EQ(emu.stats().commands_applied, 10u);
  EXPECT_EQ(emu.stats().dropped_silence, 8u);
}

TEST(Go1EmulatorFaults, OverheatedMotorReports0x08AndAppliesNoTorque) {
  Go1EmulatorOptions o = base_options();
  o.faults.overheat.push_back({4, 0.002});
  Go1Emulator emu(o);
  const auto cmd = bytes_of(servo_command());
  std::vector<Reply> r;
  for (int k = 1; k <= 2; ++k) r = cycle(emu, cmd);  // steps starting at 0 and 1 ms: servo
  EXPECT_EQ(r[0].state.motorState[4].mode, kMotorServo);
  EXPECT_NE(emu.robot_state().tau[4], 0.0);
  for (int k = 0; k < 5; ++k) r = cycle(emu, cmd);
  EXPECT_EQ(r[0].state.motorState[4].mode, kMotorOverheat);
  EXPECT_EQ(emu.robot_state().tau[4], 0.0);
  EXPECT_EQ(r[0].state.motorState[4].tauEst, 0.0f);
  EXPECT_GE(r[0].state.motorState[4].temperature, 90);
  EXPECT_EQ(r[0].state.motorState[3].mode, kMotorServo);
  EXPECT_NE(emu.robot_state().tau[3], 0.0);
}

TEST(Go1EmulatorFaults, PowerCutLeavesTheLegsLimp) {
  Go1EmulatorOptions o = base_options();
  o.backend.initial_pose = InitialPose::Standing;
  o.faults.power_cut_time = 0.3;
  Go1Emulator emu(o);
  Go1LowCmd c;  // hold the standing pose
  const std::array<float, 3> home = {0.0f, 0.9f, -1.8f};
  for (int i = 0; i < kNumJoints; ++i) {
    Go1MotorCmd& m = c.motorCmd[i];
    m.q = home[i % 3];
    m.dq = 0.0f;
    m.Kp = 60.0f;
    m.Kd = 2.0f;
  }
  const auto cmd = bytes_of(c);
  std::vector<Reply> r;
  for (int k = 0; k < 300; ++k) r = cycle(emu, cmd);
  const double standing_z = emu.robot_state().base_position.z();
  EXPECT_GT(standing_z, 0.22);
  for (int k = 0; k < 700; ++k) r = cycle(emu, cmd);
  ASSERT_EQ(r.size(), 1u);  // replies continue
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_EQ(r[0].state.motorState[i].mode, kMotorDamping) << i;
    EXPECT_EQ(emu.robot_state().tau[i], 0.0) << i;
  }
  EXPECT_LT(emu.robot_state().base_position.z(), standing_z - 0.08);  // it collapsed
}

TEST(Go1EmulatorFaults, SensorFaults) {
  Go1EmulatorOptions o = base_options();
  o.faults.no_foot_sensors = true;
  o.faults.imu_bias = {0.01, -0.02, 0.03};
  o.faults.joint_offset[7] = 0.1;
  Go1Emulator emu(o);
  const auto r = run_cycles(emu, 20).back();
  ASSERT_EQ(r.size(), 1u);
  const Go1LowState& s = r[0].state;
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(s.footForce[leg], 0);
  const RobotState& t = emu.robot_state();
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(s.imu.gyroscope[k], static_cast<float>(t.imu.gyro[k] + o.faults.imu_bias[k]));
  EXPECT_EQ(s.motorState[7].q, static_cast<float>(t.q[7] + 0.1));
  EXPECT_EQ(s.motorState[6].q, static_cast<float>(t.q[6]));
}

TEST(Go1EmulatorFaults, CommandTimeoutSwitchesToDamping) {
  Go1EmulatorOptions o = base_options();
  o.command_timeout = 0.005;
  o.record_capacity = 64;
  Go1Emulator emu(o);
  const auto cmd = bytes_of(servo_command());
  cycle(emu, cmd);               // applied at t = 0
  for (int k = 0; k < 4; ++k) {  // steps starting at 1..4 ms: held
    emu.step();
    EXPECT_EQ(emu.applied_commands().joint[0].kp, emu.applied_commands().joint[0].kp);
    EXPECT_GT(emu.applied_commands().joint[0].kp, 1.0) << k;
  }
  emu.step();  // starts at 5 ms: timed out
  EXPECT_EQ(emu.stats().timeouts, 1u);
  for (const MotorCommand& m : emu.applied_commands().joint) {
    EXPECT_EQ(m.kp, 0.0);
    EXPECT_EQ(m.kd, o.backend.damping_kd);
  }
  emu.reply();
  auto r = replies(emu);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].state.motorState[0].mode, kMotorDamping);
  cycle(emu, cmd);  // a command again: servo
  EXPECT_GT(emu.applied_commands().joint[0].kp, 1.0);
  int faults = 0;
  EmulatorEvent e;
  while (emu.events()->try_pop(e))
    if (e.kind == EmulatorEvent::Kind::Fault) ++faults;
  EXPECT_EQ(faults, 2);  // command_timeout, command_resumed
}

TEST(Go1EmulatorFaults, SameSeedSameBytes) {
  Go1EmulatorOptions o = base_options();
  o.faults.loss = 0.1;
  o.faults.corrupt = 0.1;
  o.faults.reorder = 0.1;
  o.faults.delay_ticks = 2;
  auto run = [&] {
    Go1Emulator emu(o);
    const auto cmd = bytes_of(servo_command());
    std::vector<uint8_t> all;
    uint8_t buf[kLowStateLength];
    for (int k = 0; k < 300; ++k) {
      emu.receive(cmd.data(), cmd.size());
      emu.step();
      emu.reply();
      while (emu.pop_outgoing(buf)) all.insert(all.end(), buf, buf + sizeof(buf));
    }
    return all;
  };
  const auto a = run();
  EXPECT_GT(a.size(), 200 * kLowStateLength);
  EXPECT_EQ(a, run());
}

TEST(Go1EmulatorFaults, BadOptionsAreRefused) {
  Go1EmulatorOptions o = base_options();
  o.faults.loss = 1.5;
  EXPECT_THROW(Go1Emulator{o}, std::invalid_argument);
  o = base_options();
  o.faults.overheat.push_back({12, 0.0});
  EXPECT_THROW(Go1Emulator{o}, std::invalid_argument);
  o = base_options();
  o.faults.delay_ticks = Go1Emulator::kMaxDelayTicks + 1;
  EXPECT_THROW(Go1Emulator{o}, std::invalid_argument);
}

// The mode machine as a table: every (mode, request, locomotion phase) against the outcome written
// out here by hand from the documented behaviour (docs/simulation.md "Modes and faults",
// cpp/control/mode_machine.hpp), not computed from the code under test. The same table is driven
// through the whole controller in tests/cpp/test_controller.cpp
// (ModeTableHoldsThroughTheController).
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "control/mode_machine.hpp"
#include "mode_table.hpp"

using namespace quadctl;

TEST(ModeMachine, EveryModeRequestAndPhaseAgainstTheTable) {
  int checked = 0;
  for (const ModeTableRow& row : kModeTable) {
    const bool gait = row.mode == ControlMode::Walk || row.mode == ControlMode::Trot;
    const LocomotionPhase phases_gait[] = {LocomotionPhase::Stepping, LocomotionPhase::StoppingToStand,
                                           LocomotionPhase::StoppingToLieDown};
    const LocomotionPhase phases_idle[] = {LocomotionPhase::Idle};
    for (const LocomotionPhase phase : gait ? std::vector<LocomotionPhase>(phases_gait, phases_gait + 3)
                                            : std::vector<LocomotionPhase>(phases_idle, phases_idle + 1)) {
      const ModeTransition t = next_mode(row.mode, row.request, phase);
      const std::string where = std::string(control_mode_name(row.mode)) + " + " +
                                mode_request_name(row.request) + " in " + locomotion_phase_name(phase);
      EXPECT_EQ(t.mode, row.next) << where << ": got " << control_mode_name(t.mode);
      EXPECT_EQ(t.action, row.action) << where << ": got " << mode_action_name(t.action);
      EXPECT_STREQ(t.code, row.code) << where;
      // The phase after: what a stop goes on to, stepping after a (re)start, unchanged otherwise.
      const LocomotionPhase want_phase = row.phase_after == kPhaseUnchanged ? phase : row.phase_after;
      EXPECT_EQ(t.phase, want_phase) << where << ": got " << locomotion_phase_name(t.phase);
      if (row.action == ModeAction::Ignore) {
        EXPECT_GT(std::strlen(t.text), 10u) << where << ": an ignored request says why";
        EXPECT_EQ(t.severity, row.request == ModeRequest::Resume ? Severity::Info : Severity::Warning)
            << where;
      }
      if (row.action == ModeAction::EStop) {
        EXPECT_EQ(t.severity, Severity::Warning) << where;
      }
      ++checked;
    }
  }
  // 7 modes x 7 requests, the two gait modes in 3 phases each.
  EXPECT_EQ(checked, 5 * 7 + 2 * 7 * 3);
}

TEST(ModeMachine, TableCoversEveryPairOnce) {
  for (int m = 0; m <= static_cast<int>(ControlMode::Damping); ++m)
    for (int r = 0; r <= static_cast<int>(ModeRequest::Resume); ++r) {
      int n = 0;
      for (const ModeTableRow& row : kModeTable)
        n += static_cast<int>(row.mode) == m && static_cast<int>(row.request) == r;
      EXPECT_EQ(n, 1) << control_mode_name(static_cast<ControlMode>(m)) << " + "
                      << mode_request_name(static_cast<ModeRequest>(r));
    }
}

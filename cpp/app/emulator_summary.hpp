// quadctl emulate-go1's end-of-run summary: the emulator's own counts (Go1EmulatorStats,
// Go1SportModeStats), what the serving loop measured (ServeStats) and the outputs' counts, as
// text (stdout) and as JSON (--summary FILE, through nlohmann-json).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>

#include "emulator/emulator_server.hpp"
#include "emulator/go1_emulator.hpp"
#include "emulator/go1_sport_mode_stand_in.hpp"

namespace quadctl {

// What the command measured around the emulator.
struct EmulatorRun {
  bool realtime = false;  // the clock: realtime or lockstep
  ServeStats serve;
  uint64_t record_events = 0;  // lines the record writer wrote (low level)
  uint64_t truth_published = 0, truth_dropped = 0;
};

// The low level (Go1Emulator) and the high level (Go1SportModeStandIn).
void print_emulator_summary(const Go1Emulator& emu, const EmulatorRun& run);
nlohmann::ordered_json emulator_summary_json(const Go1Emulator& emu, const EmulatorRun& run);
void print_emulator_summary(const Go1SportModeStandIn& emu, const EmulatorRun& run);
nlohmann::ordered_json emulator_summary_json(const Go1SportModeStandIn& emu, const EmulatorRun& run);

}  // namespace quadctl

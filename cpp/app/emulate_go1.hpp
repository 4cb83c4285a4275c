// quadctl emulate-go1: the Go1's low-level motor board on UDP, backed by MuJoCo
// (cpp/emulator/go1_emulator.hpp, docs/go1-emulator.md). argv[1] is "emulate-go1".
#pragma once

int emulate_go1_main(int argc, char** argv);

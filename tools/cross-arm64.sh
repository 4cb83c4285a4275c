#!/usr/bin/env bash
# The aarch64 (arm64) build of quadctl, cross-compiled on a Debian 12 x86_64 machine, and what can be
# checked of it here, under qemu-aarch64-static (docs/development.md, "The arm64 cross build").
# Idempotent; run as root (or with sudo available). Stages, each one's time printed:
#   packages  dpkg --add-architecture arm64; the cross tool chain (crossbuild-essential-arm64),
#             qemu-user-static and the :arm64 libraries the build links. Two dev packages are not
#             co-installable with their amd64 twins (liblcm-dev, libyaml-cpp-dev are not
#             Multi-Arch: same: apt would remove the x86 ones), so their :arm64 packages (and the
#             two run-time libraries, liblcm1, libyaml-cpp0.7) are unpacked into
#             build-arm64-deps/root instead, which the toolchain file searches
#   host      the x86 build in build/ (tools/setup.sh when there is none): the emulator and the
#             x86 side of the replay
#   build     build-arm64/: the full build without the Python module and the benchmarks, with
#             cmake/toolchain-aarch64-linux-gnu.cmake (lcm-gen is the host's); build-arm64-robot/:
#             the robot build (-DQUADCTL_SIMULATION=OFF: what runs on the robot's Jetson), checked
#             to need no MuJoCo and to refuse `quadctl sim` (exit 2)
#   tests     the C++ tests through ctest, each under qemu-aarch64-static (the toolchain's
#             CMAKE_CROSSCOMPILING_EMULATOR), QUADCTL_JOBS at a time: all of them (the codec, the
#             safety layers, the mode machine, the controller, the estimator, the no-allocation
#             tests, the loop, comm, the MuJoCo backend, ...) but three that cost minutes under
#             qemu: the estimator's accuracy table (test_estimator_accuracy, 4.5-9 min), and two
#             simulation-side fixtures that never run on a robot (test_go1_sport_mode_stand_in,
#             the emulator's high level, 1.5-4 min; test_go1_sensor_model, the simulated sensors,
#             0.5-1.5 min); the exhaustive safety-edge sweeps in one loaded mode (trot), as
#             tools/sanitizers.sh does. --all-tests: every test, in full (5-10 min). Then the
#             robot build's own tests (those without MuJoCo; its ctest), but the three that are the
#             full build's sources again and take a minute or more (test_controller,
#             test_controller_safety, test_go1_sensor_model): those ran in the full build
#   lockstep  the arm64 quadctl go1-low (the robot build's) under qemu against the x86 quadctl
#             emulate-go1 --lockstep, in a
#             private network namespace, on 127.0.0.1 only: stand up, trot 10 s at 0.2 m/s, lie down;
#             no fall, no fault, backend ok, lying at the end
#   replay    the demo log (quadctl sim, 30 s of trot; its sha256 against tests/data/reference_logs.json
#             where the CPU has FMA and AVX2) replayed through the x86 controller (bit for bit) and
#             the arm64 controller (tools/replay_controller.cpp); and the lockstep run's log (the
#             arm64 controller with the estimator) replayed through the x86 controller. Between the
#             two architectures the motor commands are not equal bit for bit (docs/development.md
#             says why): the stage fails when a field differs by more than QUADCTL_ARM64_MAX_DIFF
#             (default 1e-9; measured about 1e-12 N m, 1e-14 rad)
#   sim       (--sim only: 50-100 s under qemu) the arm64 quadctl sim demo run, MuJoCo's arm64 build
#             included, against the x86 log: hash and largest difference
# What they leave: build-arm64/cross-check/ (logs, summaries, the replays' motor commands).
#   tools/cross-arm64.sh [--all-tests] [--sim] [--no-lockstep] [--no-replay]
#   QUADCTL_JOBS   parallel compile jobs and ctest's tests (default: the cores)
set -euo pipefail
all_tests=0 with_sim=0 lockstep=1 replay=1 in_namespace=0
for a in "$@"; do
  case "$a" in
    --lockstep-pair) in_namespace=1 ;;  # internal: the lockstep pair, inside the namespace
    --all-tests) all_tests=1 ;;
    --sim) with_sim=1 ;;
    --no-lockstep) lockstep=0 ;;
    --no-replay) replay=0 ;;
    *) echo "usage: tools/cross-arm64.sh [--all-tests] [--sim] [--no-lockstep] [--no-replay]" >&2; exit 2 ;;
  esac
done
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
jobs=${QUADCTL_JOBS:-$(nproc)}
max_diff=${QUADCTL_ARM64_MAX_DIFF:-1e-9}
qemu=qemu-aarch64-static
out=build-arm64/cross-check
times=()
stage() {  # stage NAME COMMAND...: runs it, prints and records its time; a failure ends the script
  local name=$1 t0 rc=0
  shift
  echo "[arm64] ---- $name"
  t0=$(date +%s)
  # in a subshell outside any || list, so that set -e holds inside the stage's function
  set +e
  (
    set -e
    "$@"
  )
  rc=$?
  set -e
  times+=("$(printf '%-9s %4d s' "$name" $(($(date +%s) - t0)))")
  echo "[arm64] ---- $name: $(($(date +%s) - t0)) s (exit $rc)"
  if [ "$rc" != 0 ]; then
    printf '[arm64] %s\n' "${times[@]}"
    echo "[arm64] FAILED in stage $name" >&2
    exit "$rc"
  fi
}
sudo_cmd=""
[ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
# shellcheck source=tools/lib.sh
. tools/lib.sh

# ---- packages --------------------------------------------------------------------------------------
# The :arm64 packages of what the build links (Multi-Arch: same, installed beside the amd64 ones):
#   libmujoco-dev liburdfdom-dev libgtest-dev  the libraries (liburdfdom-dev brings tinyxml and
#                                              console_bridge)
#   libqhull-dev libgl-dev libopengl-dev       what Debian's mujocoConfig.cmake needs without depending
#                                              on it (the same quirks as x86: tools/setup.sh)
#   libglib2.0-0                               liblcm1's run-time dependency (liblcm1 itself is unpacked)
# and the host's (arch-independent or x86): the header-only libraries, lcm-gen, ip and unshare.
arm64_debs=(libmujoco-dev:arm64 liburdfdom-dev:arm64 libgtest-dev:arm64 libqhull-dev:arm64 libgl-dev:arm64
            libopengl-dev:arm64 libglib2.0-0:arm64)
host_debs=(crossbuild-essential-arm64 qemu-user-static cmake pkg-config liburdfdom-headers-dev libeigen3-dev
           libcli11-dev nlohmann-json3-dev liblcm-bin iproute2 util-linux)
# Not Multi-Arch: same: unpacked into build-arm64-deps/root (headers, the libraries, yaml-cpp's CMake
# package); the executables find the two libraries through their build RPATH.
unpacked=(liblcm1 liblcm-dev libyaml-cpp0.7 libyaml-cpp-dev)

unpack_deps() {
  local dir=build-arm64-deps p v have want=""
  for p in "${unpacked[@]}"; do
    v=$(apt-cache policy "$p:arm64" | awk '/Candidate:/ { print $2 }')
    [ -n "$v" ] && [ "$v" != "(none)" ] || { echo "[arm64] no candidate for $p:arm64 (apt-get update?)" >&2; return 1; }
    want+="$p=$v "
  done
  have=$(cat "$dir/root/.versions" 2>/dev/null || true)
  [ "$have" = "$want" ] && return 0
  echo "[arm64] unpacking ${unpacked[*]} (:arm64) into $dir/root"
  rm -rf "$dir/root" "$dir/debs"
  mkdir -p "$dir/debs" "$dir/root"
  # apt-get download: the packages' own files, nothing installed; as root apt warns that it cannot
  # drop to its sandbox user in this directory, which does not matter here
  (cd "$dir/debs" && apt-get download -q "${unpacked[@]/%/:arm64}" 2>&1 | grep -v "unsandboxed" || true)
  local deb
  for deb in "$dir"/debs/*.deb; do dpkg-deb -x "$deb" "$dir/root"; done
  [ -e "$dir/root/usr/lib/aarch64-linux-gnu/liblcm.so" ] && [ -e "$dir/root/usr/lib/aarch64-linux-gnu/libyaml-cpp.so" ] ||
    { echo "[arm64] unpacking failed: liblcm.so or libyaml-cpp.so missing in $dir/root" >&2; return 1; }
  echo "$want" > "$dir/root/.versions"
}

packages() {
  if ! dpkg --print-foreign-architectures | grep -qx arm64; then
    echo "[arm64] dpkg --add-architecture arm64"
    $sudo_cmd dpkg --add-architecture arm64
    $sudo_cmd apt-get update -qq
  fi
  apt_ensure "${host_debs[@]}" "${arm64_debs[@]}"
  command -v ccache >/dev/null || echo "[arm64] no ccache (tools/setup.sh --test installs it): every build compiles everything"
  unpack_deps || { $sudo_cmd apt-get update -qq && unpack_deps; }
}

# ---- host: the x86 build ---------------------------------------------------------------------------
host() {
  if [ ! -f build/CMakeCache.txt ] || [ ! -x .venv/bin/python ]; then bash tools/setup.sh; fi
  cmake -S . -B build >/dev/null  # the targets of a changed CMakeLists.txt (replay_controller)
  nice cmake --build build -j"$jobs" --target quadctl replay_controller
}

# ---- build: the cross builds -----------------------------------------------------------------------
cross_configure_and_build() {  # $1: build dir, $2...: extra CMake options
  local dir=$1
  shift
  cmake -S . -B "$dir" -DCMAKE_TOOLCHAIN_FILE="$repo/cmake/toolchain-aarch64-linux-gnu.cmake" \
        -DCMAKE_BUILD_TYPE=Release -DQUADCTL_PYTHON_MODULE=OFF -DQUADCTL_BENCHMARKS=OFF "$@" >/dev/null
  nice cmake --build "$dir" -j"$jobs"
  readelf -h "$dir/quadctl" | grep -q "Machine: *AArch64" ||
    { echo "[arm64] $dir/quadctl is not an aarch64 executable" >&2; return 1; }
}

build() {
  cross_configure_and_build build-arm64
  cross_configure_and_build build-arm64-robot -DQUADCTL_SIMULATION=OFF
  if readelf -d build-arm64-robot/quadctl | grep -q libmujoco; then
    echo "[arm64] build-arm64-robot/quadctl links MuJoCo" >&2
    return 1
  fi
  local rc=0 err
  err=$($qemu build-arm64-robot/quadctl sim 2>&1) || rc=$?
  if [ "$rc" != 2 ] || ! grep -q "built without simulation" <<<"$err"; then
    echo "[arm64] build-arm64-robot/quadctl sim: exit $rc, expected 2 (built without simulation): $err" >&2
    return 1
  fi
  echo "[arm64] build-arm64-robot/quadctl: no MuJoCo; quadctl sim refused (exit 2, built without simulation)"
}

# ---- tests: ctest under qemu -----------------------------------------------------------------------
tests() {
  if [ "$all_tests" = 1 ]; then
    ctest --test-dir build-arm64 --output-on-failure -j"$jobs"
  else
    # the exhaustive sweeps (24 joint limits, 24 joint speeds, each from a fresh stand-up) in the trot,
    # which goes through every stage of the step, as tools/sanitizers.sh does under ASan
    GTEST_FILTER="-*LoadedMode.JointLimitTrips*:*LoadedMode.MeasuredJointSpeed*" \
      ctest --test-dir build-arm64 --output-on-failure -j"$jobs" \
      -E '^(test_estimator_accuracy|test_go1_sport_mode_stand_in|test_go1_sensor_model)$'
    $qemu build-arm64/test_controller_safety --gtest_brief=1 \
      --gtest_filter='*LoadedMode.JointLimitTrips*/trot:*LoadedMode.MeasuredJointSpeed*/trot'
  fi
  echo "[arm64] the robot build's tests"
  ctest --test-dir build-arm64-robot --output-on-failure -j"$jobs" \
    -E '^(test_controller|test_controller_safety|test_go1_sensor_model)$'
}

# ---- lockstep: arm64 go1-low against the x86 emulator ----------------------------------------------
# Both in one private network namespace whose only interface is loopback (docs/design.md §8); go1-low
# talks to 127.0.0.1 only, and with QUADCTL_TEST set refuses any other address.
SCENARIO=(--velocity 0.2 0 0 --at 1:stand --at 4:trot --at 14:lie_down)
LOCKSTEP_DURATION=18
lockstep_pair() {  # runs inside the namespace
  ip link set lo up
  export QUADCTL_TEST=1
  build/quadctl emulate-go1 --lockstep --no-lcm --quiet --summary "$out/emulator.json" 2> "$out/emulator.err" &
  local emu=$! rc=0
  sleep 0.5  # bound before go1-low's first command (it would retry anyway)
  # qemu runs a controller step in about 0.3 ms (4 us natively), and the shared machine can starve
  # the emulator or qemu well beyond the 15 ms link timeout: a relaxed link, looser than
  # tests/python/test_go1_low.py's 0.1 s (a loss of the link is tested there, not here)
  $qemu build-arm64-robot/quadctl go1-low --robot-ip 127.0.0.1 --quiet --no-lcm --summary "$out/go1_low.json" \
    --log "$out/go1_low.lcm" --link-timeout 0.25 --set safety.max_stale_ticks=300 "${SCENARIO[@]}" \
    --duration "$LOCKSTEP_DURATION" > "$out/go1_low.out" 2> "$out/go1_low.err" || rc=$?
  kill -TERM "$emu"
  wait "$emu" || { echo "[arm64] the emulator failed:"; cat "$out/emulator.err"; rc=1; }
  return "$rc"
}

lockstep() {
  mkdir -p "$out"
  local unshare=(unshare -n)
  [ "$(id -u)" -ne 0 ] && unshare=(unshare -rn)
  local t0 rc=0
  t0=$(date +%s.%N)
  "${unshare[@]}" bash "$0" --lockstep-pair || rc=$?
  if [ "$rc" != 0 ]; then
    echo "[arm64] go1-low (arm64) exited $rc:"
    cat "$out/go1_low.err"
    return 1
  fi
  PYTHONPATH=python .venv/bin/python - "$out" "$t0" "$(date +%s.%N)" <<'EOF'
import json, sys
import lcm
from quadctl.msgs.quadctl_lcm import status_t
out, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
g = json.load(open(f"{out}/go1_low.json"))
e = json.load(open(f"{out}/emulator.json"))
faults = [status_t.decode(m.data) for m in lcm.EventLog(f"{out}/go1_low.lcm", "r") if m.channel == "QUADCTL_STATUS"]
faults = [f"{s.code}: {s.text}" for s in faults if s.severity == status_t.FAULT]
print(f"[arm64] go1-low (arm64, qemu) against emulate-go1 --lockstep (x86): {g['sim_time']:.1f} s of controller time in "
      f"{g['wall_time']:.1f} s wall (real-time factor {g['real_time_factor']:.2f}); emulator {e['steps']} steps, "
      f"{e['commands_per_second']:.0f} commands per wall second")
print(f"[arm64]   trot {g['walk_time']:.1f} s, walked {g['distance']:.2f} m (estimate; emulator's trunk at "
      f"x {e['trunk_position'][0]:.2f} m), falls {g['falls']}, faults {len(faults)}, backend {g['backend_status']}, "
      f"final mode {g['final_mode']}")
print(f"[arm64]   controller step under qemu: median {1e3 * g['compute_time_median']:.3f} ms, p99 "
      f"{1e3 * g['compute_time_p99']:.3f} ms; overruns {g['overruns']}, stale ticks {g['stale_ticks']} of {g['ticks']}; "
      f"allocations {g['allocations']}")
problems = []
if g["falls"] or g["fell"]: problems.append(f"{g['falls']} falls")
if faults: problems.append("faults: " + "; ".join(faults))
if g["backend_status"] != "ok": problems.append(f"backend {g['backend_status']}")
if g["final_mode"] != "passive": problems.append(f"final mode {g['final_mode']}, not passive (lying)")
if g["walk_time"] < 9.5 or g["distance"] < 1.5: problems.append(f"walked {g['distance']:.2f} m in {g['walk_time']:.1f} s")
if g["allocations"]: problems.append(f"{g['allocations']} allocations in the control loop")
if problems:
    print("[arm64] the lockstep run failed: " + ", ".join(problems), file=sys.stderr)
    sys.exit(1)
EOF
}

# ---- replay: the controller alone on recorded states, x86 against arm64 ------------------------------
replay() {
  mkdir -p "$out"
  local demo=(--duration 30 --gait trot) log=$out/demo.lcm
  build/quadctl sim --no-lcm --quiet "${demo[@]}" --log "$log" > /dev/null
  local sha want
  sha=$(sha256sum "$log" | cut -d' ' -f1)
  want=$(.venv/bin/python -c 'import json; print(json.load(open("tests/data/reference_logs.json"))["runs"]["demo"]["sha256"])')
  if grep -qw fma /proc/cpuinfo && grep -qw avx2 /proc/cpuinfo; then
    [ "$sha" = "$want" ] || { echo "[arm64] the x86 demo log's sha256 $sha is not the reference $want" >&2; return 1; }
    echo "[arm64] the x86 demo log (quadctl sim ${demo[*]}): sha256 $sha, the reference's"
  else
    echo "[arm64] the x86 demo log: sha256 $sha (no FMA/AVX2 on this CPU: not checked against the reference)"
  fi
  echo "[arm64] x86 controller, the demo's states:"
  build/replay_controller "$log" "${demo[@]}" --commands-out "$out/demo-x86.commands"
  echo "[arm64] arm64 controller (qemu), the demo's states, against the x86 replay:"
  $qemu build-arm64/replay_controller "$log" "${demo[@]}" --commands-out "$out/demo-arm64.commands" \
    --reference "$out/demo-x86.commands" --max-diff "$max_diff"
  if [ -f "$out/go1_low.lcm" ]; then
    echo "[arm64] x86 controller, the lockstep run's states (the arm64 controller's log, the estimator in the loop):"
    build/replay_controller "$out/go1_low.lcm" --robot --set safety.max_stale_ticks=300 "${SCENARIO[@]}" \
      --max-diff "$max_diff"
  fi
}

# ---- sim: the arm64 simulation (MuJoCo's arm64 build too) ------------------------------------------
sim() {
  mkdir -p "$out"
  local t0
  t0=$(date +%s)
  $qemu build-arm64/quadctl sim --no-lcm --quiet --duration 30 --gait trot --log "$out/demo-arm64-sim.lcm" \
    --summary "$out/demo-arm64-sim.json" > /dev/null
  [ -f "$out/demo.lcm" ] || build/quadctl sim --no-lcm --quiet --duration 30 --gait trot --log "$out/demo.lcm" > /dev/null
  echo "[arm64] quadctl sim (arm64, qemu) of the demo: $(($(date +%s) - t0)) s wall; sha256 $(sha256sum "$out/demo-arm64-sim.lcm" | cut -d' ' -f1)"
  PYTHONPATH=python .venv/bin/python - "$out" <<'EOF'
import sys
import lcm
import numpy as np
from quadctl.msgs.quadctl_lcm import controller_state_t, robot_state_t
def read(path):
    pos, tau = [], []
    for e in lcm.EventLog(path, "r"):
        if e.channel == "QUADCTL_ROBOT_STATE": pos.append(robot_state_t.decode(e.data).base_position)
        elif e.channel == "QUADCTL_CONTROLLER_STATE": tau.append(controller_state_t.decode(e.data).tau_cmd)
    return np.array(pos), np.array(tau)
(pa, ta), (pb, tb) = read(f"{sys.argv[1]}/demo.lcm"), read(f"{sys.argv[1]}/demo-arm64-sim.lcm")
print(f"[arm64]   against the x86 run: trunk position max |difference| {np.linalg.norm(pa - pb, axis=1).max():.3g} m, "
      f"motor torque command max |difference| {np.abs(ta - tb).max():.3g} N m over {len(ta)} ticks")
EOF
}

if [ "$in_namespace" = 1 ]; then
  lockstep_pair
  exit
fi
start=$(date +%s)
stage packages packages
stage host host
stage build build
stage tests tests
[ "$lockstep" = 1 ] && stage lockstep lockstep
[ "$replay" = 1 ] && stage replay replay
[ "$with_sim" = 1 ] && stage sim sim
printf '[arm64] %s\n' "${times[@]}"
echo "[arm64] passed in $(($(date +%s) - start)) s"

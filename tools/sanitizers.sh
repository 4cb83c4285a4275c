#!/usr/bin/env bash
# The C++ tests under the sanitizers (CI runs this after tools/test.sh, which installs what the
# build needs), built -O1 -g1 (line tables) through ccache when it is installed:
#   build-asan/  AddressSanitizer + UndefinedBehaviorSanitizer (and LeakSanitizer): every C++ test
#                but the estimator's accuracy table (minutes of simulated walking that add nothing
#                the other tests' controller steps do not; the Release run bounds it), the
#                exhaustive safety edge sweeps in one loaded mode (trot: every stage of the step; the
#                Release run sweeps all six), and a short simulated run of the executable with the
#                state estimator in the loop; ctest runs the tests QUADCTL_JOBS at a time
#   build-tsan/  ThreadSanitizer: test_comm, test_comm_commands and test_comm_log (the lock-free
#                rings, the LCM receive and publish threads), and a short simulated run of the
#                executable (control + publish threads)
# Only the libraries, the executable and the tests are built: no Python module, no benchmarks.
# A finding fails the run (UBSan does not recover, TSan halts on the first report).
#   tools/sanitizers.sh [asan] [tsan]    (default: both)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
jobs=${QUADCTL_JOBS:-$(nproc)}
which=("$@")
[ ${#which[@]} -eq 0 ] && which=(asan tsan)

configure_and_build() {  # $1: build dir, $2: sanitizers, $3...: targets
  local dir=$1 sanitize=$2
  shift 2
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
        -DQUADCTL_SANITIZE="$sanitize" -DQUADCTL_PYTHON_MODULE=OFF -DQUADCTL_BENCHMARKS=OFF >/dev/null
  local targets=()
  for t in "$@"; do targets+=(--target "$t"); done
  cmake --build "$dir" -j"$jobs" "${targets[@]}"
}

sim_run() {  # $1: build dir, then quadctl options; the demo's scenario (stand up, 3 s of trot),
             # checked for 0 allocations
  local out dir=$1
  shift
  out=$(mktemp -d)
  "$dir/quadctl" sim --no-lcm --quiet --duration 6 --gait trot "$@" --log "$out/run.lcm" \
      --summary "$out/summary.json" > "$out/stdout" || { cat "$out/stdout"; exit 1; }
  grep -q '"allocations": 0,' "$out/summary.json" || {
    echo "[sanitizers] $dir/quadctl: the control loop allocated:" >&2
    grep '"allocations"' "$out/summary.json" >&2
    exit 1
  }
  rm -rf "$out"
}

for w in "${which[@]}"; do
  case "$w" in
    asan)
      echo "[sanitizers] AddressSanitizer + UndefinedBehaviorSanitizer: build-asan/"
      configure_and_build build-asan address,undefined all
      export ASAN_OPTIONS=detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1
      export UBSAN_OPTIONS=print_stacktrace=1
      GTEST_FILTER="-EstimatorAccuracy.*:*LoadedMode.JointLimitTrips*:*LoadedMode.MeasuredJointSpeed*" \
        ctest --test-dir build-asan --output-on-failure -j"$jobs"
      build-asan/test_controller_safety --gtest_brief=1 \
        --gtest_filter='*LoadedMode.JointLimitTrips*/trot:*LoadedMode.MeasuredJointSpeed*/trot'
      sim_run build-asan --set controller.pose_source=estimator
      echo "[sanitizers] build-asan/quadctl sim (estimator in the loop): no finding, 0 allocations in the control loop"
      ;;
    tsan)
      echo "[sanitizers] ThreadSanitizer: build-tsan/"
      configure_and_build build-tsan thread test_comm test_comm_commands test_comm_log quadctl
      export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$repo/tools/tsan.supp"
      ctest --test-dir build-tsan --output-on-failure -R '^test_comm(_commands|_log)?$'
      sim_run build-tsan
      echo "[sanitizers] build-tsan/quadctl sim: no finding, 0 allocations in the control loop"
      ;;
    *) echo "usage: tools/sanitizers.sh [asan] [tsan]" >&2; exit 2 ;;
  esac
done
echo "[sanitizers] done"

#!/usr/bin/env bash
# libFuzzer runs of every decoder of outside bytes (tests/fuzz/fuzz_*.cpp; CI runs this for 60 s a
# target after the sanitizers). Builds build-fuzz/ with Debian's clang (installed with apt-get if
# missing, as tools/setup.sh does its packages: root or sudo), then runs each target for
# SECONDS_PER_TARGET on a copy of its seed corpus (tests/fuzz/corpus/<target>/ is never written),
# under ASan + UBSan (+ LeakSanitizer). Prints per target: executions, exec/s, coverage (cov / ft),
# the corpus size before and after, and any crash / leak / timeout / out-of-memory input found.
# Exit status 1 if a target found one.
#   tools/fuzz.sh [SECONDS_PER_TARGET] [target...]    (default: 60 s, every target)
#   targets: lcm_commands path_file config go1_wire go1_emulator (fuzz_ prefix optional)
# Runs are kept in build-fuzz/runs/<target>/ (log, corpus, artifacts) until the next run.
# Reproduce a finding: build-fuzz/fuzz_<target> FILE (and add FILE to the seed corpus once fixed).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
jobs=${QUADCTL_JOBS:-$(nproc)}
seconds=60
if [ $# -gt 0 ] && [[ "$1" =~ ^[0-9]+$ ]]; then
  seconds=$1
  shift
fi
all=(lcm_commands path_file config go1_wire go1_emulator)
targets=()
for t in "$@"; do
  t=${t#fuzz_}
  [ -f "tests/fuzz/fuzz_$t.cpp" ] || { echo "usage: tools/fuzz.sh [SECONDS] [${all[*]}]" >&2; exit 2; }
  targets+=("$t")
done
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")

# Debian 12's clang 14 with its runtime libraries (libFuzzer, ASan, UBSan: libclang-rt-14-dev,
# only recommended by clang).
debs=(clang libclang-rt-14-dev)
missing=()
for p in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[fuzz] installing Debian packages: ${missing[*]}"
  sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

echo "[fuzz] building build-fuzz/ (clang, libFuzzer + ASan + UBSan)"
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DQUADCTL_FUZZ=ON \
      >/dev/null
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "fuzz_$t"); done
cmake --build build-fuzz -j"$jobs" "${build_targets[@]}"

export ASAN_OPTIONS=detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
found=0
summary=()
for t in "${targets[@]}"; do
  run="build-fuzz/runs/$t"
  rm -rf "$run"
  mkdir -p "$run/corpus" "$run/artifacts"
  cp tests/fuzz/corpus/"$t"/* "$run/corpus/" 2>/dev/null || true
  seeds=$(find "$run/corpus" -type f | wc -l)
  dict=()
  [ -f "tests/fuzz/$t.dict" ] && dict=(-dict="tests/fuzz/$t.dict")
  echo "[fuzz] fuzz_$t: ${seconds} s from $seeds seeds"
  rc=0
  "build-fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$run/artifacts/" "${dict[@]}" "$run/corpus" > "$run/log" 2>&1 || rc=$?
  last=$(grep -E '^#[0-9]+' "$run/log" | tail -1 || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$run/log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$run/log")
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p' <<<"$last")
  findings=$(find "$run/artifacts" -type f | sort)
  line=$(printf '%-14s %10s execs %7s exec/s  cov %5s  ft %6s  corpus %3s seeds -> %s' "$t" "${execs:-?}" \
         "${rate:-?}" "${cov:-?}" "${ft:-?}" "$seeds" "${corp:-?}")
  if [ -n "$findings" ] || [ "$rc" -ne 0 ]; then
    found=1
    line+="  FOUND (exit $rc): ${findings:-see $run/log}"
    echo "[fuzz] fuzz_$t found something (exit $rc); the end of $run/log:" >&2
    tail -40 "$run/log" >&2
  fi
  summary+=("$line")
  echo "[fuzz] $line"
done
echo "[fuzz] summary (${seconds} s a target; runs in build-fuzz/runs/):"
printf '  %s\n' "${summary[@]}"
[ "$found" -eq 0 ] || { echo "[fuzz] FAILED: a target found a crash, leak, timeout or out-of-memory input" >&2; exit 1; }
echo "[fuzz] done: no finding"

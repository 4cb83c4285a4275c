#!/usr/bin/env bash
# libFuzzer runs of every decoder of outside bytes (tests/fuzz/fuzz_*.cpp). Builds build-fuzz/ with
# Debian's clang (installed with apt-get if missing: root or sudo), then runs each target for
# SECONDS_PER_TARGET, as many targets at a time as there are cores (QUADCTL_JOBS), under ASan +
# UBSan (+ LeakSanitizer), on a copy of its corpus: the seeds tests/fuzz/corpus/<target>/ (written
# by tests/fuzz/make_corpus.py) and the inputs earlier long runs found, tests/fuzz/grown/<target>/.
# Prints per target: executions, exec/s, coverage (cov / ft), the corpus size before and after,
# and any crash / leak / timeout / out-of-memory input found. Exit status 1 if a target found one.
#   tools/fuzz.sh [--grow] [SECONDS_PER_TARGET] [target...]    (default: 20 s, every target)
#   targets: lcm_commands path_file config go1_wire go1_emulator (fuzz_ prefix optional)
#   --grow   afterwards, merge what the run found into tests/fuzz/grown/<target>/ (libFuzzer's
#            -merge=1: only inputs that add coverage), to commit. CI runs 20 s a target; before a
#            release, run `tools/fuzz.sh --grow 600` and commit the grown corpus.
# Runs are kept in build-fuzz/runs/<target>/ (log, corpus, artifacts) until the next run.
# Reproduce a finding: build-fuzz/fuzz_<target> FILE (and add FILE to the seed corpus once fixed).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
jobs=${QUADCTL_JOBS:-$(nproc)}
seconds=20 grow=0
if [ $# -gt 0 ] && [ "$1" = --grow ]; then
  grow=1
  shift
fi
if [ $# -gt 0 ] && [[ "$1" =~ ^[0-9]+$ ]]; then
  seconds=$1
  shift
fi
all=(lcm_commands path_file config go1_wire go1_emulator)
targets=()
for t in "$@"; do
  t=${t#fuzz_}
  [ -f "tests/fuzz/fuzz_$t.cpp" ] || { echo "usage: tools/fuzz.sh [--grow] [SECONDS] [${all[*]}]" >&2; exit 2; }
  targets+=("$t")
done
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")

# Debian 12's clang 14 with its runtime libraries (libFuzzer, ASan, UBSan: libclang-rt-14-dev,
# only recommended by clang).
# shellcheck source=tools/lib.sh
. tools/lib.sh
apt_ensure clang libclang-rt-14-dev

echo "[fuzz] building build-fuzz/ (clang, libFuzzer + ASan + UBSan)"
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
      -DCMAKE_CXX_COMPILER=clang++ -DQUADCTL_FUZZ=ON \
      >/dev/null
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "fuzz_$t"); done
cmake --build build-fuzz -j"$jobs" "${build_targets[@]}"

export ASAN_OPTIONS=detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
fuzz_one() {  # $1: target; writes build-fuzz/runs/<target>/{log,corpus,artifacts,summary}
  local t=$1 run="build-fuzz/runs/$1" seeds rc=0 last execs rate cov ft corp findings line dict=()
  rm -rf "$run"
  mkdir -p "$run/corpus" "$run/artifacts"
  cp tests/fuzz/corpus/"$t"/* "$run/corpus/" 2>/dev/null || true
  cp tests/fuzz/grown/"$t"/* "$run/corpus/" 2>/dev/null || true
  seeds=$(find "$run/corpus" -type f | wc -l)
  [ -f "tests/fuzz/$t.dict" ] && dict=(-dict="tests/fuzz/$t.dict")
  echo "[fuzz] fuzz_$t: ${seconds} s from $seeds inputs"
  "build-fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$run/artifacts/" "${dict[@]}" "$run/corpus" > "$run/log" 2>&1 || rc=$?
  last=$(grep -E '^#[0-9]+' "$run/log" | tail -1 || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$run/log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$run/log")
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p' <<<"$last")
  findings=$(find "$run/artifacts" -type f | sort)
  line=$(printf '%-14s %10s execs %7s exec/s  cov %5s  ft %6s  corpus %3s inputs -> %s' "$t" "${execs:-?}" \
         "${rate:-?}" "${cov:-?}" "${ft:-?}" "$seeds" "${corp:-?}")
  if [ -n "$findings" ] || [ "$rc" -ne 0 ]; then
    line+="  FOUND (exit $rc): ${findings:-see $run/log}"
    echo "[fuzz] fuzz_$t found something (exit $rc); the end of $run/log:" >&2
    tail -40 "$run/log" >&2
  elif [ "$grow" = 1 ]; then
    # What the run found beyond the seeds and the grown corpus (-merge=1 keeps an input only if it
    # adds coverage to the first directory) becomes the new grown corpus, minus the seeds.
    local merged="$run/merged" before f
    mkdir -p "tests/fuzz/grown/$t" "$merged"
    before=$(find "tests/fuzz/grown/$t" -type f | wc -l)
    cp tests/fuzz/corpus/"$t"/* tests/fuzz/grown/"$t"/* "$merged/" 2>/dev/null || true
    if "build-fuzz/fuzz_$t" -merge=1 -timeout=10 -rss_limit_mb=2048 "$merged" "$run/corpus" \
        > "$run/merge.log" 2>&1; then
      rm -rf "tests/fuzz/grown/$t"
      mkdir -p "tests/fuzz/grown/$t"
      for f in "$merged"/*; do
        [ -e "tests/fuzz/corpus/$t/$(basename "$f")" ] || cp "$f" "tests/fuzz/grown/$t/"
      done
      line+="  grown $before -> $(find "tests/fuzz/grown/$t" -type f | wc -l)"
    else
      line+="  (merge failed: $run/merge.log)"
    fi
  fi
  echo "$line" > "$run/summary"
  echo "[fuzz] $line"
}

for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  fuzz_one "$t" &
done
wait
found=0
echo "[fuzz] summary (${seconds} s a target; runs in build-fuzz/runs/):"
for t in "${targets[@]}"; do
  line=$(cat "build-fuzz/runs/$t/summary" 2>/dev/null || echo "$t: no summary (the run died)")
  echo "  $line"
  [[ "$line" == *FOUND* || "$line" == *"no summary"* ]] && found=1
done
[ "$found" -eq 0 ] || { echo "[fuzz] FAILED: a target found a crash, leak, timeout or out-of-memory input" >&2; exit 1; }
echo "[fuzz] done: no finding"

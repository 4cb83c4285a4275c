#!/usr/bin/env bash
# Formatting and lint, as CI checks them (.ci/run):
#   clang-format (.clang-format; Debian 12's clang-format 14) over the C++ in cpp/, tests/cpp/,
#   tests/fuzz/ and tools/bench/: a file that clang-format would change is an error;
#   ruff (pyproject.toml, [tool.ruff]; pinned in tools/requirements-test.txt) over python/, tests/
#   and tools/.
# Sets up what it needs first (tools/setup.sh --test --lint). Exit status non-zero on any finding.
#   tools/lint.sh          check
#   tools/lint.sh --fix    rewrite the files instead: clang-format -i, ruff check --fix
set -euo pipefail
fix=0
for a in "$@"; do
  case "$a" in
    --fix) fix=1 ;;
    *) echo "usage: tools/lint.sh [--fix]" >&2; exit 2 ;;
  esac
done
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
bash tools/setup.sh --test --lint

mapfile -t cxx < <(find cpp tests/cpp tests/fuzz tools/bench -name '*.cpp' -o -name '*.hpp' | LC_ALL=C sort)
status=0
echo "[lint] clang-format ($(clang-format --version | grep -o 'version [0-9.]*')): ${#cxx[@]} C++ files"
if [ "$fix" = 1 ]; then
  clang-format -i "${cxx[@]}"
else
  for f in "${cxx[@]}"; do
    n=$(clang-format --dry-run "$f" 2>&1 | grep -c 'warning:' || true)
    if [ "$n" != 0 ]; then
      echo "  $f: $n places to reformat (clang-format --dry-run $f shows them)"
      status=1
    fi
  done
fi
echo "[lint] ruff ($(.venv/bin/ruff --version)): python/ tests/ tools/"
if [ "$fix" = 1 ]; then
  .venv/bin/ruff check --fix python tests tools || status=1
else
  .venv/bin/ruff check python tests tools || status=1
fi
if [ "$status" != 0 ]; then
  echo "[lint] failed: tools/lint.sh --fix rewrites the files (then review the diff)" >&2
fi
exit "$status"

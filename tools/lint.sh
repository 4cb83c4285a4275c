#!/usr/bin/env bash
# Formatting and lint, as CI checks them (first, .ci/run): a slip shows in seconds.
#   clang-format (.clang-format; Debian 12's clang-format 14), one call over the C++ in cpp/,
#   tests/cpp/, tests/fuzz/ and tools/ (bench/, replay_controller.cpp): a file that clang-format
#   would change is an error;
#   ruff (pyproject.toml, [tool.ruff]; pinned in tools/requirements-lint.txt) over python/, tests/
#   and tools/.
# Sets up only what it needs (clang-format from Debian, ruff in .venv/), not the build. Exit status
# non-zero on any finding.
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
# shellcheck source=tools/lib.sh
. tools/lib.sh
apt_ensure clang-format  # 14 on Debian 12: the version .clang-format is for
venv_ensure
pip_requirements tools/requirements-lint.txt

mapfile -t cxx < <(find cpp tests/cpp tests/fuzz tools -name '*.cpp' -o -name '*.hpp' | LC_ALL=C sort)
status=0
echo "[lint] clang-format ($(clang-format --version | grep -o 'version [0-9.]*')): ${#cxx[@]} C++ files"
if [ "$fix" = 1 ]; then
  clang-format -i "${cxx[@]}"
else
  report=$(clang-format --dry-run -Werror "${cxx[@]}" 2>&1) || status=1
  if [ "$status" != 0 ]; then
    # One line per file: "FILE: N places to reformat" (clang-format --dry-run FILE shows them).
    grep -o '^[^:]*:[0-9]*:[0-9]*: error' <<<"$report" | cut -d: -f1 | uniq -c |
      awk '{ printf "  %s: %d places to reformat (clang-format --dry-run %s shows them)\n", $2, $1, $2 }'
    grep -q ': error' <<<"$report" || echo "$report"
  fi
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

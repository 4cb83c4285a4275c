#!/usr/bin/env bash
# The quick local loop (11 s on two cores with the build up to date; add the build of what
# changed): lint, the build, and the unit tests: every C++ test but the estimator's accuracy runs,
# and the pytest files that start no live process. CI (.ci/run) runs everything; run it, or
# tools/test.sh, before you push.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
bash tools/lint.sh
bash tools/setup.sh --test >/dev/null
ctest --test-dir build --output-on-failure -j"$(nproc)" -E '^test_estimator_accuracy$'
# in-process tests only: the core through the bindings, config, checks, the leg model vs Pinocchio
.venv/bin/python -m pytest -q -n "$(nproc)" tests/python/test_bezier.py tests/python/test_body.py \
    tests/python/test_command_checks.py tests/python/test_config.py tests/python/test_core_docs.py \
    tests/python/test_gait.py tests/python/test_leg_model.py tests/python/test_step_curve.py \
    tests/python/test_stance_force.py "$@"

#!/usr/bin/env bash
# Set up quadctl on a Debian 12 machine (idempotent): Debian packages, the Python venv in .venv/,
# and the CMake build in build/. Run as root (or with sudo available). Re-running is cheap.
#   tools/setup.sh          everything the tools and the demo need
#   tools/setup.sh --test   also the test-only Python packages (Pinocchio)
set -euo pipefail
with_test=0
for a in "$@"; do
  case "$a" in
    --test) with_test=1 ;;
    *) echo "usage: tools/setup.sh [--test]" >&2; exit 2 ;;
  esac
done
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"

# What the build and the tests need on a stock Debian 12, and nothing more (checked with
# ../shared/tools/fresh-debian12, see the README's development notes):
#   libqhull-dev             Debian's MuJoCo CMake target names /usr/include/libqhull_r/ without
#                            depending on it;
#   libgl-dev libopengl-dev  Debian's mujocoConfig.cmake calls find_dependency(OpenGL) (headers,
#                            libOpenGL, libGLX), which libmujoco-dev does not depend on;
#   iproute2 util-linux      ip and unshare: the private network namespaces of the LCM tests.
# pybind11 comes from the venv (tools/requirements.txt), not from Debian's older pybind11-dev.
debs=(build-essential cmake pkg-config
      libeigen3-dev liburdfdom-dev liburdfdom-headers-dev
      liblcm-dev liblcm-bin libmujoco-dev libqhull-dev libgl-dev libopengl-dev libyaml-cpp-dev
      libgtest-dev python3-dev python3-venv iproute2 util-linux)
missing=()
for p in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[setup] installing Debian packages: ${missing[*]}"
  sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Python: the interpreter on PATH (Debian's python3 on a stock machine).
py=${QUADCTL_PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  echo "[setup] creating .venv with $($py --version 2>&1)"
  "$py" -m venv .venv
fi
install_requirements() {  # $1: requirements file; re-installs only when the file changed
  local stamp=".venv/.$(basename "$1").sha" want
  want=$(sha256sum "$1" | cut -d' ' -f1)
  if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "[setup] installing Python packages from $1"
    .venv/bin/python -m pip install -q --disable-pip-version-check -r "$1"
    echo "$want" > "$stamp"
  fi
}
install_requirements tools/requirements.txt
[ "$with_test" = 1 ] && install_requirements tools/requirements-test.txt
# Make the in-repo package importable from the venv (the compiled module lands in python/quadctl/).
site=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
echo "$repo/python" > "$site/quadctl-repo.pth"

echo "[setup] building into build/"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE="$repo/.venv/bin/python" >/dev/null
cmake --build build -j"$(nproc)"
echo "[setup] done"

#!/usr/bin/env bash
# Set up quadctl on a Debian 12 machine (idempotent): Debian packages, the Python venv in .venv/,
# the CMake build in build/ and the package installed into the venv (pip install -e .). Run as root
# (or with sudo available). Re-running is cheap.
#   tools/setup.sh          everything the tools and the demo need
#   tools/setup.sh --test   also the test-only packages (ccache, Pinocchio, pytest, pytest-xdist, and
#                           Unitree's SDK binding, the Go1 wire reference: tools/requirements-sdk.txt)
#   tools/setup.sh --sweep  also Ray and pyarrow for python -m quadctl sweep (tools/requirements-sweep.txt,
#                           about 300 MB; --test implies it: the sweep's tests run on Ray)
#   tools/setup.sh --ros2   also ROS 2 Jazzy's rclpy and message wheels for python -m quadctl ros2
#                           (tools/requirements-ros2*.txt, pinned by hash, about 270 MB; tf2_msgs
#                           generated from its definition by tools/ros2_tf2_msgs.sh; docs/ros2.md);
#                           optional: the demo and the tests do not need it (its tests skip without)
set -euo pipefail
with_test=0 with_sweep=0 with_ros2=0
for a in "$@"; do
  case "$a" in
    --test) with_test=1; with_sweep=1 ;;
    --sweep) with_sweep=1 ;;
    --ros2) with_ros2=1 ;;
    *) echo "usage: tools/setup.sh [--test] [--sweep] [--ros2]" >&2; exit 2 ;;
  esac
done
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"

# What the build and the tests need on a stock Debian 12, and nothing more (checked with
# ../shared/tools/fresh-debian12, see docs/development.md):
#   libqhull-dev             Debian's MuJoCo CMake target names /usr/include/libqhull_r/ without
#                            depending on it;
#   libgl-dev libopengl-dev  Debian's mujocoConfig.cmake calls find_dependency(OpenGL) (headers,
#                            libOpenGL, libGLX), which libmujoco-dev does not depend on;
#   iproute2 util-linux      ip and unshare: the private network namespaces of the LCM tests;
#   libegl1 libegl-mesa0 libgl1-mesa-dri
#                            python -m quadctl replay (docs/replay.md): the mujoco wheel renders
#                            headless through EGL (MUJOCO_GL=egl) with Mesa's software llvmpipe;
#                            libegl-mesa0 does not depend on libgl1-mesa-dri, which holds llvmpipe
#                            (swrast_dri.so), so it is named here (libgl-dev pulls it in too).
# pybind11 comes from the venv (pyproject.toml's build requirements), not from Debian's older
# pybind11-dev.
debs=(build-essential cmake pkg-config
      libeigen3-dev liburdfdom-dev liburdfdom-headers-dev
      liblcm-dev liblcm-bin libmujoco-dev libqhull-dev libgl-dev libopengl-dev libyaml-cpp-dev
      libcli11-dev nlohmann-json3-dev
      libgtest-dev python3-dev python3-venv iproute2 util-linux
      libegl1 libegl-mesa0 libgl1-mesa-dri)
[ "$with_test" = 1 ] && debs+=(ccache)        # every build compiles through it when present (CMakeLists.txt)
# shellcheck source=tools/lib.sh
. tools/lib.sh
apt_ensure "${debs[@]}"
venv_ensure
# What building the package needs (pyproject.toml's build-system.requires: scikit-build-core,
# pybind11), in the venv: the package is installed without build isolation, so that its build is
# the build in build/ (one compile, not two).
.venv/bin/python -c 'import tomllib
print("\n".join(tomllib.load(open("pyproject.toml", "rb"))["build-system"]["requires"]))' \
  > .venv/build-requirements.txt
pip_requirements .venv/build-requirements.txt
[ "$with_test" = 1 ] && pip_requirements tools/requirements-test.txt
[ "$with_sweep" = 1 ] && pip_requirements tools/requirements-sweep.txt
# Unitree's SDK binding, the reference of tests/python/test_go1_sdk.py: one wheel pinned by hash
# (CPython 3.11, x86_64). --no-deps: its metadata lists build tools (pybind11, auditwheel, twine,
# wheel, setuptools) as requirements, but the module needs only libc and libstdc++ (ldd). Elsewhere
# the test skips, saying why.
if [ "$with_test" = 1 ]; then
  if .venv/bin/python -c 'import platform, sys; sys.exit(not (sys.version_info[:2] == (3, 11) and platform.machine() == "x86_64"))'; then
    pip_requirements tools/requirements-sdk.txt --require-hashes --no-deps
  else
    echo "[setup] no pinned Unitree SDK wheel for this Python/architecture: test_go1_sdk.py will skip"
  fi
fi

echo "[setup] building into build/"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE="$repo/.venv/bin/python" >/dev/null
cmake --build build -j"$(nproc)"

# The package, the standard way: pip install -e . (pyproject.toml) re-configures build/ through
# scikit-build-core, finds it built, installs the run-time dependencies and a .pth naming python/
# (the compiled module is in python/quadctl/). Again only when pyproject.toml changed.
site=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
rm -f "$site/quadctl-repo.pth"  # written by earlier versions of this script
stamp=.venv/.quadctl-editable.sha
want=$( (sha256sum pyproject.toml; echo "$repo") | sha256sum | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ] || [ ! -f "$site/quadctl-editable.pth" ]; then
  echo "[setup] pip install -e . (quadctl, editable)"
  .venv/bin/python -m pip install -q --disable-pip-version-check --no-build-isolation -e .
  echo "$want" > "$stamp"
fi
# ROS 2 Jazzy (python -m quadctl ros2): the wheels are CPython 3.11 x86_64 only; the whole closure
# is pinned in the file, so --no-deps (it leaves out ros-wheels-bootstrapper, the file says why).
# After the package: the generators need its run-time dependencies (numpy, PyYAML, matplotlib's).
if [ "$with_ros2" = 1 ]; then
  if .venv/bin/python -c 'import platform, sys; sys.exit(not (sys.version_info[:2] == (3, 11) and platform.machine() == "x86_64"))'; then
    pip_requirements tools/requirements-ros2.txt --require-hashes --no-deps
    pip_requirements tools/requirements-ros2-build.txt --require-hashes --no-deps
    bash tools/ros2_tf2_msgs.sh  # tf2_msgs has no wheel: generated from its message definition
  else
    echo "[setup] no pinned ROS 2 wheels for this Python/architecture: python -m quadctl ros2 and its tests are unavailable"
  fi
fi

echo "[setup] done"

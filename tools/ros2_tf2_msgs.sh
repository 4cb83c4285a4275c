#!/usr/bin/env bash
# Generate tf2_msgs (TFMessage, the message of /tf and /tf_static) into .venv with the pip-installed
# rosidl generators: no wheel of it exists. Called by tools/setup.sh --ros2 after the wheels of
# tools/requirements-ros2*.txt; again only when its sources or those files change. About 10 s.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
venv=$repo/.venv
src=tools/ros2/tf2_msgs
stamp=.venv/.tf2_msgs.sha
want=$(cat "$src"/CMakeLists.txt "$src"/package.xml "$src"/msg/*.msg tools/requirements-ros2.txt \
         tools/requirements-ros2-build.txt | sha256sum | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" = "$want" ] && .venv/bin/python -c 'import tf2_msgs' 2>/dev/null; then
  exit 0
fi
echo "[setup] generating tf2_msgs into .venv (rosidl, build-ros2/tf2_msgs)"
out=build-ros2/tf2_msgs
rm -rf "$out"
mkdir -p "$out"
log=$out/build.log
if ! { PATH=$venv/bin:$PATH cmake -S "$src" -B "$out" -DCMAKE_PREFIX_PATH="$venv" \
         -DCMAKE_INSTALL_PREFIX="$venv" -DPython3_EXECUTABLE="$venv/bin/python" -DBUILD_TESTING=OFF &&
       PATH=$venv/bin:$PATH cmake --build "$out" -j"$(nproc)" &&
       cmake --install "$out"; } >"$log" 2>&1; then
  tail -30 "$log" >&2
  echo "[setup] generating tf2_msgs failed (the whole log: $log)" >&2
  exit 1
fi
echo "$want" > "$stamp"
